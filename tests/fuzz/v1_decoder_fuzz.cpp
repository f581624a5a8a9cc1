// libFuzzer target for the v1 framing: V1Decoder, CommandDecoder and COBS.
//
// Input: byte 0 picks the chunk size (0: everything in one feed, else 1..255 bytes per feed);
// the rest is the byte stream. Checks, trapping on any violation:
//   - decoding never crashes (ASan/UBSan do the rest);
//   - every yielded frame carries 10-bit samples, conductance >= 0 or +inf, volts <= 15, and
//     re-encoding it gives a frame that decodes to the same fields;
//   - the chunked feed gives the same counters as one feed of the whole stream;
//   - cobs_encode then cobs_decode of the stream returns it exactly, with no 0x00 inside.
//
// Seeds: tests/fuzz/corpus/v1/.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "firmware_bridge/v1_protocol.hpp"

namespace fb = firmware_bridge;
namespace v1 = firmware_bridge::v1;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

bool same_counts(const fb::DecoderStats& a, const fb::DecoderStats& b) {
  return a.bytes == b.bytes && a.frames == b.frames && a.lost_frames == b.lost_frames &&
         a.sequence_restarts == b.sequence_restarts && a.dropped == b.dropped;
}

v1::MatFrame to_mat_frame(const fb::BoardFrame& f) {
  v1::MatFrame m;
  m.seq = static_cast<std::uint16_t>(f.seq);
  m.board_time_ms = *f.board_time_ms;
  m.status = *f.status;
  m.fsr_adc = *f.fsr_adc;
  m.pressure_adc = f.pressure_adc;
  m.supply_adc = *f.supply_adc;
  return m;
}

bool same_fields(const fb::BoardFrame& a, const fb::BoardFrame& b) {
  return static_cast<std::uint16_t>(a.seq) == static_cast<std::uint16_t>(b.seq) &&
         a.board_time_ms == b.board_time_ms && a.fsr_adc == b.fsr_adc &&
         a.pressure_adc == b.pressure_adc && a.supply_adc == b.supply_adc &&
         a.status->applied_command_seq == b.status->applied_command_seq &&
         a.status->valves == b.status->valves &&
         a.status->compressor_volts == b.status->compressor_volts &&
         a.status->watchdog_tripped == b.status->watchdog_tripped &&
         a.status->never_commanded == b.status->never_commanded;
}

void check_frame(const fb::BoardFrame& f) {
  check(f.protocol == fb::Protocol::kV1);
  check(f.fsr_adc.has_value() && f.supply_adc.has_value() && f.status.has_value() &&
        f.board_time_ms.has_value());
  check(f.pneumatic_channels == fb::kMaxPneumaticChannels);
  for (std::size_t i = 0; i < fb::kFsrCount; ++i) {
    check((*f.fsr_adc)[i] <= fb::kAdcFullScale);
    const float g = f.conductance_us[i];
    check(g >= 0.0f && !std::isnan(g));
    check(!std::isinf(g) || (*f.fsr_adc)[i] == fb::kAdcFullScale);
  }
  for (const std::uint16_t adc : f.pressure_adc) check(adc <= fb::kAdcFullScale);
  check(*f.supply_adc <= fb::kAdcFullScale);
  check(f.status->compressor_volts <= fb::kMaxCompressorVolts);
  check((f.status->valves & ~fb::kAllValvesMask) == 0);

  // Re-encode: the same fields come back.
  v1::V1Decoder again;
  int frames = 0;
  again.feed(v1::encode_mat_frame(to_mat_frame(f)), [&](const fb::BoardFrame& g) {
    check(same_fields(f, g));
    ++frames;
  });
  check(frames == 1 && again.stats().dropped_total() == 0);
}

template <typename Decoder, typename Callback>
void feed_chunked(Decoder& decoder, std::span<const std::uint8_t> bytes, std::size_t chunk,
                  const Callback& callback) {
  if (chunk == 0) chunk = bytes.size() == 0 ? 1 : bytes.size();
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    const std::size_t n = bytes.size() - at < chunk ? bytes.size() - at : chunk;
    decoder.feed(bytes.subspan(at, n), callback);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = data[0];
  const std::span<const std::uint8_t> stream(data + 1, size - 1);

  // Board -> host.
  v1::V1Decoder chunked;
  const fb::FrameCallback on_frame = [](const fb::BoardFrame& f) { check_frame(f); };
  feed_chunked(chunked, stream, chunk, on_frame);
  v1::V1Decoder whole;
  whole.feed(stream, {});
  check(same_counts(chunked.stats(), whole.stats()));
  check(chunked.stats().bytes == stream.size());

  // Host -> board.
  v1::CommandDecoder commands;
  std::uint64_t seen = 0;
  const v1::CommandDecoder::CommandCallback on_command = [&](const v1::Command& c) {
    ++seen;
    (void)v1::command_is_valid(c);
    // Re-encode: the same command comes back.
    v1::CommandDecoder again;
    int n = 0;
    again.feed(v1::encode_command(c), [&](const v1::Command& d) {
      check(d.seq == c.seq && d.valves == c.valves && d.compressor_volts == c.compressor_volts &&
            d.watchdog_ms == c.watchdog_ms);
      ++n;
    });
    check(n == 1);
  };
  feed_chunked(commands, stream, chunk, on_command);
  check(seen == commands.stats().frames);
  v1::CommandDecoder commands_whole;
  commands_whole.feed(stream, {});
  check(same_counts(commands.stats(), commands_whole.stats()));

  // COBS round trip.
  std::vector<std::uint8_t> stuffed;
  v1::cobs_encode(stream, stuffed);
  check(stuffed.size() <= stream.size() + stream.size() / 254 + 1);
  for (const std::uint8_t b : stuffed) check(b != 0x00);
  const auto unstuffed = v1::cobs_decode(stuffed);
  check(unstuffed.has_value() && unstuffed->size() == stream.size());
  for (std::size_t i = 0; i < stream.size(); ++i) check((*unstuffed)[i] == stream[i]);
  return 0;
}
