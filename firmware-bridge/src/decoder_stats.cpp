#include "firmware_bridge/decoder_stats.hpp"

#include <numeric>

namespace firmware_bridge {

std::string_view to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kTooFewFields:
      return "too_few_fields";
    case DropReason::kTooManyFields:
      return "too_many_fields";
    case DropReason::kBadNumber:
      return "bad_number";
    case DropReason::kSpecialValue:
      return "special_value";
    case DropReason::kOutOfRange:
      return "out_of_range";
    case DropReason::kMissingTag:
      return "missing_tag";
    case DropReason::kBadLineEnd:
      return "bad_line_end";
    case DropReason::kOverlong:
      return "overlong";
    case DropReason::kNulByte:
      return "nul_byte";
    case DropReason::kBinaryNoise:
      return "binary_noise";
    case DropReason::kEmptyLine:
      return "empty_line";
    case DropReason::kBadStuffing:
      return "bad_stuffing";
    case DropReason::kBadLength:
      return "bad_length";
    case DropReason::kBadCrc:
      return "bad_crc";
    case DropReason::kBadVersion:
      return "bad_version";
    case DropReason::kUnknownType:
      return "unknown_type";
    case DropReason::kCount:
      break;
  }
  return "unknown";
}

std::uint64_t DecoderStats::dropped_total() const {
  return std::accumulate(dropped.begin(), dropped.end(), std::uint64_t{0});
}

}  // namespace firmware_bridge
