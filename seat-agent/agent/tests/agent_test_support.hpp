// Hand-made board frames and command decoding for the SeatAgent unit tests.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "agent/agent_config.hpp"
#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace agent_test {

namespace fb = firmware_bridge;

struct Readings {
  double cabin_kpa = 101.325;
  std::array<double, 2> gauge_kpa{};
  double supply_volts = 20.0;
  std::optional<fb::BoardStatus> status;  // v1 echo; default: the last command applied
};

// A seated back: a smooth bump of 20..260 uS over the wiring order (as seat-board-sim's fixed
// pattern), inside every calibration curve's valid range.
inline std::array<double, fb::kFsrCount> back_imprint_us() {
  std::array<double, fb::kFsrCount> g{};
  for (std::size_t k = 0; k < fb::kFsrCount; ++k) {
    const double section = static_cast<double>((k % 36) / 9);
    const double channel = static_cast<double>(k % 9);
    g[k] = 20.0 + 240.0 * std::exp(-std::pow((section - 1.5) / 1.2, 2.0)) *
                      std::exp(-std::pow((channel - 4.0) / 3.0, 2.0));
  }
  return g;
}

inline fb::BoardFrame make_frame(fb::Protocol protocol, std::uint32_t seq, const Readings& r) {
  fb::BoardFrame f;
  f.protocol = protocol;
  f.seq = seq;
  const auto g = back_imprint_us();
  std::array<std::uint16_t, fb::kFsrCount> adc{};
  for (std::size_t k = 0; k < fb::kFsrCount; ++k) {
    adc[k] = fb::adc_from_conductance_us(g[k]);
    f.conductance_us[k] = static_cast<float>(fb::conductance_us_from_adc(adc[k]));
  }
  f.pressure_adc[0] = fb::adc_from_pressure_kpa(r.cabin_kpa);
  f.pressure_adc[1] = fb::adc_from_pressure_kpa(r.cabin_kpa + r.gauge_kpa[0]);
  f.pressure_adc[2] = fb::adc_from_pressure_kpa(r.cabin_kpa + r.gauge_kpa[1]);
  f.pneumatic_channels = 3;
  if (protocol == fb::Protocol::kV1) {
    f.board_time_ms = seq * 40;
    f.fsr_adc = adc;
    f.pressure_adc[3] = fb::adc_from_pressure_kpa(r.cabin_kpa);
    f.pneumatic_channels = 4;
    f.supply_adc = fb::adc_from_supply_volts(r.supply_volts);
    f.status = r.status.value_or(fb::BoardStatus{});
  }
  return f;
}

// The one v1 command in bytes (nullopt if there is none or it does not decode).
inline std::optional<fb::v1::Command> decode_command(const std::vector<std::uint8_t>& bytes) {
  std::optional<fb::v1::Command> out;
  fb::v1::CommandDecoder decoder;
  decoder.feed(bytes, [&](const fb::v1::Command& c) { out = c; });
  return out;
}

inline seat_agent::AgentConfig test_config(fb::Protocol protocol) {
  seat_agent::AgentConfig config;
  config.seat_id = "12C";
  config.device = "/dev/null";
  config.protocol = protocol;
  if (protocol == fb::Protocol::kThesis) config.baud = 115200;
  config.validate("test");
  return config;
}

}  // namespace agent_test
