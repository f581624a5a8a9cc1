#include "firmware_bridge/v1_protocol.hpp"

#include <algorithm>
#include <cstring>

#include "firmware_bridge/electrical.hpp"

namespace firmware_bridge::v1 {
namespace {

// Payload offsets (docs/protocol-v1.md gives the tables).
constexpr std::size_t kOffVersion = 0;
constexpr std::size_t kOffType = 1;
constexpr std::size_t kOffSeq = 2;
// MatFrame
constexpr std::size_t kOffBoardTime = 4;
constexpr std::size_t kOffAppliedSeq = 8;
constexpr std::size_t kOffStatus = 10;
constexpr std::size_t kOffSamples = 12;
// Command
constexpr std::size_t kOffValves = 4;
constexpr std::size_t kOffVolts = 5;
constexpr std::size_t kOffWatchdog = 6;
constexpr std::size_t kOffReserved = 8;

constexpr std::size_t kCrcBytes = 2;
// version + type + crc: anything shorter cannot be checked at all.
constexpr std::size_t kMinPayloadBytes = 1 + 1 + kCrcBytes;
constexpr std::size_t kSampleBits = 10;
constexpr std::uint16_t kSampleMask = (1u << kSampleBits) - 1;

// Status word bits.
constexpr std::uint16_t kStatusValvesMask = kAllValvesMask;
constexpr std::uint16_t kStatusWatchdogTripped = 1u << 5;
constexpr std::uint16_t kStatusNeverCommanded = 1u << 6;
constexpr unsigned kStatusVoltsShift = 8;
constexpr std::uint16_t kStatusVoltsMask = 0x0F;

constexpr std::uint8_t kCobsMaxCode = 0xFF;

static_assert(kPackedSampleBytes == 97);
static_assert(kMatFramePayloadBytes == 111);
static_assert(kCommandPayloadBytes == 11);
static_assert(kOffSamples + kPackedSampleBytes + kCrcBytes == kMatFramePayloadBytes);
static_assert(kOffReserved + 1 + kCrcBytes == kCommandPayloadBytes);
static_assert(kMaxCompressorVolts <= kStatusVoltsMask);

// Slicing-by-8 tables: kCrcTables[k][x] is the CRC register after byte x followed by k zero
// bytes, from a zero register. The CRC is linear, so 8 bytes fold in with 8 independent lookups.
constexpr std::size_t kCrcSlices = 8;
using CrcTables = std::array<std::array<std::uint16_t, 256>, kCrcSlices>;

constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (unsigned byte = 0; byte < 256; ++byte) {
    auto crc = static_cast<std::uint16_t>(byte << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint16_t>((crc & 0x8000u) ? (crc << 1) ^ 0x1021u : crc << 1);
    }
    t[0][byte] = crc;
  }
  for (std::size_t k = 1; k < kCrcSlices; ++k) {
    for (unsigned byte = 0; byte < 256; ++byte) {
      const std::uint16_t prev = t[k - 1][byte];
      t[k][byte] = static_cast<std::uint16_t>((prev << 8) ^ t[0][prev >> 8]);
    }
  }
  return t;
}
constexpr CrcTables kCrcTables = make_crc_tables();

std::uint16_t load_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
std::uint32_t load_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void store_u16(std::uint8_t* p, std::uint16_t value) {
  p[0] = static_cast<std::uint8_t>(value);
  p[1] = static_cast<std::uint8_t>(value >> 8);
}
void store_u32(std::uint8_t* p, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

// Sample i occupies bits 10 i .. 10 i + 9 of the little-endian bit stream; its first bit is at
// most bit 6 of its first byte, so two bytes always hold it.
std::uint16_t unpack_sample(const std::uint8_t* packed, std::size_t index) {
  const std::size_t bit = index * kSampleBits;
  const std::uint8_t* p = packed + bit / 8;
  return static_cast<std::uint16_t>(((p[0] | (p[1] << 8)) >> (bit % 8)) & kSampleMask);
}
void pack_sample(std::uint8_t* packed, std::size_t index, std::uint16_t value) {
  const std::size_t bit = index * kSampleBits;
  const unsigned shifted = static_cast<unsigned>(std::min(value, kAdcFullScale)) << (bit % 8);
  packed[bit / 8] = static_cast<std::uint8_t>(packed[bit / 8] | (shifted & 0xFF));
  packed[bit / 8 + 1] = static_cast<std::uint8_t>(packed[bit / 8 + 1] | (shifted >> 8));
}

// CRC over all bytes but the last two, stored big-endian in the last two; then the header.
void seal(std::span<std::uint8_t> payload) {
  const std::size_t body = payload.size() - kCrcBytes;
  const std::uint16_t crc = crc16(payload.first(body));
  payload[body] = static_cast<std::uint8_t>(crc >> 8);
  payload[body + 1] = static_cast<std::uint8_t>(crc);
}

std::vector<std::uint8_t> to_wire(std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> wire;
  wire.reserve(payload.size() + payload.size() / 254 + 2);
  cobs_encode(payload, wire);
  wire.push_back(0x00);
  return wire;
}

// COBS decode into out, which must hold at least in.size() bytes (a block of n stuffed bytes
// decodes to at most n - 1). Returns the decoded length, nullopt if the stuffing is invalid:
// empty block, a zero byte, or a code that runs past the end of the block.
std::optional<std::size_t> cobs_decode_into(std::span<const std::uint8_t> in, std::uint8_t* out) {
  const std::size_t n = in.size();
  if (n == 0) return std::nullopt;
  const std::uint8_t* src = in.data();
  std::size_t i = 0;
  std::size_t o = 0;
  while (i < n) {
    const std::uint8_t code = src[i++];
    if (code == 0) return std::nullopt;
    const std::size_t run = code - 1u;
    if (run > n - i) return std::nullopt;
    if (run != 0) {
      if (std::memchr(src + i, 0, run) != nullptr) return std::nullopt;
      std::memcpy(out + o, src + i, run);
      i += run;
      o += run;
    }
    if (code != kCobsMaxCode && i < n) out[o++] = 0x00;
  }
  return o;
}

// Checks common to both decoders, in the documented order. nullopt: the payload is a message of
// the expected type and length.
std::optional<DropReason> check_payload(std::span<const std::uint8_t> payload,
                                        std::uint8_t expected_type, std::size_t expected_bytes) {
  if (payload.size() < kMinPayloadBytes) return DropReason::kBadLength;
  const std::size_t body = payload.size() - kCrcBytes;
  const auto sent_crc = static_cast<std::uint16_t>((payload[body] << 8) | payload[body + 1]);
  if (crc16(payload.first(body)) != sent_crc) return DropReason::kBadCrc;
  if (payload[kOffVersion] != kVersion) return DropReason::kBadVersion;
  if (payload[kOffType] != expected_type) return DropReason::kUnknownType;
  if (payload.size() != expected_bytes) return DropReason::kBadLength;
  return std::nullopt;
}

// Splits bytes into stuffed blocks at each 0x00, whatever the chunking: a block wholly inside
// `bytes` is handed over in place; one that spans calls is gathered in `block`. A block longer
// than kMaxWireBytes is counted once as kBadLength and skipped up to the next delimiter. Empty
// blocks are passed on too (on_block ignores them).
template <typename OnBlock>
void split_blocks(std::span<const std::uint8_t> bytes, std::vector<std::uint8_t>& block,
                  bool& overlong, DecoderStats& stats, OnBlock&& on_block) {
  stats.bytes += bytes.size();
  const std::uint8_t* p = bytes.data();
  const std::uint8_t* const end = p + bytes.size();
  while (p < end) {
    const auto n_left = static_cast<std::size_t>(end - p);
    const auto* delimiter = static_cast<const std::uint8_t*>(std::memchr(p, 0, n_left));
    const std::uint8_t* const run_end = delimiter != nullptr ? delimiter : end;
    const auto run = static_cast<std::size_t>(run_end - p);
    if (!overlong) {
      if (block.size() + run > kMaxWireBytes) {
        stats.count(DropReason::kBadLength);
        overlong = true;
        block.clear();
      } else if (delimiter != nullptr && block.empty()) {
        on_block(std::span<const std::uint8_t>(p, run));
      } else {
        block.insert(block.end(), p, run_end);
        if (delimiter != nullptr) {
          on_block(std::span<const std::uint8_t>(block));
          block.clear();
        }
      }
    }
    if (delimiter == nullptr) break;
    overlong = false;
    p = delimiter + 1;
  }
}

// conductance_us_from_adc for every 10-bit reading, computed once.
const std::array<float, kAdcFullScale + 1>& conductance_table() {
  static const std::array<float, kAdcFullScale + 1> table = [] {
    std::array<float, kAdcFullScale + 1> t{};
    for (std::size_t adc = 0; adc < t.size(); ++adc) {
      t[adc] = static_cast<float>(conductance_us_from_adc(static_cast<std::uint16_t>(adc)));
    }
    return t;
  }();
  return table;
}

}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes) {
  const auto& t = kCrcTables;
  std::uint16_t crc = 0xFFFF;
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  for (; n >= kCrcSlices; n -= kCrcSlices, p += kCrcSlices) {
    crc = static_cast<std::uint16_t>(t[7][(crc >> 8) ^ p[0]] ^ t[6][(crc & 0xFF) ^ p[1]] ^
                                     t[5][p[2]] ^ t[4][p[3]] ^ t[3][p[4]] ^ t[2][p[5]] ^
                                     t[1][p[6]] ^ t[0][p[7]]);
  }
  for (; n > 0; --n, ++p) crc = static_cast<std::uint16_t>((crc << 8) ^ t[0][(crc >> 8) ^ *p]);
  return crc;
}

void cobs_encode(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out) {
  std::size_t code_pos = out.size();
  out.push_back(0);  // placeholder for the first code byte
  bool open = true;  // a group is open and needs its code byte written
  std::uint8_t code = 1;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const std::uint8_t byte = in[k];
    if (byte != 0) {
      out.push_back(byte);
      ++code;
    }
    if (byte == 0 || code == kCobsMaxCode) {
      out[code_pos] = code;
      code = 1;
      // After a full 254-byte run at the very end, no new group is opened.
      open = byte == 0 || k + 1 < in.size();
      if (open) {
        code_pos = out.size();
        out.push_back(0);
      }
    }
  }
  if (open) out[code_pos] = code;
}

std::optional<std::vector<std::uint8_t>> cobs_decode(std::span<const std::uint8_t> in) {
  std::vector<std::uint8_t> out(in.size());
  const std::optional<std::size_t> size = cobs_decode_into(in, out.data());
  if (!size) return std::nullopt;
  out.resize(*size);
  return out;
}

std::vector<std::uint8_t> encode_mat_frame(const MatFrame& frame) {
  std::array<std::uint8_t, kMatFramePayloadBytes> p{};
  p[kOffVersion] = kVersion;
  p[kOffType] = kTypeMatFrame;
  store_u16(&p[kOffSeq], frame.seq);
  store_u32(&p[kOffBoardTime], frame.board_time_ms);
  store_u16(&p[kOffAppliedSeq], frame.status.applied_command_seq);
  const BoardStatus& s = frame.status;
  const auto volts = static_cast<std::uint16_t>(std::min(s.compressor_volts, kMaxCompressorVolts));
  const auto status = static_cast<std::uint16_t>(
      (s.valves & kStatusValvesMask) | (s.watchdog_tripped ? kStatusWatchdogTripped : 0u) |
      (s.never_commanded ? kStatusNeverCommanded : 0u) | (volts << kStatusVoltsShift));
  store_u16(&p[kOffStatus], status);
  std::uint8_t* packed = &p[kOffSamples];
  std::size_t index = 0;
  for (const std::uint16_t adc : frame.fsr_adc) pack_sample(packed, index++, adc);
  for (const std::uint16_t adc : frame.pressure_adc) pack_sample(packed, index++, adc);
  pack_sample(packed, index, frame.supply_adc);
  seal(p);
  return to_wire(p);
}

std::vector<std::uint8_t> encode_command(const Command& command) {
  std::array<std::uint8_t, kCommandPayloadBytes> p{};
  p[kOffVersion] = kVersion;
  p[kOffType] = kTypeCommand;
  store_u16(&p[kOffSeq], command.seq);
  p[kOffValves] = command.valves;
  p[kOffVolts] = command.compressor_volts;
  store_u16(&p[kOffWatchdog], command.watchdog_ms);
  p[kOffReserved] = 0;
  seal(p);
  return to_wire(p);
}

bool command_is_valid(const Command& command) {
  return command.compressor_volts <= kMaxCompressorVolts && command.watchdog_ms >= kMinWatchdogMs &&
         command.watchdog_ms <= kMaxWatchdogMs && (command.valves & ~kAllValvesMask) == 0;
}

// ---------------------------------------------------------------------------------------------
// V1Decoder

V1Decoder::V1Decoder() {
  block_.reserve(kMaxWireBytes);
  frame_.protocol = Protocol::kV1;
  frame_.board_time_ms.emplace(0);
  frame_.fsr_adc.emplace();
  frame_.pneumatic_channels = static_cast<std::uint8_t>(kMaxPneumaticChannels);
  frame_.supply_adc.emplace(0);
  frame_.status.emplace();
  (void)conductance_table();  // build it now rather than on the first frame
}

void V1Decoder::feed(std::span<const std::uint8_t> bytes, const FrameCallback& on_frame) {
  split_blocks(bytes, block_, overlong_, stats_,
               [&](std::span<const std::uint8_t> stuffed) { finish_block(stuffed, on_frame); });
}

void V1Decoder::finish_block(std::span<const std::uint8_t> stuffed, const FrameCallback& on_frame) {
  if (stuffed.empty()) return;  // 00 00: resync idiom, not a frame
  const std::optional<std::size_t> size = cobs_decode_into(stuffed, payload_.data());
  if (!size) {
    stats_.count(DropReason::kBadStuffing);
    return;
  }
  const std::span<const std::uint8_t> p(payload_.data(), *size);
  if (const auto reason = check_payload(p, kTypeMatFrame, kMatFramePayloadBytes)) {
    stats_.count(*reason);
    return;
  }

  track_sequence(load_u16(&p[kOffSeq]));
  *frame_.board_time_ms = load_u32(&p[kOffBoardTime]);
  BoardStatus& status = *frame_.status;
  status.applied_command_seq = load_u16(&p[kOffAppliedSeq]);
  const std::uint16_t word = load_u16(&p[kOffStatus]);
  status.valves = static_cast<std::uint8_t>(word & kStatusValvesMask);
  status.watchdog_tripped = (word & kStatusWatchdogTripped) != 0;
  status.never_commanded = (word & kStatusNeverCommanded) != 0;
  status.compressor_volts =
      static_cast<std::uint8_t>((word >> kStatusVoltsShift) & kStatusVoltsMask);

  const std::uint8_t* packed = &p[kOffSamples];
  const auto& conductance = conductance_table();
  auto& fsr = *frame_.fsr_adc;
  std::size_t index = 0;
  for (std::size_t i = 0; i < kFsrCount; ++i, ++index) {
    fsr[i] = unpack_sample(packed, index);
    frame_.conductance_us[i] = conductance[fsr[i]];
  }
  for (std::size_t c = 0; c < kMaxPneumaticChannels; ++c, ++index) {
    frame_.pressure_adc[c] = unpack_sample(packed, index);
  }
  *frame_.supply_adc = unpack_sample(packed, index);

  ++stats_.frames;
  if (on_frame) on_frame(frame_);
}

void V1Decoder::track_sequence(std::uint16_t seq) {
  constexpr std::uint16_t kHalfRange = 0x8000;
  if (last_seq_) {
    const auto delta = static_cast<std::uint16_t>(seq - *last_seq_);
    if (delta == 0 || delta >= kHalfRange) {
      ++stats_.sequence_restarts;
      seq_high_ = 0;
    } else {
      stats_.lost_frames += delta - 1u;
      if (seq < *last_seq_) ++seq_high_;  // wrapped past 65535
    }
  }
  last_seq_ = seq;
  frame_.seq = (seq_high_ << 16) | seq;
}

// ---------------------------------------------------------------------------------------------
// CommandDecoder

CommandDecoder::CommandDecoder() { block_.reserve(kMaxWireBytes); }

void CommandDecoder::feed(std::span<const std::uint8_t> bytes, const CommandCallback& on_command) {
  split_blocks(bytes, block_, overlong_, stats_,
               [&](std::span<const std::uint8_t> stuffed) { finish_block(stuffed, on_command); });
}

void CommandDecoder::finish_block(std::span<const std::uint8_t> stuffed,
                                  const CommandCallback& on_command) {
  if (stuffed.empty()) return;
  const std::optional<std::size_t> size = cobs_decode_into(stuffed, payload_.data());
  if (!size) {
    stats_.count(DropReason::kBadStuffing);
    return;
  }
  const std::span<const std::uint8_t> p(payload_.data(), *size);
  if (const auto reason = check_payload(p, kTypeCommand, kCommandPayloadBytes)) {
    stats_.count(*reason);
    return;
  }
  const Command command{.seq = load_u16(&p[kOffSeq]),
                        .valves = p[kOffValves],
                        .compressor_volts = p[kOffVolts],
                        .watchdog_ms = load_u16(&p[kOffWatchdog])};
  ++stats_.frames;
  if (on_command) on_command(command);
}

}  // namespace firmware_bridge::v1
