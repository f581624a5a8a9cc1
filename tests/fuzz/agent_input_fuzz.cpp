// libFuzzer target for what the seat agent reads: the DDS link's outbox file
// (dds_link::parse_outbox), a calibration set (seat_agent::CalibrationSet::from_json_text), its
// configuration file (seat_agent::parse_agent_config_keys: all of parse_agent_config but the mat
// and calibration files it would open) and a control-socket line (seat_agent::parse_request_line,
// then seat_agent::refusal: what LocalCabinLink::handle_line does before the agent runs it).
//
// Input: byte 0 picks the parser (0: outbox, 1: calibration set, 2: configuration, 3: control
// line, modulo 4; for a control line, bit 2 picks the caller: the agent's own user or another);
// the rest is the text. Checks, trapping on any violation:
//   - the calibration reader throws nothing but CalibrationError, the configuration reader
//     nothing but ConfigError, the other two nothing at all (errors are values);
//   - every outbox entry kept is the seat's own and passes proto::validate();
//   - a calibration set accepted passes its own validate() and reads back from its JSON;
//   - a configuration accepted is within its ranges, and after the command line's seat id and
//     device, validate() throws nothing but ConfigError;
//   - every answer to a control line is a JSON object with "ok": false and an error; a request
//     accepted holds the values the line gave (no number cut to fit).
//
// Seeds: tests/fuzz/corpus/agent_input/ (an outbox as the link writes it, the thesis default
// calibration set, config/seat-agent.example.json, seat-agent-ctl's requests).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "agent/agent_config.hpp"
#include "cabin_link/agent_request.hpp"
#include "common/local_control.hpp"
#include "dds_outbox.hpp"
#include "proto/validate.hpp"
#include "sensing/calibration_set.hpp"

namespace {

namespace sa = seat_agent;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void outbox(std::string_view text) {
  const std::string seat = "12C";
  const sa::dds_link::Log log = [](sa::EventLevel, std::string, std::string) {};
  const auto parsed = sa::dds_link::parse_outbox(text, seat, log);
  if (const auto* entries = std::get_if<sa::dds_link::OutboxEntries>(&parsed)) {
    for (const auto& r : entries->records) {
      check(r.seat_id().to_string() == seat && proto::validate(r).empty());
    }
    for (const auto& s : entries->calibration_sets) {
      check(s.seat_id().to_string() == seat && proto::validate(s).empty());
    }
  }
}

void calibration(std::string_view text) {
  sa::CalibrationSet set;
  try {
    set = sa::CalibrationSet::from_json_text(text, "fuzz.json");
  } catch (const sa::CalibrationError&) {
    return;
  }
  try {
    set.validate("accepted");
    const sa::CalibrationSet back = sa::CalibrationSet::from_json_text(set.to_json_text(), "back");
    check(back.sensor_count() == set.sensor_count() &&
          back.load_point_count() == set.load_point_count() &&
          back.curves.size() == set.curves.size());
  } catch (const sa::CalibrationError&) {
    check(false);  // what it accepted must be valid and print as a set it accepts
  }
}

void config(std::string_view text) {
  sa::AgentConfig c;
  try {
    c = sa::parse_agent_config_keys(text, "fuzz.json");
  } catch (const sa::ConfigError&) {
    return;
  }
  check(c.rate_hz >= sa::kMinRateHz && c.rate_hz <= sa::kMaxRateHz);
  check(std::isfinite(c.frame_period_ms()) && c.frame_period_ms() > 0);
  check(c.seat_id.empty() || sa::is_valid_seat_id(c.seat_id));
  check(!c.calibration && !c.calibration_file_absent);  // no file was looked at
  // What seat-agent does next: the command line's overrides, then the checks between keys.
  if (c.seat_id.empty()) c.seat_id = "12C";
  if (c.device.empty()) c.device = "/dev/ttyS0";
  try {
    c.validate("fuzz");
  } catch (const sa::ConfigError&) {
    return;
  }
  check(!c.control_socket_path().empty() && c.control_socket_path().size() <= 107);
}

// An answer that refuses: {"ok": false, "error": "...", ...}.
void check_refusal(const std::string& answer) {
  const nlohmann::json j = nlohmann::json::parse(answer, nullptr, false);
  check(j.is_object() && j.value("ok", true) == false);
  const auto error = j.find("error");
  check(error != j.end() && error->is_string() && !error->get<std::string>().empty());
}

// The integer the line gave for key, if it has one that fits in an int64_t.
std::optional<std::int64_t> given(const nlohmann::json& document, const char* key) {
  const auto it = document.find(key);
  if (it == document.end() || !it->is_number_integer()) return std::nullopt;
  if (it->is_number_unsigned() &&
      it->get<std::uint64_t>() >
          static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    return std::nullopt;
  }
  return it->get<std::int64_t>();
}

void control_line(std::string_view line, bool own_user) {
  const auto parsed = sa::parse_request_line(line);
  if (const auto* answer = std::get_if<std::string>(&parsed)) {
    check_refusal(*answer);
    return;
  }
  const auto& read = std::get<sa::RequestLine>(parsed);
  const sa::AgentRequest& r = read.request;
  check(read.document.is_object() && sa::to_string(r.kind) != "unknown");
  using K = sa::AgentRequest::Kind;
  if (r.kind == K::kLockout) {
    check(read.document.at("active").get<bool>() == r.active);
    if (read.document.contains("seq")) check(r.seq && given(read.document, "seq") == *r.seq);
  }
  if (r.kind == K::kMode || r.kind == K::kLevel) {
    if (read.document.contains("level")) {
      check(r.level && given(read.document, "level") == *r.level);
    }
    check(r.kind != K::kLevel || r.level);
  }
  if (r.kind == K::kRecord) check(!r.path.empty() && read.document.at("path") == r.path);
  // The agent's service user 1000; a caller that is that user may do anything, another reads.
  const common::PermissionPolicy policy(1000);
  const common::PeerCredentials peer{4242, own_user ? 1000U : 1001U, 1001, {1001}};
  constexpr std::int64_t kWallMs = 1'700'000'000'000;  // 2023-11-14
  if (const auto refused = sa::refusal(read, peer, policy, kWallMs)) {
    check_refusal(refused->answer);
    check(refused->event.empty() || !refused->message.empty());
    return;
  }
  check(own_user || r.kind == K::kStatus);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 4) {
    case 0:
      outbox(text);
      break;
    case 1:
      calibration(text);
      break;
    case 2:
      config(text);
      break;
    default:
      control_line(text, (data[0] & 4) == 0);
      break;
  }
  return 0;
}
