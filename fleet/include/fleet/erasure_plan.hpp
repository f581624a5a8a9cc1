// Erasures on the way down (docs/fleet.md "The way down: erasures"), pure: the lists the gate
// link carries as JSON and back, and the aircraft's rule for what to do with them.
//
//   GET  /v1/erasures  -> {"format": "fleet-erasures", "aircraft_id": "C-GSEA",
//                          "passengers": ["p-7f3a"]}          the profiles still to erase here
//   POST /v1/erasures     {"format": "fleet-erasures-done", ...}  erased on board
//                      -> {"format": "fleet-erasures-confirmed", ...}  moved to done on the ground
//
//   auto steps = fleet::plan_erasures(asked->passengers, held_by_hub);
//   for (auto& p : steps.ask_hub) hub_erase(p);        // the hub deletes it, audited
//   confirm(steps.confirm);                            // absent from the hub's file: done
//
// The aircraft confirms only what it has seen gone from the hub's own file, never what it asked
// for: a request the hub has not written yet is asked again at the next sync.
#pragma once

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/result.hpp"

namespace fleet {

inline constexpr std::string_view kErasuresFormat = "fleet-erasures";
inline constexpr std::string_view kErasuresDoneFormat = "fleet-erasures-done";
inline constexpr std::string_view kErasuresConfirmedFormat = "fleet-erasures-confirmed";
inline constexpr std::size_t kMaxErasuresPerRequest = 1000;

struct ErasureList {
  std::string aircraft_id{};
  std::vector<std::string> passengers{};  // pseudonymous ids, as in a manifest
};

std::string erasures_to_json(const ErasureList& list, std::string_view format);
// kInvalidArgument naming what is wrong: another format, a field missing, a passenger id that
// is not 1..128 printable ASCII characters without spaces, more than kMaxErasuresPerRequest.
Result<ErasureList> erasures_from_json(std::string_view text, std::string_view format);

struct ErasureSteps {
  std::vector<std::string> ask_hub{};  // the hub still holds their profile: ask it to erase
  std::vector<std::string> confirm{};  // the hub holds none: done on this aircraft
};

// Each requested passenger once, sorted, into one of the two lists.
ErasureSteps plan_erasures(const std::vector<std::string>& requested,
                           const std::set<std::string>& held_by_hub);

}  // namespace fleet
