// Each flight's learned settings on the way up (docs/fleet.md "What is sent"), pure: the hub
// audits every deboarding ("deboard"), and a deboarding whose flight counted carries what the
// seat learned ({"merged": true, "flight": {"air_spring_kpa": [lower, upper],
// "auto_mode_s": N}}). That row, read with the rest of the audit log, is the passenger's
// contribution for that flight; the ground merges contributions (ProfileMerge), never the hub's
// running average.
//
//   if (auto c = fleet::flight_contribution("C-GSEA", row)) batch.contributions.push_back(*c);
//   // c->flight_id == "C-GSEA/1772323200000": the aircraft and the deboarding time
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "fleet/items.hpp"

namespace fleet {

inline constexpr std::string_view kDeboardAuditKind = "deboard";  // storage::audit_kind::kDeboard

// The flight of a passenger: the aircraft and the time (ms) they deboarded it. A passenger
// deboards an aircraft once a flight, so the pair is the flight for every key it is used in.
std::string flight_id_of(std::string_view aircraft_id, TimeMs deboarded_ms);

// The contribution an audit row carries: nullopt for any other kind, a deboarding that did not
// count (merged false: too little time in auto, erased), or one without the flight's values (a
// hub older than them). Values are passed on as the hub wrote them; the ground checks them
// (content.hpp) and refuses a batch that holds a bad one, as for every item.
std::optional<ProfileContribution> flight_contribution(std::string_view aircraft_id,
                                                       const AuditRow& row);

}  // namespace fleet
