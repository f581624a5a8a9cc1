#include "firmware_bridge/thesis_protocol.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>

namespace firmware_bridge::thesis {
namespace {

// Field k of a line -> index into BoardFrame::conductance_us (sensor ID - 1). The sketch walks
// mat half (A0 then A1), then section (the 4051's select lines), then channel (the 9-way mux);
// thesis Table 4-5 numbers the sensors in that same order, so the table is the identity, but it
// is spelled out so a change of numbering has exactly one place to go.
constexpr std::size_t kSensorsPerSection = 9;
constexpr std::size_t kSectionsPerHalf = 4;
constexpr std::size_t kSensorsPerHalf = kSensorsPerSection * kSectionsPerHalf;

constexpr std::array<std::uint8_t, kFsrCount> make_sensor_index_of_field() {
  std::array<std::uint8_t, kFsrCount> table{};
  for (std::size_t k = 0; k < kFsrCount; ++k) {
    const std::size_t half = k / kSensorsPerHalf;
    const std::size_t section = (k % kSensorsPerHalf) / kSensorsPerSection;
    const std::size_t channel = k % kSensorsPerSection;
    table[k] = static_cast<std::uint8_t>(half * kSensorsPerHalf + section * kSensorsPerSection +
                                         channel);  // sensor ID - 1
  }
  return table;
}
constexpr std::array<std::uint8_t, kFsrCount> kSensorIndexOfField = make_sensor_index_of_field();

constexpr bool is_permutation_of_sensors() {
  std::array<bool, kFsrCount> seen{};
  for (const std::uint8_t index : kSensorIndexOfField) {
    if (index >= kFsrCount || seen[index]) return false;
    seen[index] = true;
  }
  return true;
}
static_assert(kSensorsPerHalf * 2 == kFsrCount);
static_assert(is_permutation_of_sensors());

// Largest finite conductance in hundredths of a microsiemens; larger values are out of range.
constexpr auto kMaxFiniteHundredths = static_cast<std::uint64_t>(kMaxFiniteConductanceUs * 100.0);
static_assert(kMaxFiniteHundredths == 10'000'000);
// Every accepted value in hundredths converts to float exactly (below 2^24).
static_assert(kMaxFiniteHundredths < (std::uint64_t{1} << 24));
constexpr std::uint16_t kMaxPressureDigits = 4;

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }
constexpr unsigned digit_value(char c) { return static_cast<unsigned>(c - '0'); }

// Arduino's Print::printFloat overflow limit ("constant determined empirically" in the core):
// the largest float below 2^32.
constexpr float kPrintFloatLimit = 4294967040.0f;

void append_unsigned(std::string& out, std::uint32_t value) {
  char buffer[10];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

// printFloat(number, 2) from the AVR core (hardware/arduino/avr/cores/arduino/Print.cpp), where
// double is a 32-bit float. Each step is a separate statement so no FMA contraction can change
// the float rounding.
void append_arduino_float(std::string& out, float number) {
  if (number != number) {
    out += "nan";
    return;
  }
  if (number == std::numeric_limits<float>::infinity() ||
      number == -std::numeric_limits<float>::infinity()) {
    out += "inf";
    return;
  }
  if (number > kPrintFloatLimit || number < -kPrintFloatLimit) {
    out += "ovf";
    return;
  }
  if (number < 0.0f) {
    out += '-';
    number = -number;
  }
  float rounding = 0.5f;
  for (int i = 0; i < 2; ++i) rounding /= 10.0f;
  number += rounding;
  const auto int_part = static_cast<std::uint32_t>(number);
  float remainder = number - static_cast<float>(int_part);
  append_unsigned(out, int_part);
  out += '.';
  for (int i = 0; i < 2; ++i) {
    remainder *= 10.0f;
    const auto to_print = static_cast<unsigned>(remainder);
    append_unsigned(out, to_print);
    remainder -= static_cast<float>(to_print);
  }
}

// One conductance field of the sketch, ';' not included.
void append_sketch_conductance(std::string& out, std::uint16_t adc) {
  // map(adc, 0, 1023, 0, 5000) in long arithmetic: integer millivolts, truncated. (The sketch
  // keeps it in a 16-bit int; identical for every reading a 10-bit ADC can give.)
  const std::int32_t millivolts = static_cast<std::int32_t>(adc) * 5000 / 1023;
  if (millivolts == 0) {
    out += "00.00";
    return;
  }
  float resistance = static_cast<float>(5000 - millivolts);
  resistance *= 10000.0f;
  resistance /= static_cast<float>(millivolts);
  float conductance = 1000000.0f;
  if (resistance == 0.0f) {
    conductance = std::numeric_limits<float>::infinity();  // 1e6 / 0 on the AVR
  } else {
    conductance /= resistance;
  }
  append_arduino_float(out, conductance);
}

}  // namespace

std::string_view to_string(ValveCommand command) {
  switch (command) {
    case ValveCommand::kClose:
      return "close";
    case ValveCommand::kDeflate:
      return "deflate";
    case ValveCommand::kInflate:
      return "inflate";
  }
  return "unknown";
}

std::optional<ValveCommand> parse_valve_command(std::string_view text) {
  if (text == "close") return ValveCommand::kClose;
  if (text == "deflate") return ValveCommand::kDeflate;
  if (text == "inflate") return ValveCommand::kInflate;
  return std::nullopt;
}

std::array<std::uint8_t, 2> encode_command(ValveCommand command) {
  switch (command) {
    case ValveCommand::kClose:
      return {'0', '0'};
    case ValveCommand::kDeflate:
      return {'0', '1'};
    case ValveCommand::kInflate:
      return {'1', '1'};
  }
  return {'0', '0'};  // unreachable for a valid enumerator; closed valves are the safe state
}

std::optional<ValveCommand> interpret_command(int b0, int b1) {
  if (b0 == '0' && b1 == '0') return ValveCommand::kClose;
  if ((b0 == '0' && b1 == '1') || (b0 == '1' && b1 == '0')) return ValveCommand::kDeflate;
  if (b0 == '1' && b1 == '1') return ValveCommand::kInflate;
  return std::nullopt;
}

std::string arduino_print_float(float value) {
  std::string out;
  append_arduino_float(out, value);
  return out;
}

std::string sketch_conductance_field(std::uint16_t adc) {
  std::string out;
  append_sketch_conductance(out, adc);
  return out;
}

std::string encode_frame(std::span<const std::uint16_t, kFsrCount> fsr_adc,
                         std::span<const std::uint16_t, kPressureFields> pressure_adc) {
  std::string out;
  out.reserve(kMaxLineBytes);
  // The sketch prints field k from sensor kSensorIndexOfField[k].
  for (std::size_t k = 0; k < kFsrCount; ++k) {
    append_sketch_conductance(out, fsr_adc[kSensorIndexOfField[k]]);
    out += ';';
  }
  for (const std::uint16_t pressure : pressure_adc) {
    append_unsigned(out, pressure);  // Serial.print(int)
    out += ';';
  }
  out += "LF\r\n";  // Serial.println("LF")
  return out;
}

// ---------------------------------------------------------------------------------------------
// Decoder
//
// One reason per dropped line, checked in this order (the first that applies wins):
//   1. byte-level faults (NUL, binary noise, a CR not followed by LF), first in the line first;
//   2. overlong (the line reached kMaxLineBytes + 1 bytes without an LF; counted at that byte,
//      unless 1. already applies to those bytes);
//   3. empty line (nothing, or only CR, before the LF);
//   4. bad line end (no CR before the LF);
//   5. field count (too few / too many ';'-terminated fields);
//   6. missing tag (the text after the 75th ';' is not "LF");
//   7. the first bad field, left to right (bad number, special value, out of range).
// Steps 1-2 run as bytes arrive, the rest once per LF, so the result never depends on chunking.

ThesisDecoder::ThesisDecoder() {
  line_.reserve(kMaxLineBytes + 1);
  frame_.protocol = Protocol::kThesis;
  frame_.pneumatic_channels = static_cast<std::uint8_t>(kPressureFields);
}

void ThesisDecoder::feed(std::span<const std::uint8_t> bytes, const FrameCallback& on_frame) {
  stats_.bytes += bytes.size();
  const std::uint8_t* p = bytes.data();
  const std::uint8_t* const end = p + bytes.size();
  while (p != end) {
    if (discarding_) {
      const void* lf = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
      if (lf == nullptr) return;
      p = static_cast<const std::uint8_t*>(lf) + 1;
      discarding_ = false;
      continue;
    }
    // Take bytes up to the LF, or up to the first byte that makes the line overlong.
    const std::size_t room = kMaxLineBytes + 1 - line_.size();
    const std::uint8_t* const limit = p + std::min(room, static_cast<std::size_t>(end - p));
    const std::uint8_t* q = p;
    if (!line_fault_) {
      bool after_cr = !line_.empty() && line_.back() == '\r';
      for (; q != limit; ++q) {
        const std::uint8_t b = *q;
        if (b == '\n') break;
        if (after_cr) {  // a CR not followed by LF
          line_fault_ = DropReason::kBadLineEnd;
          break;
        }
        if (b >= 0x20 && b < 0x7F) [[likely]]
          continue;
        if (b == '\r') {
          after_cr = true;
          continue;
        }
        line_fault_ = b == 0 ? DropReason::kNulByte : DropReason::kBinaryNoise;
        break;
      }
    }
    if (line_fault_ && q != limit && *q != '\n') {
      // The line is already lost: only its length and its end matter now.
      const void* lf = std::memchr(q, '\n', static_cast<std::size_t>(limit - q));
      q = lf == nullptr ? limit : static_cast<const std::uint8_t*>(lf);
    }
    line_.insert(line_.end(), reinterpret_cast<const char*>(p), reinterpret_cast<const char*>(q));
    if (q != limit) {  // *q is the LF
      p = q + 1;
      finish_line(on_frame);
      continue;
    }
    p = q;
    if (line_.size() > kMaxLineBytes) {
      stats_.count(line_fault_.value_or(DropReason::kOverlong));
      line_.clear();
      line_fault_.reset();
      discarding_ = true;
    }
  }
}

void ThesisDecoder::resync() {
  line_.clear();
  line_fault_.reset();
  discarding_ = true;
}

void ThesisDecoder::finish_line(const FrameCallback& on_frame) {
  std::optional<DropReason> fault = line_fault_;
  if (!fault) {
    const std::size_t size = line_.size();
    if (size == 0 || (size == 1 && line_[0] == '\r')) {
      fault = DropReason::kEmptyLine;
    } else if (line_[size - 1] != '\r') {
      fault = DropReason::kBadLineEnd;
    } else {
      fault = parse_line(std::string_view(line_.data(), size - 1));
    }
  }
  line_.clear();
  line_fault_.reset();
  if (fault) {
    stats_.count(*fault);
    return;
  }
  ++stats_.frames;
  frame_.seq = static_cast<std::uint32_t>(stats_.frames);
  if (on_frame) on_frame(frame_);
}

// `line` is the line without its CR LF and holds printable ASCII only. Fills frame_ in place; the
// frame is only yielded when the whole line is good.
std::optional<DropReason> ThesisDecoder::parse_line(std::string_view line) {
  const char* c = line.data();
  const char* const end = c + line.size();
  std::optional<DropReason> field_fault;  // the first bad field (step 7)

  // Skips to just past the next ';'. False when there is none: what is left is the tag.
  const auto skip_field = [&]() {
    const void* semicolon = std::memchr(c, ';', static_cast<std::size_t>(end - c));
    if (semicolon == nullptr) return false;
    c = static_cast<const char*>(semicolon) + 1;
    return true;
  };

  for (std::size_t k = 0; k < kFsrCount; ++k) {
    // Good path: digits '.' digit digit ';' or "inf;".
    const char* const start = c;
    if (c != end && is_digit(*c)) {
      // Whole microsiemens, saturating well above the limit so no digit count can overflow it.
      std::uint64_t units = 0;
      do {
        units = units * 10 + digit_value(*c);
        if (units > kMaxFiniteHundredths) units = kMaxFiniteHundredths * 10;
        ++c;
      } while (c != end && is_digit(*c));
      if (end - c >= 4 && c[0] == '.' && is_digit(c[1]) && is_digit(c[2]) && c[3] == ';') {
        const std::uint64_t hundredths = units * 100 + digit_value(c[1]) * 10 + digit_value(c[2]);
        c += 4;
        if (hundredths <= kMaxFiniteHundredths) {
          frame_.conductance_us[kSensorIndexOfField[k]] =
              static_cast<float>(static_cast<std::uint32_t>(hundredths)) / 100.0f;
          continue;
        }
        if (!field_fault) field_fault = DropReason::kOutOfRange;
        continue;
      }
    } else if (end - c >= 4 && c[3] == ';' && std::memcmp(c, "inf", 3) == 0) {
      frame_.conductance_us[kSensorIndexOfField[k]] = std::numeric_limits<float>::infinity();
      c += 4;
      continue;
    }
    // Not a good conductance: find where this field ends, or find it was the tag.
    c = start;
    if (!skip_field()) return DropReason::kTooFewFields;
    if (!field_fault) {
      const std::string_view text(start, static_cast<std::size_t>(c - 1 - start));
      field_fault = (text == "nan" || text == "ovf" || (!text.empty() && text[0] == '-'))
                        ? DropReason::kSpecialValue
                        : DropReason::kBadNumber;
    }
  }

  for (std::size_t k = 0; k < kPressureFields; ++k) {
    const char* const start = c;
    unsigned value = 0;
    std::size_t digits = 0;
    while (c != end && is_digit(*c)) {
      if (digits < kMaxPressureDigits) value = value * 10 + digit_value(*c);
      ++digits;
      ++c;
    }
    if (c != end && *c == ';' && digits > 0) {
      ++c;
      if (digits <= kMaxPressureDigits && value <= kAdcFullScale) {
        frame_.pressure_adc[k] = static_cast<std::uint16_t>(value);
      } else if (!field_fault) {
        field_fault = DropReason::kOutOfRange;
      }
      continue;
    }
    c = start;
    if (!skip_field()) return DropReason::kTooFewFields;
    if (!field_fault) field_fault = DropReason::kBadNumber;
  }

  const std::string_view tag(c, static_cast<std::size_t>(end - c));
  if (tag != "LF") {
    if (tag.find(';') != std::string_view::npos) return DropReason::kTooManyFields;
    return DropReason::kMissingTag;
  }
  return field_fault;
}

}  // namespace firmware_bridge::thesis
