// What a panel user may ask the hub to do, by role, as control-socket requests
// (docs/cabin-hub.md "The control socket") with `actor` = "panel:<user>", so the hub decides and
// audits each exactly as it does cabin-ctl's. The panel refuses what the user's role does not
// grant before asking; the hub then applies its own rules (an illegal phase, maintenance during
// a lockout) and its own permission levels (the panel's uid must hold them).
//
//   auto r = cabin_panel::control_request_for(Action::kLockout, body, "", "fa2", Role::kCrew,
//                                              deadline_ms);
//   if (auto* refusal = std::get_if<ActionRefusal>(&r)) -> refusal->http_status
//   else control_request(socket, std::get<nlohmann::json>(r).dump(), timeout_ms)
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "cabin_panel/accounts.hpp"

namespace cabin_panel {

enum class Action : std::uint8_t {
  kPhase,     // body {"phase": "taxi_out"}
  kLockout,   // body {"on": true, "reason": "turbulence|emergency|crew"} or {"on": false}
  kMaintain,  // seat; body {"kind": "recalibrate|normalize|precondition|zero_check"}
  kReset,     // seat; body {}: its latched and active faults
};
std::string_view to_string(Action action);  // the hub's cmd
Role required_role(Action action);

struct ActionRefusal {
  int http_status = 400;
  std::string error;  // "forbidden", "bad_request"
  std::string message;
};

std::variant<nlohmann::json, ActionRefusal> control_request_for(Action action,
                                                                const nlohmann::json& body,
                                                                std::string_view seat,
                                                                const std::string& user, Role role,
                                                                std::int64_t deadline_ms);

// The HTTP status for a hub answer's "error" (docs/cabin-panel.md "Errors").
int http_status_for_hub_error(std::string_view error);

}  // namespace cabin_panel
