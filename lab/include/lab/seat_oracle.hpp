// The comfort oracle (lab/comfort_oracle.hpp) on the simulated seat. The seat as a case starts
// (the passenger seated, the air-springs as they are, the controller not yet on) is copied; the
// copy's air-springs held at a grid point's pressures (sim::SeatModel::set_air_spring_gauge_kpa,
// the contact solved to steady state there) give that point's comfort on the TRUE map, and
// another copy driven by the fastest fill gives the minimum time to the optimum.
//
//   lab::ClosedLoopSeat seat(c, 1);
//   seat.run_s(3.0);  // seated, controller off
//   lab::SeatOracle o = lab::seat_oracle(seat.model(), {}, seat_agent::ControllerConfig{}, false);
//   o.best.comfort.brd_percent;  o.best.gauge_kpa;  o.fill.seconds;
#pragma once

#include <array>

#include "control/lumbar_controller.hpp"
#include "lab/comfort_oracle.hpp"
#include "sim/seat_model.hpp"

namespace lab {

// The comfort of the seat's true map as it is now.
ComfortPoint comfort_of(const sim::GroundTruth& truth);

struct SeatOracle {
  std::array<double, 2> start_kpa{};
  ComfortPoint start;
  OracleOptimum best;
  FillTime fill;  // from start_kpa to best.gauge_kpa
};

SeatOracle seat_oracle(const sim::SeatModel& at_start, const OracleGrid& grid,
                       const seat_agent::ControllerConfig& cost, bool coupled,
                       const FillOptions& fill = {});

}  // namespace lab
