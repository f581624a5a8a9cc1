// The simulated seat: a passenger (anthropometry, back contour, posture, recline) leaning on the
// backrest's PU foam (Ogden, thesis Table 5-1) with two lumbar air-springs under the 72-FSR mat,
// the pneumatics, the sensors and the cabin. Each step solves the contact between the torso and
// the foam for force and moment balance, moves gas, and advances the sensors. Pure: no I/O; time
// is simulated seconds (double) passed in by the caller, noise comes from an explicit seed.
//
//   sim::SeatModel seat({.passenger = sim::Passenger::preset("m50"), .recline_deg = 100}, 42);
//   seat.step(0.04, {.valves = kValveInlet | kValveFill1 | kValveFill2, .compressor_volts = 15});
//   sim::RawSample raw = seat.sample();                 // what MC1 would read
//   const sim::GroundTruth& t = seat.truth();           // what is really there
//   t.metrics.brd_percent;  t.pressure_grid_kpa[row][col];  t.air_springs[0].gauge_kpa;
//
// Errors: the constructor throws std::invalid_argument on an inconsistent config; step(), sample()
// and the event setters never throw (bad event values are clamped, unknown sensor IDs ignored).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sim/board_firmware.hpp"
#include "sim/cabin.hpp"
#include "sim/fsr_model.hpp"
#include "sim/ogden.hpp"
#include "sim/passenger.hpp"
#include "sim/pneumatics.hpp"
#include "sim/pressure_metrics.hpp"
#include "sim/seat_scenario.hpp"

namespace sim {

struct SeatConfig {
  mat::MatSpec mat = mat::MatSpec::thesis();
  std::optional<Passenger> passenger = Passenger::preset("m50");  // nullopt: empty seat
  Posture posture = Posture::kUpright;
  double recline_deg = 100.0;   // 90 (upright) .. 125
  double across_shift_m = 0.0;  // passenger's spine from the mat's centre line
  double cabin_kpa = kSeaLevelKpa;
  double supply_volts = 20.0;
  std::array<double, 2> initial_gauge_kpa{0.0, 0.0};  // air-springs 1 (lower), 2 (upper)
  // Backrest: the foam-with-gel stack's measured law (Table 5-1) over the sample's height
  // (Table A-0-7: l0 = 140.32 mm).
  OgdenModel foam = OgdenModel::thesis_foam_gel();
  double foam_thickness_m = 0.14032;
  double mat_bottom_above_seat_m = 0.10;  // centre of sensor row 0 above the seat surface
  double backrest_top_above_seat_m = 0.65;
  // Air-spring centres: across the mat's centre line; along, above the seat.
  std::array<double, 2> air_spring_above_seat_m{0.14, 0.22};
  PneumaticParams pneumatics;
  FsrParams fsr;
  double pressure_sensor_noise_kpa = 0.1;  // MPXHZ6130A, 1 sigma per frame
  double supply_noise_volts = 0.05;
  double sit_down_s = 1.0;  // the load ramps in / out over these
  double leave_s = 0.5;
};

struct AirSpringTruth {
  double gauge_kpa = 0;
  double absolute_kpa = 0;
  double volume_m3 = 0;
  double height_m = 0;  // membrane height c
  double load_n = 0;    // body load carried by the membrane
};

struct GroundTruth {
  static constexpr int kRows = 12;
  static constexpr int kCols = 6;
  double time_s = 0;
  bool seated = false;
  double load_fraction = 0;  // 0..1 while sitting down or leaving
  double recline_deg = 0;
  double pan_angle_deg = 0;               // Synchrotilt, Eq. 3-36
  double backrest_load_n = 0;             // normal load the link model asks the backrest to carry
  double contact_load_n = 0;              // what the contact solve put on the whole backrest
  double mat_load_n = 0;                  // the part of it on the mat's area
  std::array<double, 72> pressure_kpa{};  // true pressure at each FSR, by sensor ID - 1
  std::array<double, 72> force_n{};       // true force on each FSR's active area
  std::array<double, 72> rig_force_n{};   // of it, what the calibration rig presses (RigServer)
  std::array<std::array<double, kCols>, kRows> pressure_grid_kpa{};  // [row][col], row 0 bottom
  std::array<double, mat::kRegionCount> region_share{};  // A1..A5 of the load on the mat
  PressureMetrics metrics;                               // of pressure_kpa (Eq. 3-37 and friends)
  std::array<AirSpringTruth, 2> air_springs;
  double inlet_gauge_kpa = 0;
  std::uint8_t valves = 0;
  double compressor_volts = 0;
  double compressor_flow_l_per_min = 0;  // at cabin conditions
  double cabin_kpa = 0;
  double supply_volts = 0;
  int solver_iterations = 0;
  bool solver_converged = true;
};

class SeatModel {
 public:
  SeatModel(SeatConfig config, std::uint64_t seed);

  // Events at their t_s (model time); applied at the start of the step that reaches them.
  void schedule(const SeatScenario& scenario);
  void apply(const SeatScenarioEvent& event);

  void sit_down(const Passenger& passenger, Posture posture);
  void leave();
  void set_recline_deg(double deg, double rate_deg_s = 0.0);  // 0: at once
  void set_posture(Posture posture);
  void set_across_shift_m(double shift_m);
  void set_supply_volts(double volts) { supply_volts_ = volts; }
  void set_cabin_sensor_drift(double kpa_per_min) { cabin_sensor_drift_kpa_per_min_ = kpa_per_min; }
  void set_air_spring_gauge_kpa(int spring_index, double gauge_kpa);  // 0 lower, 1 upper
  CabinPressure& cabin() { return cabin_; }
  FsrArray& fsrs() { return fsrs_; }
  Pneumatics& pneumatics() { return air_; }
  // The calibration rig pressing on the mat (sim::RigServer): a force per sensor (by ID - 1) on
  // top of what a body puts there; the applied force ramps toward the target at ramp_n_per_s in
  // step(), as the rig's actuator does.
  void set_rig_target_n(const std::array<double, 72>& target_n, double ramp_n_per_s);
  const std::array<double, 72>& rig_force_n() const { return rig_force_n_; }
  bool rig_at_target() const { return rig_force_n_ == rig_target_n_; }

  void step(double dt_s, const ActuatorState& actuators);
  RawSample sample() const;
  const GroundTruth& truth() const { return truth_; }
  double time_s() const { return time_s_; }
  const SeatConfig& config() const { return config_; }
  const std::optional<Passenger>& passenger() const { return passenger_; }

 private:
  struct Cell {
    double above_seat_m;
    double lever_m;               // above the hip joint
    double protrusion_m;          // body surface toward the backrest; <= -0.5 off the body
    std::array<double, 2> shape;  // air-spring dome heights per unit c
    int element;                  // row * cols + col on the mat, -1 off it
  };
  struct Sums;
  // The tabulated foam law: stress and d stress / d strain at a strain (linear interpolation).
  void foam_law(double strain, double& stress_kpa, double& stiffness_kpa) const;
  void build_cells();
  void rebuild_body();
  void evaluate(const std::array<double, 4>& q, double normal_n, double moment_nm, Sums& sums,
                std::array<double, 4>& residual) const;
  void solve_contact();
  // Newton on the torso's penetration and rotation, the membranes at equilibrium at each
  // iterate; true once the residuals are within tolerance.
  bool solve_torso(std::array<double, 4>& q, bool seated, double normal_n, double moment_nm,
                   int& iterations) const;
  // The torso's penetration where the first cell just touches the foam.
  void place_first_touch(std::array<double, 4>& q) const;
  // One Newton step of the torso, damped; false when the step is not finite.
  bool torso_newton_step(std::array<double, 4>& q, const Sums& s, const std::array<double, 4>& r,
                         double normal_n, double moment_nm) const;
  // The step halved until the torso residual falls below residual_n (at most 8 times).
  std::array<double, 4> damped_torso_step(const std::array<double, 4>& q,
                                          const std::array<double, 2>& step, double normal_n,
                                          double moment_nm, double residual_n) const;
  void set_cell_pressures(const std::array<double, 4>& q, bool seated);
  int solve_springs(std::array<double, 4>& q, double normal_n, double moment_nm, Sums& s,
                    std::array<double, 4>& r) const;
  double spring_slope(int k, double height_m, const Sums& s) const;
  void apply_due_events(double until_s);
  void release_gauge_hold();
  void hold_gauge_kpa_steps(const std::array<double, 2>& target_kpa);
  void fill_truth(const ActuatorState& actuators);

  SeatConfig config_;
  std::mt19937_64 rng_;
  FsrArray fsrs_;
  Pneumatics air_;
  CabinPressure cabin_;
  std::optional<Passenger> passenger_;
  Posture posture_;
  double recline_deg_;
  double recline_target_deg_;
  double recline_rate_deg_s_ = 0;
  double across_shift_m_;
  double load_fraction_ = 0;
  bool leaving_ = false;
  double supply_volts_;
  double cabin_sensor_offset_kpa_ = 0;
  double cabin_sensor_drift_kpa_per_min_ = 0;
  double time_s_ = 0;
  double cabin_kpa_;
  // Contact unknowns: torso penetration at the hip (m), torso rotation (rad), membrane heights.
  std::array<double, 4> q_{};
  // While set (not NaN), an air-spring's gauge pressure is held at this value by the solve.
  std::array<double, 2> hold_gauge_kpa_{std::nan(""), std::nan("")};
  std::vector<Cell> cells_;
  double cell_area_m2_ = 0;
  std::array<int, 72> sensor_cell_{};
  std::vector<double> cell_pressure_kpa_;
  // The foam law tabulated on a fine strain grid (the per-step path must not call pow()).
  std::vector<double> stress_table_kpa_;
  std::vector<double> stiffness_table_kpa_;
  double table_step_ = 0;
  std::vector<SeatScenarioEvent> pending_;
  std::size_t next_event_ = 0;
  std::array<double, 4> pressure_noise_kpa_{};
  double supply_noise_ = 0;
  GroundTruth truth_;
  ActuatorState last_actuators_;
  std::array<double, 72> rig_target_n_{};
  std::array<double, 72> rig_force_n_{};
  double rig_ramp_n_per_s_ = 20.0;
};

}  // namespace sim
