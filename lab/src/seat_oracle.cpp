#include "lab/seat_oracle.hpp"

#include "sensing/metrics.hpp"

namespace lab {
namespace {

// The seat model driven by the fastest fill: no passenger movement, the true pressures read.
class SeatFillPlant final : public FillPlant {
 public:
  explicit SeatFillPlant(const sim::SeatModel& seat) : seat_(seat) {}
  void step(double dt_s, std::uint8_t valves, std::uint8_t compressor_volts) override {
    seat_.step(dt_s, {.valves = valves,
                      .compressor_volts = compressor_volts,
                      .watchdog_tripped = false,
                      .never_commanded = false});
  }
  std::array<double, 2> gauge_kpa() const override {
    const auto& a = seat_.truth().air_springs;
    return {a[0].gauge_kpa, a[1].gauge_kpa};
  }

 private:
  sim::SeatModel seat_;
};

}  // namespace

ComfortPoint comfort_of(const sim::GroundTruth& truth) {
  return {
      .brd_percent = truth.metrics.brd_percent,
      .box_distance = seat_agent::fit_box(truth.region_share, seat_agent::zenk_2008_box()).distance,
      .peak_kpa = truth.metrics.peak_kpa,
      .valid = truth.solver_converged};
}

SeatOracle seat_oracle(const sim::SeatModel& at_start, const OracleGrid& grid,
                       const seat_agent::ControllerConfig& cost, bool coupled,
                       const FillOptions& fill) {
  SeatOracle o;
  const auto& start = at_start.truth();
  o.start_kpa = {start.air_springs[0].gauge_kpa, start.air_springs[1].gauge_kpa};
  o.start = comfort_of(start);
  sim::SeatModel held = at_start;
  const SteadyStateFn steady_state = [&held](const std::array<double, 2>& gauge_kpa) {
    // One air-spring at a time, each only when it moves: along a grid row only the second does.
    for (int k = 0; k < 2; ++k) {
      if (held.truth().air_springs[static_cast<std::size_t>(k)].gauge_kpa !=
          gauge_kpa[static_cast<std::size_t>(k)]) {
        held.set_air_spring_gauge_kpa(k, gauge_kpa[static_cast<std::size_t>(k)]);
      }
    }
    return comfort_of(held.truth());
  };
  o.best = search_oracle(steady_state, grid, {.start_kpa = o.start_kpa, .start = o.start}, cost,
                         coupled);
  SeatFillPlant plant(at_start);
  o.fill = minimum_fill_time(plant, o.best.gauge_kpa, coupled, fill);
  return o;
}

}  // namespace lab
