#include "cabin_panel/actions.hpp"

#include <array>

#include "pki/names.hpp"

namespace cabin_panel {

using nlohmann::json;

namespace {

constexpr std::array<std::string_view, 3> kLockoutReasons = {"turbulence", "emergency", "crew"};
constexpr std::array<std::string_view, 4> kProcedures = {"recalibrate", "normalize", "precondition",
                                                         "zero_check"};

template <std::size_t N>
bool one_of(const std::array<std::string_view, N>& list, std::string_view value) {
  for (const std::string_view v : list) {
    if (v == value) return true;
  }
  return false;
}

ActionRefusal bad(std::string message) { return {400, "bad_request", std::move(message)}; }

std::optional<std::string> string_field(const json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end() || !it->is_string()) return std::nullopt;
  return it->get<std::string>();
}

}  // namespace

std::string_view to_string(Action action) {
  switch (action) {
    case Action::kPhase:
      return "phase";
    case Action::kLockout:
      return "lockout";
    case Action::kMaintain:
      return "maintain";
    case Action::kReset:
      return "reset";
  }
  return "?";
}

Role required_role(Action action) {
  return action == Action::kPhase || action == Action::kLockout ? Role::kCrew : Role::kMaintenance;
}

std::variant<json, ActionRefusal> control_request_for(Action action, const json& body,
                                                      std::string_view seat,
                                                      const std::string& user, Role role,
                                                      std::int64_t deadline_ms) {
  if (role < required_role(action)) {
    return ActionRefusal{403, "forbidden",
                         "'" + std::string(to_string(action)) + "' needs the " +
                             std::string(to_string(required_role(action))) + " role; " + user +
                             " has " + std::string(to_string(role))};
  }
  if (!body.is_object()) return bad("the body must be a JSON object");
  json request = {
      {"cmd", to_string(action)}, {"actor", "panel:" + user}, {"deadline_ms", deadline_ms}};
  switch (action) {
    case Action::kPhase: {
      const auto phase = string_field(body, "phase");
      if (!phase || phase->empty()) return bad("field 'phase' (a string) is missing");
      request["phase"] = *phase;  // the hub knows the phases and the legal transitions
      break;
    }
    case Action::kLockout: {
      const auto on = body.find("on");
      if (on == body.end() || !on->is_boolean())
        return bad("field 'on' (true or false) is missing");
      request["on"] = on->get<bool>();
      if (on->get<bool>()) {
        const auto reason = string_field(body, "reason");
        if (!reason || !one_of(kLockoutReasons, *reason)) {
          return bad("field 'reason' must be turbulence, emergency or crew");
        }
        request["reason"] = *reason;
      }
      break;
    }
    case Action::kMaintain:
    case Action::kReset: {
      if (!pki::is_valid_seat_id(seat)) {
        return bad("'" + std::string(seat) + "' is not a seat id (row 1..999, letter A..K)");
      }
      request["seat"] = std::string(seat);
      if (action == Action::kMaintain) {
        const auto kind = string_field(body, "kind");
        if (!kind || !one_of(kProcedures, *kind)) {
          return bad("field 'kind' must be recalibrate, normalize, precondition or zero_check");
        }
        request["kind"] = *kind;
      }
      break;
    }
  }
  return request;
}

int http_status_for_hub_error(std::string_view error) {
  if (error == "bad_request") return 400;
  if (error == "forbidden") return 403;
  if (error == "unknown_seat") return 404;
  if (error == "refused") return 409;
  if (error == "busy" || error == "deadline_exceeded") return 503;
  return 502;  // storage, internal, anything new: the hub failed
}

}  // namespace cabin_panel
