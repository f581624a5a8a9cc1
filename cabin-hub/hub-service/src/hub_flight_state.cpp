// The flight-state file's text: written and parsed here, read and written by the process.
#include <limits>
#include <nlohmann/json.hpp>

#include "hub_service/flight_state.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;

constexpr int kFormat = 1;

bool crew_reason(LockoutReason r) {
  return r == LockoutReason::kNone || r == LockoutReason::kTurbulence ||
         r == LockoutReason::kEmergency || r == LockoutReason::kCrew;
}

FlightStateRead damaged(std::string why) { return {std::nullopt, std::move(why)}; }

}  // namespace

std::string flight_state_json(const FlightState& state) {
  const json doc = {{"format", kFormat},
                    {"phase", to_string(state.phase)},
                    {"crew_lockout", to_string(state.crew)},
                    {"lockout_seq", state.lockout_seq},
                    {"lockout_active", state.lockout_active},
                    {"lockout_reason", to_string(state.lockout_reason)}};
  return doc.dump() + "\n";
}

FlightStateRead parse_flight_state(std::string_view text) {
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) return damaged("not a JSON object");
  if (const auto format = doc.find("format"); format == doc.end() || *format != kFormat) {
    return damaged("format: not 1");  // a comparison, not value(): "format": "1" must not throw
  }
  FlightState out;
  const auto text_of = [&](const char* key) -> std::optional<std::string> {
    if (!doc.contains(key) || !doc[key].is_string()) return std::nullopt;
    return doc[key].get<std::string>();
  };
  const auto phase = parse_flight_phase(text_of("phase").value_or(""));
  if (!phase) return damaged("phase: missing or unknown");
  out.phase = *phase;
  const auto crew = parse_lockout_reason(text_of("crew_lockout").value_or(""));
  if (!crew || !crew_reason(*crew)) return damaged("crew_lockout: missing or not a crew reason");
  out.crew = *crew;
  if (!doc.contains("lockout_seq") || !doc["lockout_seq"].is_number_unsigned() ||
      doc["lockout_seq"].get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max()) {
    return damaged("lockout_seq: missing or not a 32-bit unsigned integer");
  }
  out.lockout_seq = doc["lockout_seq"].get<std::uint32_t>();
  if (!doc.contains("lockout_active") || !doc["lockout_active"].is_boolean()) {
    return damaged("lockout_active: missing or not a boolean");
  }
  out.lockout_active = doc["lockout_active"].get<bool>();
  const auto reason = parse_lockout_reason(text_of("lockout_reason").value_or(""));
  if (!reason) return damaged("lockout_reason: missing or unknown");
  out.lockout_reason = *reason;
  return {out, {}};
}

}  // namespace cabin_hub
