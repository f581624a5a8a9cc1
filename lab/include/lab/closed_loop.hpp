// One simulated seat in closed loop, in simulated time: the physics model's raw readings go
// through the same sensing pipeline, lumbar controller and safety supervisor as in the seat
// agent, and the supervisor's command drives the model's valves and compressor. No board bytes
// and no pty: this is the fast path for benchmarks (a minute of closed loop in milliseconds).
//
//   lab::ClosedLoopSeat seat({.passenger = "m50", .recline_deg = 100}, seed);
//   seat.run_s(3.0);                         // settle with the controller off
//   seat.controller().set_mode(seat_agent::ControlMode::kAuto);
//   seat.run_s(25.0, [&](const lab::LoopSample& s) { ... });
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "control/lumbar_controller.hpp"
#include "safety/safety_supervisor.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_pipeline.hpp"
#include "sim/seat_model.hpp"

namespace lab {

struct ClosedLoopCase {
  std::string passenger = "m50";
  double recline_deg = 100.0;
  sim::Posture posture = sim::Posture::kUpright;
  double rate_hz = 25.0;
  double pump_free_flow_l_per_min = 0;  // 0: the simulator's compressor (docs/simulator.md)
};

// What the loop saw and did in one period.
struct LoopSample {
  double t_s = 0;
  const sim::GroundTruth* truth = nullptr;
  const seat_agent::Metrics* measured = nullptr;
  safety::ActuatorCommand command;
  safety::SafetyState safety_state = safety::SafetyState::kNormal;
  std::uint32_t safety_faults = 0;
};

class ClosedLoopSeat {
 public:
  ClosedLoopSeat(const ClosedLoopCase& c, std::uint64_t seed);

  // Runs whole control periods for `seconds`, calling `observe` after each.
  void run_s(double seconds, const std::function<void(const LoopSample&)>& observe = {});

  seat_agent::LumbarController& controller() { return controller_; }
  sim::SeatModel& model() { return model_; }
  const seat_agent::Metrics& measured() const { return metrics_; }
  double time_s() const { return model_.time_s(); }

 private:
  sim::SeatModel model_;
  seat_agent::PressurePipeline pipeline_;
  seat_agent::LumbarController controller_;
  safety::SafetySupervisor supervisor_;
  seat_agent::Metrics metrics_;
  safety::ActuatorCommand command_;
  double period_s_;
};

}  // namespace lab
