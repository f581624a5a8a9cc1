// What one board frame carries, whichever protocol brought it.
//
// Both decoders (thesis MC1 text, framed binary v1) yield a BoardFrame, so everything above the
// serial link (sensing, recording, seat-link dump) is written once. Fields a protocol does not
// carry are marked as absent rather than zero-filled.
//
//   firmware_bridge::BoardFrame frame = ...;
//   float g = frame.conductance_us[sensor_id - 1];
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace firmware_bridge {

inline constexpr std::size_t kFsrCount = 72;
inline constexpr std::size_t kMaxPneumaticChannels = 4;
inline constexpr std::uint16_t kAdcFullScale = 1023;  // 10-bit ADC

enum class Protocol : std::uint8_t { kThesis, kV1 };

std::string_view to_string(Protocol protocol);
// Parses "thesis" or "v1"; nullopt for anything else.
std::optional<Protocol> parse_protocol(std::string_view text);
// The protocol's default line rate (thesis sketch: 2400 baud; v1: 115200 baud).
std::uint32_t default_baud(Protocol protocol);

// Pneumatic channel order. The thesis sketch reads three (A2, A3, A4); this project reads them as
// cabin, air-spring 1, air-spring 2 (the sketch does not say; docs/protocol-v1.md). v1 adds inlet.
enum class PneumaticChannel : std::uint8_t {
  kCabin = 0,
  kAirSpring1 = 1,
  kAirSpring2 = 2,
  kInlet = 3
};

// The five solenoid valves and the compressor as MC2 drives them (thesis Table 4-7 pins D2..D7,
// read as: D2 inlet, D3/D4 fill air-spring 1/2, D5/D6 vent air-spring 1/2, D7 compressor).
enum ValveBit : std::uint8_t {
  kValveInlet = 1u << 0,
  kValveFill1 = 1u << 1,
  kValveFill2 = 1u << 2,
  kValveVent1 = 1u << 3,
  kValveVent2 = 1u << 4,
};
inline constexpr std::uint8_t kAllValvesMask = 0x1F;
inline constexpr std::uint8_t kMaxCompressorVolts = 15;

// The board's actuator state as it reports it (v1 only).
struct BoardStatus {
  std::uint16_t applied_command_seq = 0;  // seq of the last command the board applied
  std::uint8_t valves = 0;                // ValveBit mask
  std::uint8_t compressor_volts = 0;      // 0..15 V
  bool watchdog_tripped = false;          // no valid command within the watchdog period
  bool never_commanded = true;            // no valid command since power-up
};

struct BoardFrame {
  Protocol protocol = Protocol::kThesis;
  // v1: the board's 16-bit sequence number unwrapped to 32 bits by the decoder.
  // thesis: the decoder's count of good lines (the sketch has no sequence number).
  std::uint32_t seq = 0;
  std::optional<std::uint32_t> board_time_ms;  // v1 only: the board's millisecond clock
  // Conductance of each FSR in microsiemens, indexed by sensor ID - 1 (thesis Table 4-5 IDs).
  // +infinity: the divider read full scale (sensor shorted or far beyond its range).
  std::array<float, kFsrCount> conductance_us{};
  // v1 only: raw 10-bit divider readings, indexed by sensor ID - 1.
  std::optional<std::array<std::uint16_t, kFsrCount>> fsr_adc;
  // Raw 10-bit pneumatic readings in PneumaticChannel order; pneumatic_channels are valid.
  std::array<std::uint16_t, kMaxPneumaticChannels> pressure_adc{};
  std::uint8_t pneumatic_channels = 0;
  std::optional<std::uint16_t> supply_adc;  // v1 only: raw 10-bit supply divider reading
  std::optional<BoardStatus> status;        // v1 only
};

}  // namespace firmware_bridge
