// The seat physics' cost per step (a minute of closed loop in simulated time must stay well under a
// second): one SeatModel step of 40 ms (a 25 Hz frame) with the contact solved for force and moment
// balance, while the air-springs fill and vent. Run with scripts/bench.sh sim_bench.
#include <benchmark/benchmark.h>

#include "firmware_bridge/board_frame.hpp"
#include "sim/seat_model.hpp"

namespace {

namespace fb = firmware_bridge;
constexpr std::uint8_t kInflate = fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2;
constexpr std::uint8_t kDeflate = fb::kValveVent1 | fb::kValveVent2;

void BM_SeatModelStep(benchmark::State& state, const char* passenger) {
  sim::SeatConfig config;
  config.passenger = sim::Passenger::preset(passenger);
  sim::SeatModel seat(config, 1);
  int i = 0;
  for (auto _ : state) {
    const bool inflate = (i++ / 100) % 2 == 0;  // fill for 4 s, vent for 4 s
    seat.step(0.04, inflate ? sim::ActuatorState{.valves = kInflate, .compressor_volts = 12}
                            : sim::ActuatorState{.valves = kDeflate});
    benchmark::DoNotOptimize(seat.truth().metrics.brd_percent);
  }
  // A minute of closed loop at 25 Hz is 1500 steps.
  state.counters["s_per_closed_loop_minute"] =
      benchmark::Counter(static_cast<double>(state.iterations()) / 1500.0,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_SeatModelStep, f05, "f05");
BENCHMARK_CAPTURE(BM_SeatModelStep, m50, "m50");
BENCHMARK_CAPTURE(BM_SeatModelStep, m95, "m95");

}  // namespace

BENCHMARK_MAIN();
