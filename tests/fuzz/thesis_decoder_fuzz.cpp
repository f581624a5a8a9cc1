// libFuzzer target for the thesis MC1 text decoder.
//
// Input: byte 0 picks how many chunk sizes follow (1..8), each next byte is one chunk size
// (1..256, used in turn); the rest is the serial stream. The stream is fed in those chunks and,
// to a second decoder, in one piece. Invariants, checked with __builtin_trap:
//   - both decoders yield the same frames and the same counters (chunking does not matter);
//   - after every chunk, frames + drops == LF-terminated lines so far, plus one for a line still
//     open that is already longer than kMaxLineBytes (an overlong line is counted once, early);
//   - every frame is well formed: conductance >= 0 and finite <= kMaxFiniteConductanceUs or
//     +inf, pressures <= 1023, three pneumatic channels, seq counting 1, 2, 3...
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/thesis_protocol.hpp"

namespace {

namespace fb = firmware_bridge;
namespace thesis = firmware_bridge::thesis;

void check(bool condition) {
  if (!condition) __builtin_trap();
}

void check_frame(const fb::BoardFrame& frame, std::uint64_t expected_seq) {
  check(frame.protocol == fb::Protocol::kThesis);
  check(frame.seq == static_cast<std::uint32_t>(expected_seq));
  check(!frame.board_time_ms && !frame.fsr_adc && !frame.supply_adc && !frame.status);
  check(frame.pneumatic_channels == thesis::kPressureFields);
  for (const float g : frame.conductance_us) {
    check(g >= 0.0f);  // also rejects NaN
    check(std::isinf(g) || static_cast<double>(g) <= thesis::kMaxFiniteConductanceUs);
  }
  for (std::size_t i = 0; i < thesis::kPressureFields; ++i) {
    check(frame.pressure_adc[i] <= fb::kAdcFullScale);
  }
}

bool same_frame(const fb::BoardFrame& a, const fb::BoardFrame& b) {
  return a.seq == b.seq && a.pressure_adc == b.pressure_adc &&
         std::memcmp(a.conductance_us.data(), b.conductance_us.data(),
                     sizeof(float) * a.conductance_us.size()) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t size_count = data[0] % 8 + 1;
  if (size < 1 + size_count) return 0;
  std::size_t chunk_sizes[8];
  for (std::size_t i = 0; i < size_count; ++i) chunk_sizes[i] = std::size_t{data[1 + i]} + 1;
  const std::span<const std::uint8_t> stream(data + 1 + size_count, size - 1 - size_count);

  thesis::ThesisDecoder chunked;
  std::vector<fb::BoardFrame> chunked_frames;
  const fb::FrameCallback on_chunked_frame = [&](const fb::BoardFrame& frame) {
    check_frame(frame, chunked_frames.size() + 1);
    chunked_frames.push_back(frame);
  };

  std::uint64_t lines = 0;          // LF-terminated lines so far
  std::size_t open_line_bytes = 0;  // bytes since the last LF
  std::size_t offset = 0;
  for (std::size_t i = 0; offset < stream.size(); ++i) {
    std::size_t n = chunk_sizes[i % size_count];
    if (n > stream.size() - offset) n = stream.size() - offset;
    const auto chunk = stream.subspan(offset, n);
    chunked.feed(chunk, on_chunked_frame);
    offset += n;
    for (const std::uint8_t b : chunk) {
      if (b == '\n') {
        ++lines;
        open_line_bytes = 0;
      } else {
        ++open_line_bytes;
      }
    }
    const std::uint64_t open_overlong = open_line_bytes > thesis::kMaxLineBytes ? 1 : 0;
    const fb::DecoderStats& stats = chunked.stats();
    check(stats.frames == chunked_frames.size());
    check(stats.frames + stats.dropped_total() == lines + open_overlong);
    check(stats.bytes == offset);
    check(stats.lost_frames == 0 && stats.sequence_restarts == 0);
  }

  thesis::ThesisDecoder whole;
  std::vector<fb::BoardFrame> whole_frames;
  whole.feed(stream, [&](const fb::BoardFrame& frame) { whole_frames.push_back(frame); });
  check(whole.stats().bytes == chunked.stats().bytes);
  check(whole.stats().frames == chunked.stats().frames);
  check(whole.stats().dropped == chunked.stats().dropped);
  check(whole_frames.size() == chunked_frames.size());
  for (std::size_t i = 0; i < whole_frames.size(); ++i) {
    check(same_frame(whole_frames[i], chunked_frames[i]));
  }
  return 0;
}
