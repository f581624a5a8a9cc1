// A passenger's erasure on the ground (fleet-ctl forget): every profile contribution of theirs
// deleted in one transaction, the request kept with the aircraft that carried them, where the
// profile is still to be erased (docs/fleet.md "fleet-ctl"). The ledger keeps the contributions'
// keys and hashes, so an aircraft resending one stores nothing (a duplicate).
//
//   auto erased = fleet::forget_passenger(store.connection(), "p-7f3a", now_ms);
//   erased->pending_aircraft;   // {"C-FTJP", "C-GSEA"}: still to hear of it
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fleet/items.hpp"
#include "fleet/pg.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct Erasure {
  std::string passenger_id{};
  std::int64_t contributions_deleted = 0;
  bool already_requested = false;               // forgotten before: nothing more to delete
  std::vector<std::string> pending_aircraft{};  // sorted
};

// kNotFound for a passenger the ground never heard of.
Result<Erasure> forget_passenger(pg::Connection& db, const std::string& passenger_id,
                                 TimeMs now_ms);

}  // namespace fleet
