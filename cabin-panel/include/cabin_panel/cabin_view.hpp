// What the panel shows, built from the hub's `status` result (docs/cabin-hub.md "The control
// socket"), the layout and the panel's alarms: the flight phase, the lockout and how many seats
// comply, the cabin pressure, and every seat of the layout in its place with its mode and marks.
// A seat of the layout the hub has never heard of is shown with mode "unknown". Pure: the same
// values give the same view.
//
//   nlohmann::json view = cabin_panel::cabin_view(status, layout, alarms.to_json());
//   cabin_panel::seat_detail(status, "14C");  // nullopt: no such seat
//
// The view (docs/cabin-panel.md "GET /api/cabin"):
//   {"hub": {"reachable", "error"?}, "hub_time_ms", "phase", "phase_since_ms",
//    "lockout": {active, reason, seq, seats, compliant, all_compliant, longest_pending_ms, ...},
//    "cabin": {pressure_valid, pressure_kpa, altitude_ft, climb_fpm, depressurized, ...},
//    "layout": {"rows", "groups"}, "seats": [{seat, row, letter, mode, state, ...}], "alarms"}
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "cabin_panel/seat_layout.hpp"

namespace cabin_panel {

// One word for the seat map's marker, the first that applies: "unknown" (not in the hub),
// "unheard", "silent", "fault", "drifting", "pending" (lockout not acknowledged), "ok".
std::string seat_state(const nlohmann::json& hub_seat, bool lockout_active);

nlohmann::json cabin_view(const nlohmann::json& status, const SeatLayout& layout,
                          const nlohmann::json& alarms);
// The view when the hub cannot be asked: the layout with every seat "unknown".
nlohmann::json unreachable_view(std::string_view why, const SeatLayout& layout,
                                const nlohmann::json& alarms);

// The hub's entry for one seat, with row, letter and state; nullopt when the hub lacks it.
std::optional<nlohmann::json> seat_detail(const nlohmann::json& status, std::string_view seat_id);

// The seats of a status, in the hub's order (a layout without a seat map).
std::vector<std::string> status_seats(const nlohmann::json& status);

}  // namespace cabin_panel
