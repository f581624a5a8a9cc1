// Decode throughput per protocol, fed as a serial read delivers it (chunks of up to 4 KiB), in
// frames/s and bytes/s, beside what a 115200-baud 8N1 line can carry (10 bits per byte).
//
//   build/release/bench/decode_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace fb = firmware_bridge;

namespace {

constexpr std::size_t kFramesPerStream = 256;
constexpr std::size_t kReadChunkBytes = 4096;
constexpr double kLineBaud = 115200.0;
constexpr double kBitsPerByte8N1 = 10.0;

// Realistic readings: a seated back spreads over most of the mat, 150 to 700 counts.
std::array<std::uint16_t, fb::kFsrCount> sample_readings(std::mt19937& rng) {
  std::uniform_int_distribution<int> counts(150, 700);
  std::array<std::uint16_t, fb::kFsrCount> adc{};
  for (auto& a : adc) a = static_cast<std::uint16_t>(counts(rng));
  return adc;
}

std::vector<std::uint8_t> thesis_stream() {
  std::mt19937 rng(1);
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < kFramesPerStream; ++i) {
    const auto adc = sample_readings(rng);
    const std::array<std::uint16_t, 3> pressures{732, 760, 741};
    const std::string line = fb::thesis::encode_frame(adc, pressures);
    bytes.insert(bytes.end(), line.begin(), line.end());
  }
  return bytes;
}

std::vector<std::uint8_t> v1_stream() {
  std::mt19937 rng(1);
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < kFramesPerStream; ++i) {
    fb::v1::MatFrame frame;
    frame.seq = static_cast<std::uint16_t>(i);
    frame.board_time_ms = static_cast<std::uint32_t>(i * 40);
    frame.fsr_adc = sample_readings(rng);
    frame.pressure_adc = {732, 760, 741, 790};
    frame.supply_adc = 682;
    const auto wire = fb::v1::encode_mat_frame(frame);
    bytes.insert(bytes.end(), wire.begin(), wire.end());
  }
  return bytes;
}

void decode(benchmark::State& state, fb::Protocol protocol,
            const std::vector<std::uint8_t>& stream) {
  std::uint64_t frames = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    auto decoder = fb::make_decoder(protocol);
    for (std::size_t offset = 0; offset < stream.size(); offset += kReadChunkBytes) {
      const std::size_t n = std::min(kReadChunkBytes, stream.size() - offset);
      decoder->feed({stream.data() + offset, n},
                    [&](const fb::BoardFrame& frame) { benchmark::DoNotOptimize(frame.seq); });
    }
    frames += decoder->stats().frames;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (frames != kFramesPerStream * state.iterations()) state.SkipWithError("frames lost");
  const double bytes_per_frame = static_cast<double>(stream.size()) / kFramesPerStream;
  const double line_frames_per_s = kLineBaud / kBitsPerByte8N1 / bytes_per_frame;
  state.SetBytesProcessed(static_cast<std::int64_t>(stream.size() * state.iterations()));
  state.SetItemsProcessed(static_cast<std::int64_t>(frames));
  state.counters["bytes_per_frame"] = bytes_per_frame;
  state.counters["line_115200_frames_per_s"] = line_frames_per_s;
  // Decoded frames per second over the frames a saturated 115200 line delivers per second.
  state.counters["x_line_115200"] = static_cast<double>(frames) / seconds / line_frames_per_s;
}

void BM_DecodeThesis(benchmark::State& state) {
  static const auto stream = thesis_stream();
  decode(state, fb::Protocol::kThesis, stream);
}
void BM_DecodeV1(benchmark::State& state) {
  static const auto stream = v1_stream();
  decode(state, fb::Protocol::kV1, stream);
}

BENCHMARK(BM_DecodeThesis);
BENCHMARK(BM_DecodeV1);

}  // namespace

BENCHMARK_MAIN();
