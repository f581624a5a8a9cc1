// The calibration rig of thesis §4.2.2.2 in simulation: a linear actuator whose end effector
// carries a tissue analogue (20 % ballistic gel, the sensor's active area, h_b = 0.5") pressing a
// known force on one FSR, and a uniform-load plate (bladder) pressing the same known force on
// every FSR (the normalization load of Eq. 4-3/4-4). It drives a sim::FsrArray (its own, or the
// one inside a SeatModel, so maintenance runs on the seat's actual sensors) and yields the v1
// board frames the seat agent would read. Ground truth: the force on each sensor.
//
//   sim::CalibrationRig rig(mat::MatSpec::thesis(), {}, /*seed=*/7);
//   rig.set_uniform_load(1.57);                       // N on every sensor
//   const firmware_bridge::BoardFrame& f = rig.step(0.04);
//   rig.set_sensor_load(61, 5.0);                     // actuator on sensor 61 only
//   double truth = rig.force_n(61);                   // what is really pressing now
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "firmware_bridge/board_frame.hpp"
#include "mat/mat_spec.hpp"
#include "sim/fsr_model.hpp"

namespace sim {

struct RigParams {
  // The actuator moves the force toward its target at this rate (the thesis rig loads
  // "semi-automatically with increasing continuous load").
  double ramp_n_per_s = 20.0;
  // The gel spreads a little force onto the 8 neighbours of the pressed sensor (fraction of the
  // load on each); 0: all of it on the sensor's active area (the gel has the same area).
  double neighbour_spill_fraction = 0.0;
};

// Another physical mat of the same design: every sensor's normalization gain (the simulator's true
// sensitivity) multiplied by exp(gain_spread x a standard normal), seeded. With gain_spread = 0
// the thesis's own unit (Table A-0-1).
mat::MatSpec make_mat_unit(const mat::MatSpec& base, double gain_spread, std::uint64_t seed);

class CalibrationRig {
 public:
  // A rig with its own sensors (the mat on the bench).
  CalibrationRig(const mat::MatSpec& spec, FsrParams fsr, std::uint64_t seed,
                 RigParams params = {});
  // A rig pressing on existing sensors (the installed mat, e.g. SeatModel::fsrs() of an empty
  // seat). The array must outlive the rig.
  CalibrationRig(const mat::MatSpec& spec, FsrArray& fsrs, RigParams params = {});

  void set_uniform_load(double force_n);
  void set_sensor_load(int id, double force_n);
  void release();

  // Advances dt_s: the force ramps toward the target, the sensors step, a frame is sampled
  // (divider + ADC noise as SeatModel::sample does).
  const firmware_bridge::BoardFrame& step(double dt_s);
  const firmware_bridge::BoardFrame& frame() const { return frame_; }
  double time_s() const { return time_s_; }
  double time_ms() const { return time_s_ * 1000.0; }
  // True force on a sensor now (N), by sensor ID.
  double force_n(int id) const { return force_[static_cast<std::size_t>(id - 1)]; }
  FsrArray& fsrs() { return *fsrs_; }

 private:
  static constexpr std::size_t kN = firmware_bridge::kFsrCount;
  mat::MatSpec spec_;
  std::unique_ptr<FsrArray> owned_;
  FsrArray* fsrs_;
  RigParams params_;
  std::array<double, kN> target_{};
  std::array<double, kN> force_{};
  firmware_bridge::BoardFrame frame_;
  double time_s_ = 0;
  std::uint32_t seq_ = 0;
};

}  // namespace sim
