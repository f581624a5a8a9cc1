// libFuzzer target for files the seat agent reads: the DDS link's outbox file
// (dds_link::parse_outbox) and a calibration set (seat_agent::CalibrationSet::from_json_text).
//
// Input: byte 0 picks the parser (even: outbox, odd: calibration set); the rest is the text.
// Checks, trapping on any violation:
//   - the calibration reader throws nothing but CalibrationError, the outbox parser nothing at
//     all (errors are values);
//   - every outbox entry kept is the seat's own and passes proto::validate();
//   - a calibration set accepted passes its own validate() and reads back from its JSON.
//
// Seeds: tests/fuzz/corpus/agent_input/ (an outbox as the link writes it, the thesis default
// calibration set).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] % 2 == 0) {
    outbox(text);
  } else {
    calibration(text);
  }
  return 0;
}
