// The comfort oracle: the best comfort the two lumbar air-springs can give one seated passenger,
// and the shortest time the pump and valves can take the air-springs there. It is what ALAS is
// measured against in `seat-lab alas-bench` (docs/simulator.md, "The comfort oracle"). Pure: a
// function over a plant model and a grid; lab/seat_oracle.hpp puts the simulated seat behind it.
//
//   lab::OracleGrid grid;  // 0..5.5 kPa each, coarse 0.25 kPa then fine 0.05 kPa
//   lab::OracleOptimum best = lab::search_oracle(steady_state, grid, limits, config, false);
//   lab::FillTime t = lab::minimum_fill_time(plant, best.gauge_kpa, false, {});
//
// Errors: search_oracle() throws std::invalid_argument naming the bad grid field; the plant's own
// failures are its business (a point it cannot solve comes back with valid = false).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "control/lumbar_controller.hpp"

namespace lab {

// The comfort of one steady state, as ALAS's cost weighs it (seat_agent::comfort_cost).
struct ComfortPoint {
  double brd_percent = 0;
  double box_distance = 0;  // of the region shares from the Zenk box
  double peak_kpa = 0;      // the largest cell pressure
  bool valid = true;        // the plant found a steady state there
};

// The plant at steady state with its air-springs held at these gauge pressures (1 lower, 2 upper).
using SteadyStateFn = std::function<ComfortPoint(const std::array<double, 2>& gauge_kpa)>;

// The pressures searched, the same range for both air-springs. Every point of the coarse grid is
// evaluated; then the fine grid within refine_span_kpa of each of the refine_candidates best
// coarse points. coarse_step_kpa == fine_step_kpa is the exhaustive fine grid.
struct OracleGrid {
  double min_kpa = 0.0;
  double max_kpa = 5.5;  // ALAS's max_setpoint_kpa: the supervisor vents at 6 kPa
  double coarse_step_kpa = 0.25;
  double fine_step_kpa = 0.05;
  double refine_span_kpa = 0.25;
  int refine_candidates = 4;

  std::vector<std::string> validate() const;  // one line per bad field, empty when good
};

// What a point must not do to be the best: what the bench counts against a controller.
struct OracleLimits {
  std::array<double, 2> start_kpa{};  // where the case starts (always a candidate)
  ComfortPoint start;                 // its comfort
  double peak_limit_kpa = 20.0;       // no cell above this by the actuation (thesis §5.1)
};

struct OracleOptimum {
  std::array<double, 2> gauge_kpa{};
  ComfortPoint comfort;
  double cost = 0;
  int points_evaluated = 0;
};

// The feasible point of least cost: feasible means the plant solved it, its BRD% is no worse than
// the start's, and it puts no cell above peak_limit_kpa unless the start already had one there.
// coupled: both air-springs at one pressure (the thesis link, Table 4-7, moves both together),
// searched on the diagonal only. Ties go to the lower pressures (less air for the same comfort).
OracleOptimum search_oracle(const SteadyStateFn& plant, const OracleGrid& grid,
                            const OracleLimits& limits, const seat_agent::ControllerConfig& cost,
                            bool coupled);

// What the fastest fill drives: valves (firmware_bridge::ValveBit mask) and volts in, the true
// air-spring gauge pressures out.
class FillPlant {
 public:
  virtual ~FillPlant() = default;
  virtual void step(double dt_s, std::uint8_t valves, std::uint8_t compressor_volts) = 0;
  virtual std::array<double, 2> gauge_kpa() const = 0;
};

struct FillOptions {
  double step_s = 0.02;
  double max_s = 120.0;
  std::uint8_t full_volts = 15;  // safety::kMaxVolts
};

struct FillTime {
  double seconds = 0;
  bool reached = true;  // false: max_s passed first (a target above what the pump can give)
};

// The shortest time from the plant's state to target_kpa: the compressor at full volts and every
// air-spring below its target filling, each closed the moment it reaches its target (the crossing
// interpolated within the step); one above its target vents. The pump's flow falls with the back
// pressure and an open fill valve lowers it, so no valve schedule delivers air faster. coupled:
// both valves move together until the mean of the two pressures reaches the target's mean.
FillTime minimum_fill_time(FillPlant& plant, const std::array<double, 2>& target_kpa, bool coupled,
                           const FillOptions& options);

}  // namespace lab
