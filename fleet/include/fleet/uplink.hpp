// The aircraft's end of the gate link, the adapter around fleet::SyncPlanner: the batches cut
// and not yet confirmed live in a state file of the uplink's own (written whole and atomically
// after every change), and are sent with fleet::HttpsClient to POST /v1/batches.
//
//   auto uplink = fleet::Uplink::open("C-GSEA", options);   // loads the state file if any
//   (void)uplink->enqueue(items, marks);    // cut, numbered, on disk before the marks move
//   auto done = uplink->sync(now_ms, 100);  // sends until nothing is pending or one fails
//
// Nothing here ever blocks the hub: it runs in its own process (gate-sync) on its own read-only
// SQLite connection. A failure (a cut link, a refusal, the ground busy) keeps every batch, backs
// off, and the next sync sends again from confirmed_seq + 1.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "fleet/erasure_plan.hpp"
#include "fleet/https_client.hpp"
#include "fleet/profiles_json.hpp"
#include "fleet/result.hpp"
#include "fleet/sync_planner.hpp"
#include "fleet/unit_calibrations.hpp"

namespace fleet {

struct UplinkOptions {
  HttpsClientOptions ground{};
  std::string state_path{};  // the uplink's own file; created at the first enqueue
  std::size_t max_batch_items = 1000;
  BackoffPolicy backoff{};
};

struct SyncOutcome {
  int batches_confirmed = 0;  // replies received in this sync
  IngestCounts counts{};      // summed over those replies
  std::int64_t confirmed_seq = 0;
  std::size_t pending_batches = 0;
};

class Uplink {
 public:
  // kInvalidArgument: a state file that does not parse, or one of another aircraft.
  static Result<Uplink> open(std::string aircraft_id, UplinkOptions options);

  // Cuts `items` into batches, numbers them and writes the state with `marks` (how far the hub's
  // tables were read for them) before returning; a failed write changes nothing.
  Status enqueue(const Batch& items, const CabinMarks& marks);
  // One request for the next batch due; kNotFound when none is (nothing pending, or backing off).
  Result<BatchReply> send_next(std::int64_t now_ms);
  // send_next until nothing is due or max_requests; the first failure ends it (after the
  // planner's backoff is set) and is returned.
  Result<SyncOutcome> sync(std::int64_t now_ms, int max_requests);

  // The way down: the merged profiles of these passengers (a manifest), one request.
  Result<ManifestProfiles> fetch_profiles(const std::vector<std::string>& passenger_ids);
  // Erasures: the passengers whose profile the ground asks this aircraft to erase, and those it
  // erased on board (the ones the ground moved to done come back).
  Result<std::vector<std::string>> fetch_erasures();
  Result<std::vector<std::string>> confirm_erasures(const std::vector<std::string>& passengers);
  // A unit's calibration set: for each unit the ground has installed here, its latest set when
  // it was measured on another aircraft (GET /v1/calibrations).
  Result<std::vector<UnitCalibration>> fetch_unit_calibrations();

  const SyncPlanner& planner() const { return planner_; }
  const UplinkOptions& options() const { return options_; }

 private:
  Uplink(UplinkOptions options, SyncPlanner planner)
      : options_(std::move(options)), planner_(std::move(planner)), client_(options_.ground) {}
  Status save() const;

  UplinkOptions options_;
  SyncPlanner planner_;
  HttpsClient client_;
};

}  // namespace fleet
