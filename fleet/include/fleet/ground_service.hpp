// The fleet server's requests, as fleet-server's HTTPS handler (docs/fleet.md "The gate link"):
//
//   POST /v1/batches     a batch (fleet/batch_json.hpp) -> 200 and the reply, with confirmed_seq
//   GET  /v1/sync        this aircraft's sync state -> {"aircraft_id", "confirmed_seq", ...}
//   GET  /v1/profiles?passengers=p-1,p-2   the next flight's passengers' merged profiles
//                        (fleet/profiles_json.hpp), at most kMaxManifestPassengers
//   GET  /v1/erasures    the passengers whose profile this aircraft is still to erase
//   POST /v1/erasures    those it erased on board -> the ones moved to done
//                        (fleet/erasure_plan.hpp, fleet/erasure.hpp)
//
// An aircraft speaks only as itself: the aircraft id is the subject CN of its client
// certificate, and a batch for any other aircraft is refused (403) and logged. Stateless apart
// from the database: any number of servers may serve one database. Each handler call borrows a
// FleetStore (one connection) from a pool, so concurrent requests use separate connections.
//
// Answers: 400 a body that is not a batch or whose items the checks refuse (the message names
// the item and field), 403 another aircraft's batch or no aircraft identity, 404 an unknown
// path, 503 the database unreachable or busy past its retries (the aircraft resends later),
// 500 anything else. Every error body is {"error": "<code>", "message": "..."}.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/fleet_store.hpp"
#include "fleet/https_types.hpp"
#include "fleet/result.hpp"

namespace fleet {

// FleetStores on one database, opened when none is free, kept for reuse after each call.
class StorePool {
 public:
  StorePool(std::string conninfo, StoreOptions options)
      : conninfo_(std::move(conninfo)), options_(std::move(options)) {}

  // Runs `use` with a store of its own; a store whose call ended kUnreachable is closed, not
  // kept (its connection may be dead).
  template <typename T>
  Result<T> with_store(const std::function<Result<T>(FleetStore&)>& use) {
    auto store = acquire();
    if (!store.ok()) return store.error();
    Result<T> result = use(**store);
    if (result.ok() || result.code() != ErrorCode::kUnreachable) release(std::move(*store));
    return result;
  }

 private:
  Result<std::unique_ptr<FleetStore>> acquire();
  void release(std::unique_ptr<FleetStore> store);

  std::string conninfo_;
  StoreOptions options_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<FleetStore>> idle_;
};

// Whether the client whose certificate names `certified_aircraft` may send for `batch_aircraft`:
// only for itself. kRefused says who tried what.
Status check_aircraft_identity(std::string_view certified_aircraft,
                               std::string_view batch_aircraft);

inline constexpr std::size_t kMaxManifestPassengers = 1000;

struct GroundServiceOptions {
  // false: the certificate's aircraft is not compared with the batch's: only to show what the
  // comparison stops. Never in service.
  bool check_identity = true;
  std::function<void(std::string_view)> log{};
  std::function<TimeMs()> now_ms{};  // the ground's clock (UTC ms); empty: the system's
};

class GroundService {
 public:
  GroundService(StorePool& stores, GroundServiceOptions options)
      : stores_(stores), options_(std::move(options)) {}

  HttpsResponse handle(const HttpsRequest& request);

 private:
  HttpsResponse post_batch(const HttpsRequest& request);
  HttpsResponse get_sync(const HttpsRequest& request);
  HttpsResponse get_profiles(const HttpsRequest& request);
  HttpsResponse get_erasures(const HttpsRequest& request);
  HttpsResponse get_calibrations(const HttpsRequest& request);
  HttpsResponse post_erasures(const HttpsRequest& request);
  void log(const std::string& line) const {
    if (options_.log) options_.log(line);
  }

  StorePool& stores_;
  GroundServiceOptions options_;
};

}  // namespace fleet
