// The thesis MC1 text protocol (thesis Appendix A; shared/thesis README, "MC1 serial protocol").
//
// Board -> host, one frame per line at 2400 baud 8N1:
//   72 x "<conductance uS, 2 decimals>;"  ("00.00;" when the divider reads 0 V,
//                                         "inf;" when it reads full scale)
//    3 x "<raw 10-bit ADC>;"              (A2, A3, A4: pneumatic pressures)
//   "LF\r\n"                              (Serial.println("LF"))
// Field k comes from mat half k / 36, section (k % 36) / 9, channel k % 9: sensor ID k + 1.
//
// Host -> board, two ASCII characters read once per frame, right after the board prints one:
// "00" close valves, "01" deflate, "11" inflate. A host sends one command just after each line
// end and repeats the wanted state every frame; more would queue in the sketch's 64-byte buffer.
//
//   ThesisDecoder decoder;
//   decoder.feed(bytes, [](const BoardFrame& f) { ... });
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_bridge/decoder.hpp"

namespace firmware_bridge::thesis {

inline constexpr std::size_t kPressureFields = 3;
inline constexpr std::size_t kFieldCount = kFsrCount + kPressureFields;
// The longest line the sketch can print: 72 x "99900.00;" + 3 x "1023;" + "LF\r\n".
inline constexpr std::size_t kMaxLineBytes = 72 * 9 + 3 * 5 + 4;
inline constexpr std::uint32_t kDefaultBaud = 2400;
// The largest conductance the sketch can print below full scale (1022 counts -> 99900 uS).
inline constexpr double kMaxFiniteConductanceUs = 100'000.0;

enum class ValveCommand : std::uint8_t { kClose, kDeflate, kInflate };

std::string_view to_string(ValveCommand command);
std::optional<ValveCommand> parse_valve_command(std::string_view text);  // close|deflate|inflate

// The two bytes the host sends: "00", "01" or "11".
std::array<std::uint8_t, 2> encode_command(ValveCommand command);
// What the sketch does with the two bytes it reads (b1 = -1 when only one byte was waiting):
// nullopt when they match no command (the sketch then leaves its outputs as they were).
std::optional<ValveCommand> interpret_command(int b0, int b1);

// Arduino's Serial.print(double) with 2 decimals, as the AVR core prints it ("inf", "nan",
// "ovf", sign, integer part, '.', two digits, rounding by adding 0.005), in float precision.
std::string arduino_print_float(float value);

// The sketch's own arithmetic from a raw divider reading to the text it prints for that sensor:
// map() to integer millivolts, then resistance and conductance in AVR float precision.
std::string sketch_conductance_field(std::uint16_t adc);

// One whole line, as the sketch prints it, from 72 divider readings (sensor ID order) and the
// three raw pneumatic readings.
std::string encode_frame(std::span<const std::uint16_t, kFsrCount> fsr_adc,
                         std::span<const std::uint16_t, kPressureFields> pressure_adc);

class ThesisDecoder final : public Decoder {
 public:
  ThesisDecoder();
  void feed(std::span<const std::uint8_t> bytes, const FrameCallback& on_frame) override;
  const DecoderStats& stats() const override { return stats_; }
  Protocol protocol() const override { return Protocol::kThesis; }
  void resync() override;

 private:
  void finish_line(const FrameCallback& on_frame);
  std::optional<DropReason> parse_line(std::string_view line);

  std::vector<char> line_;                // bytes of the current line, without the LF
  bool discarding_ = false;               // an overlong line was counted; skip to the next LF
  std::optional<DropReason> line_fault_;  // first byte-level fault seen in this line
  DecoderStats stats_;
  BoardFrame frame_;
};

}  // namespace firmware_bridge::thesis
