#include "firmware_bridge/v1_protocol.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_bridge/electrical.hpp"

// Counts heap allocations so a test can show that steady-state decoding makes none. Not inlined,
// so the compiler sees new paired with delete rather than with free().
namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

[[gnu::noinline]] void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace firmware_bridge::v1 {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes from_hex(std::string_view hex) {
  Bytes out;
  int nibbles = 0;
  unsigned value = 0;
  for (const char c : hex) {
    unsigned digit = 0;
    if (c >= '0' && c <= '9') {
      digit = static_cast<unsigned>(c - '0');
    } else if (c >= 'A' && c <= 'F') {
      digit = static_cast<unsigned>(c - 'A' + 10);
    } else if (c >= 'a' && c <= 'f') {
      digit = static_cast<unsigned>(c - 'a' + 10);
    } else {
      continue;  // spaces and line breaks
    }
    value = value << 4 | digit;
    if (++nibbles == 2) {
      out.push_back(static_cast<std::uint8_t>(value));
      nibbles = 0;
      value = 0;
    }
  }
  return out;
}

Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& part : parts) out.insert(out.end(), part.begin(), part.end());
  return out;
}

// Payload -> wire bytes (COBS + delimiter), and back.
Bytes stuff(const Bytes& payload) {
  Bytes wire;
  cobs_encode(payload, wire);
  wire.push_back(0x00);
  return wire;
}
Bytes unstuff(const Bytes& wire) {
  EXPECT_FALSE(wire.empty());
  EXPECT_EQ(wire.back(), 0x00);
  auto payload = cobs_decode(std::span(wire).first(wire.size() - 1));
  EXPECT_TRUE(payload.has_value());
  return payload.value_or(Bytes{});
}

// Rewrites the trailing big-endian CRC so that only the deliberate fault remains.
void reseal(Bytes& payload) {
  const std::uint16_t crc = crc16(std::span(payload).first(payload.size() - 2));
  payload[payload.size() - 2] = static_cast<std::uint8_t>(crc >> 8);
  payload[payload.size() - 1] = static_cast<std::uint8_t>(crc);
}

// A frame with every field distinct and every sample different, so misplaced bits show up.
MatFrame loaded_frame(std::uint16_t seq) {
  MatFrame frame;
  frame.seq = seq;
  frame.board_time_ms = 1'000'000u + 9u * seq;
  frame.status = {.applied_command_seq = static_cast<std::uint16_t>(seq - 1),
                  .valves = kValveInlet | kValveFill2,
                  .compressor_volts = 9,
                  .watchdog_tripped = false,
                  .never_commanded = false};
  for (std::size_t i = 0; i < kFsrCount; ++i) {
    frame.fsr_adc[i] = static_cast<std::uint16_t>((37 * i + 11 * seq + 5) % 1022 + 1);
  }
  frame.pressure_adc = {732, 756, 748, 801};
  frame.supply_adc = 818;
  return frame;
}

void expect_frame_matches(const MatFrame& sent, const BoardFrame& got) {
  EXPECT_EQ(got.protocol, Protocol::kV1);
  EXPECT_EQ(got.seq & 0xFFFFu, sent.seq);
  ASSERT_TRUE(got.board_time_ms.has_value());
  EXPECT_EQ(*got.board_time_ms, sent.board_time_ms);
  ASSERT_TRUE(got.fsr_adc.has_value());
  EXPECT_EQ(*got.fsr_adc, sent.fsr_adc);
  for (std::size_t i = 0; i < kFsrCount; ++i) {
    EXPECT_EQ(got.conductance_us[i], static_cast<float>(conductance_us_from_adc(sent.fsr_adc[i])))
        << "sensor ID " << i + 1;
  }
  EXPECT_EQ(got.pneumatic_channels, kMaxPneumaticChannels);
  EXPECT_EQ(got.pressure_adc, sent.pressure_adc);
  ASSERT_TRUE(got.supply_adc.has_value());
  EXPECT_EQ(*got.supply_adc, sent.supply_adc);
  ASSERT_TRUE(got.status.has_value());
  EXPECT_EQ(got.status->applied_command_seq, sent.status.applied_command_seq);
  EXPECT_EQ(got.status->valves, sent.status.valves);
  EXPECT_EQ(got.status->compressor_volts, sent.status.compressor_volts);
  EXPECT_EQ(got.status->watchdog_tripped, sent.status.watchdog_tripped);
  EXPECT_EQ(got.status->never_commanded, sent.status.never_commanded);
}

struct Decoded {
  std::vector<BoardFrame> frames;
  DecoderStats stats;
};

// Feeds `bytes` to a fresh decoder in chunks of `chunk` bytes (0: all at once).
Decoded decode(const Bytes& bytes, std::size_t chunk = 0) {
  V1Decoder decoder;
  Decoded out;
  const FrameCallback collect = [&](const BoardFrame& frame) { out.frames.push_back(frame); };
  const std::span<const std::uint8_t> all(bytes);
  if (chunk == 0) chunk = std::max<std::size_t>(bytes.size(), 1);
  for (std::size_t at = 0; at < all.size(); at += chunk) {
    decoder.feed(all.subspan(at, std::min(chunk, all.size() - at)), collect);
  }
  out.stats = decoder.stats();
  return out;
}

void expect_same_frames(const std::vector<BoardFrame>& a, const std::vector<BoardFrame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].seq, b[k].seq);
    EXPECT_EQ(a[k].board_time_ms, b[k].board_time_ms);
    EXPECT_EQ(a[k].fsr_adc, b[k].fsr_adc);
    EXPECT_EQ(a[k].pressure_adc, b[k].pressure_adc);
    EXPECT_EQ(a[k].supply_adc, b[k].supply_adc);
    EXPECT_EQ(a[k].status->valves, b[k].status->valves);
  }
}

void expect_same_stats(const DecoderStats& a, const DecoderStats& b) {
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.lost_frames, b.lost_frames);
  EXPECT_EQ(a.sequence_restarts, b.sequence_restarts);
  EXPECT_EQ(a.dropped, b.dropped);
}

// The malformed-input pattern: good frame 1, the bad bytes, good frame 2. Both good frames must
// come out, and the bad bytes must be counted exactly `count` times under `reason` and nothing
// else, whether fed at once or byte by byte.
void expect_dropped_between_good_frames(const Bytes& bad, DropReason reason,
                                        std::uint64_t count = 1) {
  const MatFrame first = loaded_frame(1);
  const MatFrame second = loaded_frame(2);
  const Bytes stream = concat({encode_mat_frame(first), bad, encode_mat_frame(second)});
  for (const std::size_t chunk : {std::size_t{0}, std::size_t{1}}) {
    SCOPED_TRACE(chunk == 0 ? "fed at once" : "fed byte by byte");
    const Decoded d = decode(stream, chunk);
    EXPECT_EQ(d.stats.dropped_by(reason), count) << to_string(reason);
    EXPECT_EQ(d.stats.dropped_total(), count);
    ASSERT_EQ(d.frames.size(), 2u);
    expect_frame_matches(first, d.frames[0]);
    expect_frame_matches(second, d.frames[1]);
    EXPECT_EQ(d.stats.frames, 2u);
    EXPECT_EQ(d.stats.lost_frames, 0u);
    EXPECT_EQ(d.stats.bytes, stream.size());
  }
}

Bytes mat_payload(const MatFrame& frame) { return unstuff(encode_mat_frame(frame)); }

// ---------------------------------------------------------------------------------------------
// CRC and COBS

TEST(Crc16, GivesTheCcittFalseCheckValueFor123456789) {
  const std::string_view check = "123456789";
  const Bytes bytes(check.begin(), check.end());
  EXPECT_EQ(crc16(bytes), 0x29B1);
}

TEST(Crc16, OfNothingIsTheInitialValue) { EXPECT_EQ(crc16({}), 0xFFFF); }

// The textbook bit-at-a-time register, against the table-driven one, for every length that
// exercises the 8-byte slices and the byte-wise tail.
TEST(Crc16, MatchesTheBitwiseDefinitionForAnyLength) {
  const auto bitwise = [](std::span<const std::uint8_t> bytes) {
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t byte : bytes) {
      crc = static_cast<std::uint16_t>(crc ^ (byte << 8));
      for (int bit = 0; bit < 8; ++bit) {
        crc = static_cast<std::uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
      }
    }
    return crc;
  };
  std::mt19937 rng(99);
  Bytes data(300);
  for (auto& b : data) b = static_cast<std::uint8_t>(rng());
  for (std::size_t n = 0; n <= data.size(); ++n) {
    const std::span<const std::uint8_t> part = std::span(data).first(n);
    EXPECT_EQ(crc16(part), bitwise(part)) << "length " << n;
  }
}

struct CobsVector {
  const char* name;
  Bytes decoded;
  Bytes encoded;
};

Bytes iota_bytes(unsigned first, unsigned last) {
  Bytes out;
  for (unsigned b = first; b <= last; ++b) out.push_back(static_cast<std::uint8_t>(b));
  return out;
}

// Cheshire & Baker's scheme, with the examples from the Wikipedia COBS article (delimiter
// omitted: cobs_encode does not append it).
std::vector<CobsVector> cobs_vectors() {
  return {
      {"empty", {}, {0x01}},
      {"one zero", {0x00}, {0x01, 0x01}},
      {"two zeros", {0x00, 0x00}, {0x01, 0x01, 0x01}},
      {"zero between", {0x00, 0x11, 0x00}, {0x01, 0x02, 0x11, 0x01}},
      {"11 22 00 33", {0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {"no zeros", {0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {"trailing zeros", {0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
      {"254 non-zero bytes", iota_bytes(0x01, 0xFE), concat({{0xFF}, iota_bytes(0x01, 0xFE)})},
      {"255 bytes led by a zero", concat({{0x00}, iota_bytes(0x01, 0xFE)}),
       concat({{0x01, 0xFF}, iota_bytes(0x01, 0xFE)})},
      {"255 non-zero bytes", iota_bytes(0x01, 0xFF),
       concat({{0xFF}, iota_bytes(0x01, 0xFE), {0x02, 0xFF}})},
      {"255 bytes ending in a zero", concat({iota_bytes(0x02, 0xFF), {0x00}}),
       concat({{0xFF}, iota_bytes(0x02, 0xFF), {0x01, 0x01}})},
      {"255 bytes with a zero near the end", concat({iota_bytes(0x03, 0xFF), {0x00, 0x01}}),
       concat({{0xFE}, iota_bytes(0x03, 0xFF), {0x02, 0x01}})},
  };
}

TEST(Cobs, EncodesTheKnownVectors) {
  for (const CobsVector& v : cobs_vectors()) {
    Bytes out;
    cobs_encode(v.decoded, out);
    EXPECT_EQ(out, v.encoded) << v.name;
  }
}

TEST(Cobs, DecodesTheKnownVectors) {
  for (const CobsVector& v : cobs_vectors()) {
    EXPECT_EQ(cobs_decode(v.encoded), v.decoded) << v.name;
  }
}

TEST(Cobs, EncodeAppendsToWhatIsAlreadyInTheBuffer) {
  Bytes out = {0xAA};
  cobs_encode(Bytes{0x11, 0x00}, out);
  EXPECT_EQ(out, (Bytes{0xAA, 0x02, 0x11, 0x01}));
}

TEST(Cobs, AcceptsTheRedundantFinalGroupSomeEncodersWriteAfterA254ByteRun) {
  EXPECT_EQ(cobs_decode(concat({{0xFF}, iota_bytes(0x01, 0xFE), {0x01}})), iota_bytes(0x01, 0xFE));
}

TEST(Cobs, RejectsInvalidStuffing) {
  EXPECT_EQ(cobs_decode(Bytes{}), std::nullopt) << "empty block";
  EXPECT_EQ(cobs_decode(Bytes{0x00}), std::nullopt) << "zero code byte";
  EXPECT_EQ(cobs_decode(Bytes{0x03, 0x11}), std::nullopt) << "code runs past the end";
  EXPECT_EQ(cobs_decode(Bytes{0x05, 0x11, 0x22, 0x33}), std::nullopt) << "one byte short";
  EXPECT_EQ(cobs_decode(Bytes{0x03, 0x11, 0x00}), std::nullopt) << "zero inside a run";
  EXPECT_EQ(cobs_decode(Bytes{0x02, 0x11, 0x00, 0x22}), std::nullopt) << "zero as a code";
  EXPECT_EQ(cobs_decode(concat({{0xFF}, iota_bytes(0x01, 0xFD)})), std::nullopt)
      << "254-byte run one byte short";
}

TEST(Cobs, RoundTripsRandomBlocksWithoutEverWritingAZero) {
  std::mt19937 rng(20240601);
  for (int round = 0; round < 500; ++round) {
    Bytes in(rng() % 700);
    const unsigned zero_every = rng() % 8 + 1;  // from all zeros to rare zeros
    for (auto& b : in) b = rng() % zero_every == 0 ? 0 : static_cast<std::uint8_t>(rng() % 255 + 1);
    Bytes out;
    cobs_encode(in, out);
    EXPECT_EQ(std::count(out.begin(), out.end(), 0), 0);
    EXPECT_LE(out.size(), in.size() + in.size() / 254 + 1);
    EXPECT_EQ(cobs_decode(out), in);
  }
}

// ---------------------------------------------------------------------------------------------
// Encoding and round trips

TEST(MatFrame, IsAlways113BytesOnTheWire) {
  MatFrame zeros;
  MatFrame full;
  full.fsr_adc.fill(kAdcFullScale);
  for (const MatFrame& f : {zeros, full, loaded_frame(7)}) {
    const Bytes wire = encode_mat_frame(f);
    EXPECT_EQ(wire.size(), kMatFramePayloadBytes + 2);
    EXPECT_LE(wire.size(), kMaxWireBytes);
    EXPECT_EQ(wire.back(), 0x00);
    EXPECT_EQ(std::count(wire.begin(), wire.end(), 0), 1);
    EXPECT_EQ(unstuff(wire).size(), kMatFramePayloadBytes);
  }
}

TEST(MatFrame, RoundTripsAllZeros) {
  MatFrame sent;
  sent.status.never_commanded = false;
  const Decoded d = decode(encode_mat_frame(sent));
  ASSERT_EQ(d.frames.size(), 1u);
  expect_frame_matches(sent, d.frames[0]);
  EXPECT_EQ(d.frames[0].conductance_us[0], 0.0f);
}

TEST(MatFrame, RoundTripsFullScaleSamplesAndEveryStatusBit) {
  MatFrame sent;
  sent.seq = 0xFFFF;
  sent.board_time_ms = 0xFFFFFFFF;
  sent.fsr_adc.fill(kAdcFullScale);
  sent.pressure_adc.fill(kAdcFullScale);
  sent.supply_adc = kAdcFullScale;
  sent.status = {.applied_command_seq = 0xFFFF,
                 .valves = kAllValvesMask,
                 .compressor_volts = kMaxCompressorVolts,
                 .watchdog_tripped = true,
                 .never_commanded = true};
  const Bytes payload = mat_payload(sent);
  // status 0x0F7F: valves 0x1F, bit 5, bit 6, volts 15 in bits 8-11, nothing else.
  EXPECT_EQ(payload[10], 0x7F);
  EXPECT_EQ(payload[11], 0x0F);
  // 77 samples of ten 1-bits, then six 0 pad bits.
  for (std::size_t i = 12; i < 108; ++i) EXPECT_EQ(payload[i], 0xFF) << "byte " << i;
  EXPECT_EQ(payload[108], 0x03);

  const Decoded d = decode(encode_mat_frame(sent));
  ASSERT_EQ(d.frames.size(), 1u);
  expect_frame_matches(sent, d.frames[0]);
  EXPECT_TRUE(std::isinf(d.frames[0].conductance_us[71]));
}

TEST(MatFrame, RoundTripsEachStatusBitOnItsOwn) {
  std::vector<BoardStatus> cases;
  for (const std::uint8_t valve :
       {kValveInlet, kValveFill1, kValveFill2, kValveVent1, kValveVent2}) {
    cases.push_back({.valves = valve, .never_commanded = false});
  }
  cases.push_back({.watchdog_tripped = true, .never_commanded = false});
  cases.push_back({.never_commanded = true});
  for (std::uint8_t volts = 0; volts <= kMaxCompressorVolts; ++volts) {
    cases.push_back({.compressor_volts = volts, .never_commanded = false});
  }
  for (const BoardStatus& status : cases) {
    MatFrame sent = loaded_frame(3);
    sent.status = status;
    const Decoded d = decode(encode_mat_frame(sent));
    ASSERT_EQ(d.frames.size(), 1u);
    expect_frame_matches(sent, d.frames[0]);
  }
}

TEST(MatFrame, PacksSamplesLsbFirstInSensorIdOrderThenPneumaticsThenSupply) {
  MatFrame sent;
  sent.fsr_adc[0] = 0x3FF;                                                        // bits 0-9
  sent.fsr_adc[1] = 0x001;                                                        // bit 10
  sent.pressure_adc[static_cast<std::size_t>(PneumaticChannel::kCabin)] = 0x200;  // bit 729
  sent.supply_adc = 0x155;  // bits 760-769: byte 95 = 0x55, byte 96 low 2 bits = 01
  const Bytes p = mat_payload(sent);
  EXPECT_EQ(p[12], 0xFF);
  EXPECT_EQ(p[13], 0x07);  // 0x3FF's top two bits, then 0x001 at bit 10
  EXPECT_EQ(p[12 + 729 / 8], 1u << (729 % 8));
  EXPECT_EQ(p[12 + 95], 0x55);
  EXPECT_EQ(p[12 + 96], 0x01);
}

TEST(MatFrame, EncoderSaturatesWhatTheFormatCannotCarry) {
  MatFrame sent;
  sent.fsr_adc[5] = 5000;
  sent.supply_adc = 0xFFFF;
  sent.status.compressor_volts = 40;
  sent.status.valves = 0xFF;
  const Decoded d = decode(encode_mat_frame(sent));
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ((*d.frames[0].fsr_adc)[5], kAdcFullScale);
  EXPECT_EQ((*d.frames[0].fsr_adc)[6], 0);
  EXPECT_EQ(d.frames[0].supply_adc, kAdcFullScale);
  EXPECT_EQ(d.frames[0].status->compressor_volts, kMaxCompressorVolts);
  EXPECT_EQ(d.frames[0].status->valves, kAllValvesMask);
}

TEST(MatFrame, ConductanceIsConductanceUsFromAdcForEveryReading) {
  Bytes stream;
  std::vector<MatFrame> sent;
  for (std::uint16_t seq = 0; seq * kFsrCount < 1024u; ++seq) {
    MatFrame f;
    f.seq = seq;
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      f.fsr_adc[i] = static_cast<std::uint16_t>(std::min<std::size_t>(seq * kFsrCount + i, 1023));
    }
    sent.push_back(f);
    const Bytes wire = encode_mat_frame(f);
    stream.insert(stream.end(), wire.begin(), wire.end());
  }
  const Decoded d = decode(stream);
  ASSERT_EQ(d.frames.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) {
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      const std::uint16_t adc = sent[k].fsr_adc[i];
      EXPECT_EQ(d.frames[k].conductance_us[i], static_cast<float>(conductance_us_from_adc(adc)))
          << "adc " << adc;
    }
  }
  EXPECT_EQ(d.frames.front().conductance_us[0], 0.0f);
  EXPECT_EQ(d.frames.back().conductance_us[kFsrCount - 1], std::numeric_limits<float>::infinity());
}

TEST(Command, EncodesTheDocumentedLayout) {
  const Bytes p = unstuff(encode_command({.seq = 0x1234,
                                          .valves = kValveVent1 | kValveVent2,
                                          .compressor_volts = 7,
                                          .watchdog_ms = 0x0ABC}));
  ASSERT_EQ(p.size(), kCommandPayloadBytes);
  EXPECT_EQ(p[0], kVersion);
  EXPECT_EQ(p[1], kTypeCommand);
  EXPECT_EQ(p[2], 0x34);
  EXPECT_EQ(p[3], 0x12);
  EXPECT_EQ(p[4], 0x18);
  EXPECT_EQ(p[5], 7);
  EXPECT_EQ(p[6], 0xBC);
  EXPECT_EQ(p[7], 0x0A);
  EXPECT_EQ(p[8], 0x00);
  const std::uint16_t crc = crc16(std::span(p).first(9));
  EXPECT_EQ(p[9], crc >> 8);
  EXPECT_EQ(p[10], crc & 0xFF);
}

std::vector<Command> decode_commands(const Bytes& bytes, std::size_t chunk, DecoderStats* stats) {
  CommandDecoder decoder;
  std::vector<Command> out;
  const CommandDecoder::CommandCallback collect = [&](const Command& c) { out.push_back(c); };
  const std::span<const std::uint8_t> all(bytes);
  if (chunk == 0) chunk = std::max<std::size_t>(bytes.size(), 1);
  for (std::size_t at = 0; at < all.size(); at += chunk) {
    decoder.feed(all.subspan(at, std::min(chunk, all.size() - at)), collect);
  }
  if (stats != nullptr) *stats = decoder.stats();
  return out;
}

TEST(CommandDecoder, RoundTripsCommandsIncludingExtremesAndInvalidValues) {
  const std::vector<Command> sent = {
      {},
      {.seq = 0, .valves = 0, .compressor_volts = 0, .watchdog_ms = kMinWatchdogMs},
      {.seq = 0xFFFF,
       .valves = kAllValvesMask,
       .compressor_volts = kMaxCompressorVolts,
       .watchdog_ms = kMaxWatchdogMs},
      {.seq = 7, .valves = kValveInlet},
      // Not valid for the board, but the decoder delivers them: command_is_valid decides.
      {.seq = 8, .valves = 0xFF, .compressor_volts = 0xFF, .watchdog_ms = 0xFFFF},
      {.seq = 9, .valves = 0x20, .compressor_volts = 16, .watchdog_ms = 0},
  };
  Bytes stream;
  for (const Command& c : sent) {
    const Bytes wire = encode_command(c);
    EXPECT_EQ(wire.size(), kCommandPayloadBytes + 2);
    stream.insert(stream.end(), wire.begin(), wire.end());
  }
  for (const std::size_t chunk : {std::size_t{0}, std::size_t{1}, std::size_t{5}}) {
    DecoderStats stats;
    const std::vector<Command> got = decode_commands(stream, chunk, &stats);
    ASSERT_EQ(got.size(), sent.size());
    for (std::size_t k = 0; k < sent.size(); ++k) {
      EXPECT_EQ(got[k].seq, sent[k].seq);
      EXPECT_EQ(got[k].valves, sent[k].valves);
      EXPECT_EQ(got[k].compressor_volts, sent[k].compressor_volts);
      EXPECT_EQ(got[k].watchdog_ms, sent[k].watchdog_ms);
    }
    EXPECT_EQ(stats.frames, sent.size());
    EXPECT_EQ(stats.bytes, stream.size());
    EXPECT_EQ(stats.dropped_total(), 0u);
  }
}

TEST(CommandDecoder, DropsMatFramesAsUnknownTypeAndMalformedCommandsByReason) {
  Bytes long_command = unstuff(encode_command({.seq = 3}));
  long_command.insert(long_command.end() - 2, 0x00);
  reseal(long_command);
  Bytes bad_crc = unstuff(encode_command({.seq = 4}));
  bad_crc[4] ^= 0x01;
  Bytes bad_version = unstuff(encode_command({.seq = 5}));
  bad_version[0] = 2;
  reseal(bad_version);
  const Bytes stream =
      concat({encode_command({.seq = 1}), encode_mat_frame(loaded_frame(1)), stuff(long_command),
              stuff(bad_crc), stuff(bad_version), Bytes{0x07, 0x01, 0x00}, Bytes(300, 0x42),
              Bytes{0x00}, encode_command({.seq = 2})});
  for (const std::size_t chunk : {std::size_t{0}, std::size_t{1}}) {
    DecoderStats stats;
    const std::vector<Command> got = decode_commands(stream, chunk, &stats);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].seq, 1);
    EXPECT_EQ(got[1].seq, 2);
    EXPECT_EQ(stats.dropped_by(DropReason::kUnknownType), 1u);
    EXPECT_EQ(stats.dropped_by(DropReason::kBadLength), 2u);  // long command, overlong run
    EXPECT_EQ(stats.dropped_by(DropReason::kBadCrc), 1u);
    EXPECT_EQ(stats.dropped_by(DropReason::kBadVersion), 1u);
    EXPECT_EQ(stats.dropped_by(DropReason::kBadStuffing), 1u);
    EXPECT_EQ(stats.dropped_total(), 6u);
  }
}

TEST(CommandIsValid, AcceptsTheEdgesOfEachRangeAndRejectsOneBeyond) {
  EXPECT_TRUE(command_is_valid(Command{}));
  EXPECT_TRUE(command_is_valid({.compressor_volts = kMaxCompressorVolts}));
  EXPECT_FALSE(command_is_valid({.compressor_volts = kMaxCompressorVolts + 1}));
  EXPECT_FALSE(command_is_valid({.compressor_volts = 0xFF}));
  EXPECT_TRUE(command_is_valid({.watchdog_ms = kMinWatchdogMs}));
  EXPECT_FALSE(command_is_valid({.watchdog_ms = kMinWatchdogMs - 1}));
  EXPECT_FALSE(command_is_valid({.watchdog_ms = 0}));
  EXPECT_TRUE(command_is_valid({.watchdog_ms = kMaxWatchdogMs}));
  EXPECT_FALSE(command_is_valid({.watchdog_ms = kMaxWatchdogMs + 1}));
  EXPECT_TRUE(command_is_valid({.valves = kAllValvesMask}));
  EXPECT_FALSE(command_is_valid({.valves = 0x20}));
  EXPECT_FALSE(command_is_valid({.valves = 0x80 | kValveInlet}));
  EXPECT_TRUE(command_is_valid({.seq = 0xFFFF,
                                .valves = kAllValvesMask,
                                .compressor_volts = kMaxCompressorVolts,
                                .watchdog_ms = kMaxWatchdogMs}));
}

// ---------------------------------------------------------------------------------------------
// The worked example in docs/protocol-v1.md: the same bytes, copied from the document.

MatFrame documented_mat_frame() {
  MatFrame f;
  f.seq = 0x0102;
  f.board_time_ms = 123456;
  f.status = {.applied_command_seq = 0x0101,
              .valves = kValveInlet | kValveFill1 | kValveFill2,
              .compressor_volts = 12,
              .watchdog_tripped = false,
              .never_commanded = false};
  f.fsr_adc[0] = 512;                     // sensor ID 1
  f.fsr_adc[1] = 100;                     // sensor ID 2
  f.fsr_adc[2] = 1023;                    // sensor ID 3, full scale
  f.fsr_adc[36] = 300;                    // sensor ID 37
  f.fsr_adc[71] = 1;                      // sensor ID 72
  f.pressure_adc = {732, 756, 748, 801};  // 101.3, 104.3, 103.3, 110.0 kPa
  f.supply_adc = 818;                     // 23.99 V
  return f;
}

constexpr std::string_view kDocMatPayload = R"(
01 01 02 01 40 E2 01 00 01 01 07 0C 00 92 F1 3F
00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
00 00 00 00 00 00 00 00 00 2C 01 00 00 00 00 00
00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
00 00 00 00 40 00 DC D2 CB 6E C8 32 03 01 B8
)";

constexpr std::string_view kDocMatWire = R"(
08 01 01 02 01 40 E2 01 05 01 01 07 0C 04 92 F1
3F 01 01 01 01 01 01 01 01 01 01 01 01 01 01 01
01 01 01 01 01 01 01 01 01 01 01 01 01 01 01 01
01 01 01 01 01 01 01 01 01 03 2C 01 01 01 01 01
01 01 01 01 01 01 01 01 01 01 01 01 01 01 01 01
01 01 01 01 01 01 01 01 01 01 01 01 01 01 01 01
01 01 01 01 02 40 0A DC D2 CB 6E C8 32 03 01 B8
00
)";

constexpr std::string_view kDocCommandPayload = "01 10 01 01 07 0C F4 01 00 17 61";
constexpr std::string_view kDocCommandWire = "09 01 10 01 01 07 0C F4 01 03 17 61 00";

TEST(DocumentedExample, MatFrameMatchesEncoder) {
  const Bytes wire = encode_mat_frame(documented_mat_frame());
  EXPECT_EQ(wire, from_hex(kDocMatWire));
  EXPECT_EQ(unstuff(wire), from_hex(kDocMatPayload));
  const Decoded d = decode(from_hex(kDocMatWire));
  ASSERT_EQ(d.frames.size(), 1u);
  expect_frame_matches(documented_mat_frame(), d.frames[0]);
}

TEST(DocumentedExample, CommandMatchesEncoder) {
  const Command command{.seq = 0x0101,
                        .valves = kValveInlet | kValveFill1 | kValveFill2,
                        .compressor_volts = 12,
                        .watchdog_ms = 500};
  const Bytes wire = encode_command(command);
  EXPECT_EQ(wire, from_hex(kDocCommandWire));
  EXPECT_EQ(unstuff(wire), from_hex(kDocCommandPayload));
  EXPECT_TRUE(command_is_valid(command));
}

TEST(DocumentedExample, PneumaticAndSupplyReadingsMeanWhatTheDocumentSays) {
  const MatFrame f = documented_mat_frame();
  EXPECT_EQ(f.pressure_adc[0], adc_from_pressure_kpa(101.3));
  EXPECT_EQ(f.pressure_adc[1], adc_from_pressure_kpa(104.3));
  EXPECT_EQ(f.pressure_adc[2], adc_from_pressure_kpa(103.3));
  EXPECT_EQ(f.pressure_adc[3], adc_from_pressure_kpa(110.0));
  EXPECT_EQ(f.supply_adc, adc_from_supply_volts(24.0));
  EXPECT_NEAR(supply_volts_from_adc(818), 23.99, 0.005);
}

// ---------------------------------------------------------------------------------------------
// Chunking

Bytes mixed_stream() {
  Bytes bad_crc = mat_payload(loaded_frame(40));
  bad_crc[20] ^= 0x10;
  return concat({Bytes{0x00}, encode_mat_frame(loaded_frame(1)), encode_mat_frame(loaded_frame(2)),
                 stuff(bad_crc), Bytes{0x00, 0x00}, encode_mat_frame(loaded_frame(5)),
                 Bytes(200, 0x55), Bytes{0x00}, encode_command({.seq = 1}),
                 encode_mat_frame(loaded_frame(6)), encode_mat_frame(loaded_frame(6)),
                 encode_mat_frame(loaded_frame(0)), Bytes{0x05, 0x01, 0x00}});
}

TEST(V1Decoder, GivesTheSameFramesAndCountsForEveryChunkSize) {
  const Bytes stream = mixed_stream();
  const Decoded whole = decode(stream);
  ASSERT_EQ(whole.frames.size(), 6u);
  EXPECT_EQ(whole.stats.lost_frames, 2u);
  EXPECT_EQ(whole.stats.sequence_restarts, 2u);  // 6 again, then 0
  EXPECT_EQ(whole.stats.dropped_total(), 4u);
  for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
    SCOPED_TRACE("chunk " + std::to_string(chunk));
    const Decoded d = decode(stream, chunk);
    expect_same_frames(whole.frames, d.frames);
    expect_same_stats(whole.stats, d.stats);
    if (HasFailure()) break;
  }
}

TEST(V1Decoder, GivesTheSameFramesAndCountsForRandomChunkings) {
  const Bytes stream = mixed_stream();
  const Decoded whole = decode(stream);
  std::mt19937 rng(12345);
  for (int round = 0; round < 200; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    V1Decoder decoder;
    std::vector<BoardFrame> frames;
    const FrameCallback collect = [&](const BoardFrame& f) { frames.push_back(f); };
    const std::span<const std::uint8_t> all(stream);
    std::size_t at = 0;
    while (at < all.size()) {
      const std::size_t n = std::min<std::size_t>(rng() % 300, all.size() - at);  // 0 too
      decoder.feed(all.subspan(at, n), collect);
      at += n;
    }
    expect_same_frames(whole.frames, frames);
    expect_same_stats(whole.stats, decoder.stats());
    if (HasFailure()) break;
  }
}

TEST(V1Decoder, CountsEveryByteFed) {
  const Bytes stream = mixed_stream();
  EXPECT_EQ(decode(stream).stats.bytes, stream.size());
  EXPECT_EQ(decode(stream, 7).stats.bytes, stream.size());
}

TEST(V1Decoder, IgnoresEmptyBlocksWithoutCountingThem) {
  const Bytes stream = concat({Bytes{0x00, 0x00, 0x00}, encode_mat_frame(loaded_frame(1)),
                               Bytes{0x00}, encode_mat_frame(loaded_frame(2)), Bytes{0x00}});
  const Decoded d = decode(stream);
  EXPECT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.stats.dropped_total(), 0u);
}

TEST(V1Decoder, AcceptsAnEmptyCallback) {
  V1Decoder decoder;
  decoder.feed(encode_mat_frame(loaded_frame(1)), FrameCallback{});
  EXPECT_EQ(decoder.stats().frames, 1u);
}

TEST(V1Decoder, DoesNotAllocateWhileDecodingInSteadyState) {
  const Bytes stream = mixed_stream();
  V1Decoder decoder;
  std::size_t frames = 0;
  const FrameCallback count = [&](const BoardFrame&) { ++frames; };
  decoder.feed(stream, count);  // warm-up
  const std::size_t before = g_allocations.load();
  for (int round = 0; round < 20; ++round) decoder.feed(stream, count);
  const std::span<const std::uint8_t> all(stream);
  for (std::size_t at = 0; at < all.size(); at += 3) {
    decoder.feed(all.subspan(at, std::min<std::size_t>(3, all.size() - at)), count);
  }
  EXPECT_EQ(g_allocations.load(), before);
  EXPECT_EQ(frames, 6u * 22u);
}

// ---------------------------------------------------------------------------------------------
// Malformed input: one exact reason per dropped block, and the next good frame decodes

TEST(V1Decoder, DropsAFlippedPayloadBitAsBadCrc) {
  for (const std::size_t byte :
       {std::size_t{0}, std::size_t{5}, std::size_t{60}, std::size_t{110}}) {
    Bytes payload = mat_payload(loaded_frame(9));
    payload[byte] ^= 0x04;
    SCOPED_TRACE("byte " + std::to_string(byte));
    expect_dropped_between_good_frames(stuff(payload), DropReason::kBadCrc);
  }
}

TEST(V1Decoder, CatchesEverySingleBitFlipOnTheWireAndDecodesTheNextFrame) {
  const MatFrame sent = loaded_frame(9);
  const Bytes good = encode_mat_frame(sent);
  for (std::size_t byte = 0; byte + 1 < good.size(); ++byte) {  // the delimiter stays
    for (int bit = 0; bit < 8; ++bit) {
      Bytes bad = good;
      bad[byte] = static_cast<std::uint8_t>(bad[byte] ^ (1u << bit));
      const Decoded d = decode(concat({bad, encode_mat_frame(loaded_frame(10))}));
      ASSERT_EQ(d.frames.size(), 1u) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(d.frames[0].seq, 10u);
      EXPECT_GE(d.stats.dropped_total(), 1u);  // a flip to 0x00 splits the block in two
      EXPECT_LE(d.stats.dropped_total(), 2u);
    }
  }
}

TEST(V1Decoder, DropsAWrongVersionAsBadVersion) {
  Bytes payload = mat_payload(loaded_frame(9));
  payload[0] = 2;
  reseal(payload);
  expect_dropped_between_good_frames(stuff(payload), DropReason::kBadVersion);
}

TEST(V1Decoder, ChecksVersionBeforeTypeAndLength) {
  const Bytes payload = {0x02, 0x7F, 0xAA, 0, 0};  // version 2, unknown type, 5 bytes
  Bytes sealed = payload;
  reseal(sealed);
  expect_dropped_between_good_frames(stuff(sealed), DropReason::kBadVersion);
}

TEST(V1Decoder, DropsAnUnknownTypeAsUnknownType) {
  Bytes payload = mat_payload(loaded_frame(9));
  payload[1] = 0x7F;
  reseal(payload);
  expect_dropped_between_good_frames(stuff(payload), DropReason::kUnknownType);
}

TEST(V1Decoder, DropsACommandAsUnknownType) {
  expect_dropped_between_good_frames(encode_command({.seq = 1}), DropReason::kUnknownType);
}

TEST(V1Decoder, DropsAShortPayloadWithAGoodCrcAsBadLength) {
  Bytes payload = mat_payload(loaded_frame(9));
  payload.erase(payload.begin() + 50, payload.begin() + 60);
  reseal(payload);
  expect_dropped_between_good_frames(stuff(payload), DropReason::kBadLength);
}

TEST(V1Decoder, DropsAPayloadTooShortForACrcAsBadLength) {
  expect_dropped_between_good_frames(stuff({}), DropReason::kBadLength);  // the block "01"
  expect_dropped_between_good_frames(stuff({0x01, 0x01, 0x00}), DropReason::kBadLength);
}

TEST(V1Decoder, DropsALongPayloadWithAGoodCrcAsBadLength) {
  Bytes payload = mat_payload(loaded_frame(9));
  payload.insert(payload.end() - 2, 0x00);  // 112 bytes: still within kMaxWireBytes
  reseal(payload);
  ASSERT_LE(stuff(payload).size() - 1, kMaxWireBytes);
  expect_dropped_between_good_frames(stuff(payload), DropReason::kBadLength);
}

TEST(V1Decoder, DropsInvalidStuffingAsBadStuffing) {
  expect_dropped_between_good_frames({0x05, 0x11, 0x22, 0x00}, DropReason::kBadStuffing);
  expect_dropped_between_good_frames({0xFF, 0x00}, DropReason::kBadStuffing);
}

TEST(V1Decoder, DropsNoiseBetweenFramesBlockByBlock) {
  // Blocks: "55 AA" (code 0x55 runs past the end), "FF" (same), "02 33 01" (valid COBS for
  // the payload "33 00", too short for a CRC), and two empty blocks that are not counted.
  const Bytes noise = {0x55, 0xAA, 0x00, 0xFF, 0x00, 0x00, 0x02, 0x33, 0x01, 0x00, 0x00};
  const MatFrame first = loaded_frame(1);
  const MatFrame second = loaded_frame(2);
  const Decoded d = decode(concat({encode_mat_frame(first), noise, encode_mat_frame(second)}), 1);
  EXPECT_EQ(d.stats.dropped_by(DropReason::kBadStuffing), 2u);
  EXPECT_EQ(d.stats.dropped_by(DropReason::kBadLength), 1u);
  EXPECT_EQ(d.stats.dropped_total(), 3u);
  ASSERT_EQ(d.frames.size(), 2u);
  expect_frame_matches(second, d.frames[1]);
}

TEST(V1Decoder, AfterResyncSkipsTheTailOfAFrameJoinedMidwayWithoutCountingIt) {
  // SerialLink calls resync() on every open: it joins the board's stream wherever it is.
  const Bytes first = encode_mat_frame(loaded_frame(1));
  const Bytes tail(first.begin() + 40, first.end());
  V1Decoder decoder;
  decoder.resync();
  std::vector<BoardFrame> frames;
  decoder.feed(concat({tail, encode_mat_frame(loaded_frame(2))}),
               [&](const BoardFrame& frame) { frames.push_back(frame); });
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 2u);
  EXPECT_EQ(decoder.stats().dropped_total(), 0u);
}

TEST(V1Decoder, FindsNoFrameInRandomBinaryNoiseAndDecodesTheNextFrame) {
  std::mt19937 rng(777);
  Bytes noise(20000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  noise.push_back(0x00);
  const MatFrame sent = loaded_frame(3);
  const Decoded d = decode(concat({noise, encode_mat_frame(sent)}));
  ASSERT_EQ(d.frames.size(), 1u);
  expect_frame_matches(sent, d.frames[0]);
  const auto zeros = static_cast<std::uint64_t>(std::count(noise.begin(), noise.end(), 0));
  EXPECT_GT(d.stats.dropped_total(), 0u);
  EXPECT_LE(d.stats.dropped_total(), zeros);  // at most one reason per block
}

TEST(V1Decoder, LosesOnlyTheFrameThatNoiseRunsInto) {
  const MatFrame third = loaded_frame(3);
  // 3 noise bytes + 112 stuffed bytes exceed kMaxWireBytes: one overlong block.
  const Bytes stream = concat({encode_mat_frame(loaded_frame(1)), Bytes{0x41, 0x42, 0x43},
                               encode_mat_frame(loaded_frame(2)), encode_mat_frame(third)});
  for (const std::size_t chunk : {std::size_t{0}, std::size_t{1}}) {
    const Decoded d = decode(stream, chunk);
    EXPECT_EQ(d.stats.dropped_by(DropReason::kBadLength), 1u);
    EXPECT_EQ(d.stats.dropped_total(), 1u);
    ASSERT_EQ(d.frames.size(), 2u);
    expect_frame_matches(third, d.frames[1]);
    EXPECT_EQ(d.stats.lost_frames, 1u);  // seq 2 is missing
  }
}

// The first code byte of a frame promises a run longer than the part before the cut.
Bytes truncated(const Bytes& wire) {
  const std::size_t cut = wire[0] - 1u;
  EXPECT_GE(cut, 2u);
  return Bytes(wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(cut));
}

TEST(V1Decoder, DropsATruncatedFrameEndedByTheBoardsPowerUpDelimiterAsBadStuffing) {
  // A board reset mid-frame starts again with a 0x00, so the partial frame ends there.
  const Bytes bad = concat({truncated(encode_mat_frame(loaded_frame(9))), Bytes{0x00}});
  expect_dropped_between_good_frames(bad, DropReason::kBadStuffing);
}

TEST(V1Decoder, DropsATruncatedFrameJoinedToTheNextAsOneOverlongBlock) {
  const MatFrame last = loaded_frame(3);
  const Bytes stream =
      concat({encode_mat_frame(loaded_frame(1)), truncated(encode_mat_frame(loaded_frame(9))),
              encode_mat_frame(loaded_frame(2)), encode_mat_frame(last)});
  const Decoded d = decode(stream, 1);
  EXPECT_EQ(d.stats.dropped_by(DropReason::kBadLength), 1u);
  EXPECT_EQ(d.stats.dropped_total(), 1u);
  ASSERT_EQ(d.frames.size(), 2u);
  expect_frame_matches(last, d.frames[1]);
}

TEST(V1Decoder, CountsAnOverlongRunWithoutDelimiterOnceAsBadLength) {
  expect_dropped_between_good_frames(concat({Bytes(kMaxWireBytes + 1, 0x41), Bytes{0x00}}),
                                     DropReason::kBadLength);
  expect_dropped_between_good_frames(concat({Bytes(5000, 0x41), Bytes{0x00}}),
                                     DropReason::kBadLength);
}

TEST(V1Decoder, DecodesABlockOfExactlyMaxWireBytesAndCallsOneByteMoreOverlong) {
  // 113 non-zero payload bytes stuff to kMaxWireBytes bytes: decoded and judged (its CRC is
  // wrong). One payload byte more is an overlong block, counted as kBadLength.
  const Bytes longest = stuff(Bytes(kMaxWireBytes - 1, 0x41));
  ASSERT_EQ(longest.size(), kMaxWireBytes + 1);
  expect_dropped_between_good_frames(longest, DropReason::kBadCrc);
  const Bytes overlong = stuff(Bytes(kMaxWireBytes, 0x41));
  expect_dropped_between_good_frames(overlong, DropReason::kBadLength);
}

// ---------------------------------------------------------------------------------------------
// Sequence tracking

Decoded decode_seqs(std::initializer_list<std::uint16_t> seqs) {
  Bytes stream;
  for (const std::uint16_t seq : seqs) {
    const Bytes wire = encode_mat_frame(loaded_frame(seq));
    stream.insert(stream.end(), wire.begin(), wire.end());
  }
  return decode(stream);
}

std::vector<std::uint32_t> seqs_of(const Decoded& d) {
  std::vector<std::uint32_t> out;
  for (const BoardFrame& f : d.frames) out.push_back(f.seq);
  return out;
}

TEST(V1Decoder, CountsASequenceGapExactly) {
  const Decoded d = decode_seqs({1, 2, 5});  // 3 and 4 are missing
  EXPECT_EQ(d.stats.lost_frames, 2u);
  EXPECT_EQ(d.stats.sequence_restarts, 0u);
  EXPECT_EQ(seqs_of(d), (std::vector<std::uint32_t>{1, 2, 5}));
}

TEST(V1Decoder, CountsTheLargestForwardGapAsLoss) {
  const Decoded d = decode_seqs({0, 32767});
  EXPECT_EQ(d.stats.lost_frames, 32766u);
  EXPECT_EQ(d.stats.sequence_restarts, 0u);
}

TEST(V1Decoder, UnwrapsTheSequenceAcrossZeroWithoutCountingLoss) {
  const Decoded d = decode_seqs({65534, 65535, 0, 1});
  EXPECT_EQ(d.stats.lost_frames, 0u);
  EXPECT_EQ(d.stats.sequence_restarts, 0u);
  EXPECT_EQ(seqs_of(d), (std::vector<std::uint32_t>{65534, 65535, 65536, 65537}));
}

TEST(V1Decoder, CountsAGapAcrossTheWrap) {
  const Decoded d = decode_seqs({65534, 2});  // 65535, 0, 1 are missing
  EXPECT_EQ(d.stats.lost_frames, 3u);
  EXPECT_EQ(seqs_of(d), (std::vector<std::uint32_t>{65534, 65538}));
}

TEST(V1Decoder, CountsAJumpBackAsARestartAndTracksFromThere) {
  const Decoded d = decode_seqs({100, 101, 5, 6, 8});
  EXPECT_EQ(d.stats.sequence_restarts, 1u);
  EXPECT_EQ(d.stats.lost_frames, 1u);  // only 7
  EXPECT_EQ(seqs_of(d), (std::vector<std::uint32_t>{100, 101, 5, 6, 8}));
}

TEST(V1Decoder, CountsADuplicateAsARestartAndStillDeliversIt) {
  const Decoded d = decode_seqs({7, 7, 8});
  EXPECT_EQ(d.stats.sequence_restarts, 1u);
  EXPECT_EQ(d.stats.lost_frames, 0u);
  EXPECT_EQ(d.frames.size(), 3u);
}

TEST(V1Decoder, CountsAHalfRangeJumpAsARestart) {
  const Decoded d = decode_seqs({0, 32768});
  EXPECT_EQ(d.stats.sequence_restarts, 1u);
  EXPECT_EQ(d.stats.lost_frames, 0u);
}

TEST(V1Decoder, StartsAgainFromTheSeqAfterARestartPastAWrap) {
  const Decoded d = decode_seqs({65535, 0, 1, 0, 1});
  EXPECT_EQ(d.stats.sequence_restarts, 1u);
  EXPECT_EQ(seqs_of(d), (std::vector<std::uint32_t>{65535, 65536, 65537, 0, 1}));
}

}  // namespace
}  // namespace firmware_bridge::v1
