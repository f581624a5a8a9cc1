// libFuzzer target for what the cabin hub reads: its configuration file
// (cabin_hub::parse_hub_config), its flight-state file (cabin_hub::parse_flight_state) and a
// control-socket request line (parsed as HubRuntime::answer_control does, then
// cabin_hub::parse_control_request).
//
// Input: byte 0 picks the parser (0: config, 1: flight state, 2: control request, modulo 3); the
// rest is the text. Checks, trapping on any violation:
//   - the config parser throws nothing but HubConfigError;
//   - the other two throw nothing (errors are values);
//   - a flight state read prints and reads back as the same state;
//   - a request accepted has an actor the protocol allows.
//
// Seeds: tests/fuzz/corpus/hub_input/ (config/cabin-hub.example.json, written flight states,
// cabin-ctl's requests).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

#include "hub_service/control_request.hpp"
#include "hub_service/flight_state.hpp"
#include "hub_service/hub_config.hpp"
#include "proto/validate.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void config(std::string_view text) {
  try {
    const cabin_hub::HubConfig c = cabin_hub::parse_hub_config(text, "fuzz.json");
    check(c.state_period_ms > 0);
  } catch (const cabin_hub::HubConfigError&) {
  }
}

void flight_state(std::string_view text) {
  const cabin_hub::FlightStateRead read = cabin_hub::parse_flight_state(text);
  check(read.state.has_value() == read.error.empty());
  if (!read.state) return;
  const cabin_hub::FlightStateRead again =
      cabin_hub::parse_flight_state(cabin_hub::flight_state_json(*read.state));
  check(again.state && *again.state == *read.state);
}

void control_request(std::string_view line) {
  const nlohmann::json request = nlohmann::json::parse(line, nullptr, false);
  if (request.is_discarded() || !request.is_object()) return;  // answered before the parser
  const auto parsed = cabin_hub::parse_control_request(request);
  if (const auto* bad = std::get_if<cabin_hub::Reply>(&parsed)) {
    check(bad->error == cabin_hub::RequestError::kBadRequest && !bad->message.empty());
    return;
  }
  const auto& r = std::get<cabin_hub::ControlRequest>(parsed);
  check(!r.actor.empty() && r.actor.size() <= 128 && proto::is_valid_token(r.actor));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 3) {
    case 0:
      config(text);
      break;
    case 1:
      flight_state(text);
      break;
    default:
      control_request(text);
      break;
  }
  return 0;
}
