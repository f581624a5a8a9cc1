// A passenger's erasure on the ground (fleet-ctl forget): every profile contribution of theirs
// deleted in one transaction, the request kept with the aircraft that carried them, where the
// profile is still to be erased (docs/fleet.md "fleet-ctl"). The ledger keeps the contributions'
// keys and hashes, so an aircraft resending one stores nothing (a duplicate). Each aircraft's
// gate-sync asks for its pending erasures, has its hub erase the profiles and confirms them
// (docs/fleet.md "The way down: erasures").
//
//   auto erased = fleet::forget_passenger(store.connection(), "p-7f3a", now_ms);
//   erased->pending_aircraft;   // {"C-FTJP", "C-GSEA"}: still to hear of it
//   auto asked = fleet::pending_erasures(db, "C-GSEA");              // {"p-7f3a"}
//   auto moved = fleet::confirm_erasures(db, "C-GSEA", {"p-7f3a"}, now_ms);  // 1
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fleet/items.hpp"
#include "fleet/pg.hpp"
#include "fleet/result.hpp"
#include "fleet/retention.hpp"

namespace fleet {

struct Erasure {
  std::string passenger_id{};
  std::int64_t contributions_deleted = 0;
  bool already_requested = false;               // forgotten before: nothing more to delete
  std::vector<std::string> pending_aircraft{};  // sorted
  std::vector<std::string> done_aircraft{};     // erased on board (and not pending again), sorted
};

// kNotFound for a passenger the ground never heard of.
Result<Erasure> forget_passenger(pg::Connection& db, const std::string& passenger_id,
                                 TimeMs now_ms);

// These passengers' profiles were brought down to this aircraft (GET /v1/profiles): a later
// erasure of any of them is pending there too. The aircraft is registered if new.
Status record_deliveries(pg::Connection& db, const std::string& aircraft_id,
                         const std::vector<std::string>& passengers, TimeMs now_ms);

// Every passenger with a contribution on the ground, and their latest flight's recorded_ms
// (for fleet::RetentionRule).
Result<std::vector<ProfileUse>> profile_uses(pg::Connection& db);

// The passengers whose profile this aircraft is still to erase, sorted; at most `limit`.
Result<std::vector<std::string>> pending_erasures(pg::Connection& db,
                                                  const std::string& aircraft_id,
                                                  std::size_t limit);

// The aircraft erased these passengers' profiles on board: each pending row of theirs on this
// aircraft moves to erasure_done, in one transaction. Returns the passengers moved; one not
// pending there (a repeated confirmation) is left out and changes nothing.
Result<std::vector<std::string>> confirm_erasures(pg::Connection& db,
                                                  const std::string& aircraft_id,
                                                  const std::vector<std::string>& passengers,
                                                  TimeMs now_ms);

}  // namespace fleet
