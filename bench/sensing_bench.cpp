// Raw board frame -> pressure map -> metrics, per frame (target: <= 10 us on one core).
// Inputs: a back-shaped load (peak in the lumbar, lighter upper back) that moves a little from
// frame to frame, so the creep gate, the fault detectors and the metrics all do real work.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/electrical.hpp"
#include "mat/mat_spec.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_pipeline.hpp"

namespace {

constexpr int kFrames = 64;

std::vector<firmware_bridge::BoardFrame> make_frames(const mat::MatSpec& spec, bool v1) {
  const seat_agent::CalibrationSet cal = seat_agent::CalibrationSet::from_mat(spec);
  std::vector<firmware_bridge::BoardFrame> frames(kFrames);
  for (int k = 0; k < kFrames; ++k) {
    firmware_bridge::BoardFrame& f = frames[static_cast<std::size_t>(k)];
    f.protocol = v1 ? firmware_bridge::Protocol::kV1 : firmware_bridge::Protocol::kThesis;
    std::array<std::uint16_t, firmware_bridge::kFsrCount> adc{};
    for (const mat::SensorSpec& s : spec.sensors) {
      const double dx = (s.col - 2.5) / 2.0, dy = (s.row - 3.0 - 0.3 * std::sin(0.2 * k)) / 4.0;
      const double force_n = 0.3 + 4.0 * std::exp(-(dx * dx + dy * dy));
      const auto i = static_cast<std::size_t>(s.id - 1);
      const seat_agent::CurveCalibration& c =
          cal.curves[static_cast<std::size_t>(cal.curve_of_sensor[i])];
      const double g = c.conductance_us_for(force_n / cal.gain(i, 0));
      adc[i] = firmware_bridge::adc_from_conductance_us(g);
      f.conductance_us[i] =
          static_cast<float>(v1 ? firmware_bridge::conductance_us_from_adc(adc[i]) : g);
    }
    if (v1) f.fsr_adc = adc;
  }
  return frames;
}

void run(benchmark::State& state, bool v1) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  seat_agent::PressurePipeline pipeline(spec);
  const auto frames = make_frames(spec, v1);
  double t_ms = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    const seat_agent::PressureMap& map = pipeline.process(frames[k], t_ms);
    const seat_agent::Metrics m =
        seat_agent::compute_metrics(pipeline.spec(), pipeline.config().metrics, map);
    benchmark::DoNotOptimize(m.brd_percent);
    k = (k + 1) % frames.size();
    t_ms += 40.0;  // 25 Hz, the thesis's lumbar control rate
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_ThesisFrameToMetrics(benchmark::State& state) { run(state, false); }
void BM_V1FrameToMetrics(benchmark::State& state) { run(state, true); }

}  // namespace

BENCHMARK(BM_ThesisFrameToMetrics);
BENCHMARK(BM_V1FrameToMetrics);
BENCHMARK_MAIN();
