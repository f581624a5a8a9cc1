// The control socket's requests read and screened (cabin_link/agent_request.hpp). Kept apart
// from the socket and the agent: it needs neither, so it can be tested and fuzzed alone.
#include "cabin_link/agent_request.hpp"

#include <cstdint>
#include <limits>
#include <string_view>

namespace seat_agent {
namespace {

using json = nlohmann::json;

std::optional<safety::LockoutReason> parse_reason(std::string_view text) {
  for (int i = 0; i <= static_cast<int>(safety::LockoutReason::kUnknown); ++i) {
    const auto reason = static_cast<safety::LockoutReason>(i);
    if (safety::to_string(reason) == text) return reason;
  }
  return std::nullopt;
}

std::optional<MaintenanceKind> parse_maintenance_kind(std::string_view text) {
  for (const MaintenanceKind kind :
       {MaintenanceKind::kPreconditioning, MaintenanceKind::kNormalization,
        MaintenanceKind::kRecalibration, MaintenanceKind::kZeroCheck}) {
    if (text == to_string(kind)) return kind;
  }
  return std::nullopt;
}

const json* member(const json& j, const char* key) {
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

// The request's key, if present, as a whole number from 0 to T's largest in out; else what is
// wrong with it. A larger number is refused, not cut to fit: a lockout's seq 2^32 + 7 is not 7.
template <typename T>
std::optional<std::string> whole_number(const json& j, const std::string& cmd, const char* key,
                                        std::optional<T>& out) {
  const json* v = member(j, key);
  if (v == nullptr) return std::nullopt;
  constexpr auto kMax = static_cast<std::uint64_t>(std::numeric_limits<T>::max());
  // JSON reads 7 as unsigned and -0 as signed; both are whole numbers >= 0.
  const bool whole =
      v->is_number_unsigned() || (v->is_number_integer() && v->get<std::int64_t>() >= 0);
  if (!whole || v->get<std::uint64_t>() > kMax) {
    return cmd + ": \"" + key + "\" must be a whole number from 0 to " + std::to_string(kMax) +
           ", got " + v->dump();
  }
  out = static_cast<T>(v->get<std::uint64_t>());
  return std::nullopt;
}

// The parse_* below fill in r from one command's fields, or say what is wrong.
std::optional<std::string> parse_lockout(const json& j, AgentRequest& r) {
  r.kind = AgentRequest::Kind::kLockout;
  const json* active = member(j, "active");
  if (active == nullptr || !active->is_boolean()) {
    return std::string("lockout: \"active\" must be true or false");
  }
  r.active = active->get<bool>();
  if (const json* reason = member(j, "reason")) {
    const auto parsed =
        reason->is_string() ? parse_reason(reason->get<std::string>()) : std::nullopt;
    if (!parsed) {
      return "lockout: \"reason\" " + reason->dump() +
             " is not one of taxi, takeoff, landing, turbulence, emergency, crew";
    }
    r.reason = *parsed;
  }
  return whole_number(j, "lockout", "seq", r.seq);
}

std::optional<std::string> parse_mode_or_level(const json& j, const std::string& cmd,
                                               AgentRequest& r) {
  using K = AgentRequest::Kind;
  r.kind = cmd == "mode" ? K::kMode : K::kLevel;
  if (r.kind == K::kMode) {
    const json* mode = member(j, "mode");
    const auto parsed = mode != nullptr && mode->is_string()
                            ? parse_control_mode(mode->get<std::string>())
                            : std::nullopt;
    if (!parsed) return std::string("mode: \"mode\" must be off, auto, manual or thesis-p");
    r.mode = *parsed;
  }
  if (auto error = whole_number(j, cmd, "level", r.level)) return error;
  if (r.kind == K::kLevel && !r.level) return std::string("level: \"level\" is missing");
  return std::nullopt;
}

std::optional<std::string> parse_record(const json& j, AgentRequest& r) {
  r.kind = AgentRequest::Kind::kRecord;
  const json* path = member(j, "path");
  if (path == nullptr || !path->is_string() || path->get<std::string>().empty()) {
    return std::string("record: \"path\" must be a file path");
  }
  r.path = path->get<std::string>();
  return std::nullopt;
}

std::optional<std::string> parse_maintain(const json& j, AgentRequest& r) {
  r.kind = AgentRequest::Kind::kMaintain;
  const json* kind = member(j, "kind");
  const auto parsed = kind != nullptr && kind->is_string()
                          ? parse_maintenance_kind(kind->get<std::string>())
                          : std::nullopt;
  if (!parsed) {
    return std::string(
        "maintain: \"kind\" must be zero_check, precondition, normalize or recalibrate");
  }
  r.maintenance = *parsed;
  return std::nullopt;
}

}  // namespace

std::string_view to_string(AgentRequest::Kind kind) {
  using K = AgentRequest::Kind;
  switch (kind) {
    case K::kStatus:
      return "status";
    case K::kLockout:
      return "lockout";
    case K::kLockoutUnknown:
      return "lockout-unknown";
    case K::kMode:
      return "mode";
    case K::kLevel:
      return "level";
    case K::kPreference:
      return "preference";
    case K::kEmergencyStop:
      return "estop";
    case K::kReset:
      return "reset";
    case K::kRecord:
      return "record";
    case K::kRecordStop:
      return "record-stop";
    case K::kMaintain:
      return "maintain";
    case K::kRestoreCalibration:
      return "restore-calibration";
  }
  return "unknown";
}

std::variant<AgentRequest, std::string> parse_request(const nlohmann::json& j) {
  using K = AgentRequest::Kind;
  if (!j.is_object()) return std::string("a request is a JSON object with \"cmd\"");
  const auto cmd_it = j.find("cmd");
  if (cmd_it == j.end() || !cmd_it->is_string()) {
    return std::string(
        "missing \"cmd\" (status, lockout, lockout-unknown, mode, level, estop, "
        "reset, record, record-stop, maintain)");
  }
  const std::string cmd = cmd_it->get<std::string>();
  AgentRequest r;
  std::optional<std::string> error;
  if (cmd == "status") {
    r.kind = K::kStatus;
  } else if (cmd == "lockout") {
    error = parse_lockout(j, r);
  } else if (cmd == "lockout-unknown") {
    r.kind = K::kLockoutUnknown;
  } else if (cmd == "mode" || cmd == "level") {
    error = parse_mode_or_level(j, cmd, r);
  } else if (cmd == "estop") {
    r.kind = K::kEmergencyStop;
  } else if (cmd == "reset") {
    r.kind = K::kReset;
  } else if (cmd == "record") {
    error = parse_record(j, r);
  } else if (cmd == "record-stop") {
    r.kind = K::kRecordStop;
  } else if (cmd == "maintain") {
    error = parse_maintain(j, r);
  } else {
    return "unknown cmd \"" + cmd +
           "\" (status, lockout, lockout-unknown, mode, level, estop, reset, record, "
           "record-stop, maintain)";
  }
  if (error) return *error;
  return r;
}

std::variant<RequestLine, std::string> parse_request_line(std::string_view line) {
  RequestLine out;
  try {
    out.document = json::parse(line);
  } catch (const json::exception&) {  // parse_error, out_of_range (1e999)
    return R"({"ok":false,"error":"not a JSON object: send one request per line, e.g. {\"cmd\":\"status\"}"})";
  }
  auto parsed = parse_request(out.document);
  if (const auto* error = std::get_if<std::string>(&parsed)) {
    return nlohmann::ordered_json{{"ok", false}, {"error", *error}}.dump();
  }
  out.request = std::get<AgentRequest>(std::move(parsed));
  return out;
}

common::Permission needed_permission(AgentRequest::Kind kind) {
  using K = AgentRequest::Kind;
  using common::Permission;
  switch (kind) {
    case K::kStatus:
      return Permission::kRead;
    case K::kLockout:
    case K::kLockoutUnknown:
    case K::kMode:
    case K::kLevel:
    case K::kPreference:
    case K::kEmergencyStop:
      return Permission::kCrew;
    case K::kReset:
    case K::kRecord:
    case K::kRecordStop:
    case K::kMaintain:
    case K::kRestoreCalibration:
      return Permission::kMaintenance;
  }
  return Permission::kMaintenance;
}

std::optional<Refusal> refusal(const RequestLine& line,
                               const std::optional<common::PeerCredentials>& peer,
                               const common::PermissionPolicy& policy, std::int64_t wall_ms) {
  const AgentRequest::Kind kind = line.request.kind;
  if (auto why = policy.refusal(peer, needed_permission(kind), to_string(kind))) {
    return Refusal{common::forbidden_line(*why), "control_forbidden", *why};
  }
  switch (common::deadline_state(line.document, wall_ms)) {
    case common::DeadlineState::kInvalid:
      return Refusal{R"({"ok":false,"error":"\"deadline_ms\" must be an integer: epoch ms"})", "",
                     ""};
    case common::DeadlineState::kPassed: {
      std::string answer = common::deadline_exceeded_line(line.document, wall_ms);
      std::string message = json::parse(answer)["message"].get<std::string>();
      return Refusal{std::move(answer), "control_deadline_exceeded", std::move(message)};
    }
    case common::DeadlineState::kNone:
    case common::DeadlineState::kPending:
      break;
  }
  return std::nullopt;
}

}  // namespace seat_agent
