// What the seat's boards do with bytes, as firmware would: MC1 prints frames and reads the
// host's commands (thesis sketch, Appendix A) or speaks v1 with its watchdog; MC2 drives the
// valves and the compressor. Pure: fed by samples, bytes and a clock in milliseconds.
//
//   sim::BoardFirmware board({.protocol = Protocol::kV1});
//   board.receive(bytes_from_host, now_ms);
//   std::vector<std::uint8_t> wire = board.frame(sample, now_ms);
//   board.actuators().compressor_volts;
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <span>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace sim {

// The raw readings MC1 would take at one instant.
struct RawSample {
  std::array<std::uint16_t, firmware_bridge::kFsrCount> fsr_adc{};  // sensor ID order
  std::array<std::uint16_t, firmware_bridge::kMaxPneumaticChannels> pressure_adc{};
  std::uint16_t supply_adc = 0;
};

// What MC2 is driving right now.
struct ActuatorState {
  std::uint8_t valves = 0;  // firmware_bridge::ValveBit mask
  std::uint8_t compressor_volts = 0;
  bool watchdog_tripped = false;
  bool never_commanded = true;
};

struct BoardCounters {
  std::uint64_t frames = 0;
  std::uint64_t commands_applied = 0;
  std::uint64_t commands_rejected = 0;  // decoded but invalid values, or unknown thesis bytes
  std::uint64_t watchdog_trips = 0;
  std::uint64_t rx_overflow_bytes = 0;  // thesis: bytes lost to the sketch's 64-byte buffer
};

class BoardFirmware {
 public:
  struct Config {
    firmware_bridge::Protocol protocol = firmware_bridge::Protocol::kV1;
    // The thesis link carries no volts: MC2 runs the compressor at this level on "inflate".
    std::uint8_t thesis_inflate_volts = firmware_bridge::kMaxCompressorVolts;
  };
  // Arduino HardwareSerial's receive buffer.
  static constexpr std::size_t kThesisRxBufferBytes = 64;

  explicit BoardFirmware(Config config);

  // Bytes from the host arriving at now_ms.
  void receive(std::span<const std::uint8_t> bytes, std::uint32_t now_ms);
  // Runs the v1 watchdog; frame() calls it too.
  void tick(std::uint32_t now_ms);
  // The wire bytes of the next frame. Thesis: afterwards the sketch reads its two command bytes.
  std::vector<std::uint8_t> frame(const RawSample& sample, std::uint32_t now_ms);

  const ActuatorState& actuators() const { return actuators_; }
  const BoardCounters& counters() const { return counters_; }
  firmware_bridge::Protocol protocol() const { return config_.protocol; }

 private:
  void read_thesis_command();
  void apply_v1(const firmware_bridge::v1::Command& command, std::uint32_t now_ms);
  void go_safe();

  Config config_;
  ActuatorState actuators_;
  BoardCounters counters_;
  std::deque<std::uint8_t> thesis_rx_;
  firmware_bridge::v1::CommandDecoder command_decoder_;
  std::uint16_t frame_seq_ = 0;
  std::uint16_t applied_command_seq_ = 0;
  std::uint32_t last_command_ms_ = 0;
  std::uint16_t watchdog_ms_ = 0;
};

}  // namespace sim
