// Counters a decoder keeps: good frames, bytes, and every dropped frame by the reason it was
// dropped. One reason list for both protocols so tools print them the same way.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace firmware_bridge {

enum class DropReason : std::uint8_t {
  // thesis text protocol
  kTooFewFields,   // line ended before 72 + 3 fields (truncated line, or joined mid-line)
  kTooManyFields,  // more than 72 + 3 fields (two lines run together)
  kBadNumber,      // a field that is not a number in the sketch's format
  kSpecialValue,   // "nan", "ovf" or a sign: Serial.print output the sketch's values cannot give
  kOutOfRange,     // a number outside what the divider or a 10-bit ADC can give
  kMissingTag,     // the "LF" tag before the line end is missing
  kBadLineEnd,     // line not ended by CR LF (bare LF, or a CR inside the line)
  kOverlong,       // no line end within the longest possible line
  kNulByte,        // a NUL byte inside the line
  kBinaryNoise,    // a byte that is not printable ASCII
  kEmptyLine,      // a line end with nothing before it
  // v1 framed binary protocol
  kBadStuffing,  // COBS decoding failed
  kBadLength,    // payload length wrong for its message type
  kBadCrc,       // CRC-16 mismatch
  kBadVersion,   // protocol version is not 1
  kUnknownType,  // message type not known to this decoder
  kCount
};

std::string_view to_string(DropReason reason);

struct DecoderStats {
  std::uint64_t bytes = 0;              // bytes fed
  std::uint64_t frames = 0;             // good frames yielded
  std::uint64_t lost_frames = 0;        // v1: frames missing from the sequence numbers
  std::uint64_t sequence_restarts = 0;  // v1: sequence jumped back (board reset)
  std::array<std::uint64_t, static_cast<std::size_t>(DropReason::kCount)> dropped{};

  void count(DropReason reason) { ++dropped[static_cast<std::size_t>(reason)]; }
  std::uint64_t dropped_by(DropReason reason) const {
    return dropped[static_cast<std::size_t>(reason)];
  }
  std::uint64_t dropped_total() const;
};

}  // namespace firmware_bridge
