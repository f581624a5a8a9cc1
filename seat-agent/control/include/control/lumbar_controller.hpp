// ALAS, the automatic lumbar adjustment: from the measured pressure map and the air-spring
// pressures, choose the air-springs' set-points and drive the compressor and valves toward them.
// Pure: fed by values and a clock in milliseconds. Its output is a *request*: the safety
// supervisor (safety/safety_supervisor.hpp) has the last word.
//
//   seat_agent::LumbarController alas(seat_agent::ControllerConfig{});
//   alas.set_mode(seat_agent::ControlMode::kAuto);
//   // every frame:
//   safety::ActuatorCommand request = alas.update(t_ms, &metrics, pneumatics);
//   request = supervisor.update(inputs, request).command;
//
// Modes:
//   kAuto     outer loop (set-point search over both air-springs, see below) + inner loop
//   kManual   the passenger's lumbar level 0..10 mapped to set-points; inner loop only
//   kThesisP  the thesis's method as a baseline: a set-point from the lumbar-share error,
//             re-evaluated every frame, tracked by P control (k_p = 15/6 V/kPa, §5.2.3) with
//             both air-springs in parallel on air-spring 1's pressure signal
//   kOff      hold: valves closed, compressor off
//
// Outer loop (kAuto), after thesis §4.1.1 IV: sweep the air-springs up (as fast as the pump and
// the set-point rate limit allow) while scoring a comfort cost (BRD%, distance of the region
// shares from the ideal box, peak pressure) at the measured pressure; when the cost has stayed
// well above its best over a stretch of pressure, the optimum has been passed: come back to the
// pressures where it was best and hold. A measured peak near 20 kPa ends the sweep up (and a
// point there is never "best"), so the actuation does not push a cell over the thesis's limit;
// nor is a point where BRD% is worse than at the start (the box is sought while lowering BRD%).
// "Best" is judged by the worst cost within robust_span_kpa of a point: a low point at the edge
// of a cliff cannot be held to within a pressure count, a good neighbourhood can. A best no
// clearer than the start sends the air-springs back to where they started. With
// the passenger's learned settings (warm start) it goes straight there. The sweep splits the
// push evenly, so it heads for the range's top corner (both at max_setpoint_kpa), where most
// passengers' comfort optimum lies; its fills run the pump at full volts, and when it turns back
// a set-point ahead of the pressure is brought back to it, so no air goes in past the decision.
// A shift, recline or new passenger (a sustained change of the map) restarts it.
//
// Inner loop: per air-spring fill/hold/vent with a deadband and hysteresis (no valve chatter);
// the shared compressor's integer volts from a PI on the largest filling error, with anti-windup
// (integrator clamped and frozen when saturated or not filling) and a volts slew limit; set-point
// changes are rate-limited so the passenger feels a gentle change.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "safety/safety_supervisor.hpp"
#include "sensing/metrics.hpp"

namespace seat_agent {

enum class ControlMode : std::uint8_t { kOff, kAuto, kManual, kThesisP };
std::string_view to_string(ControlMode mode);
std::optional<ControlMode> parse_control_mode(std::string_view text);  // off|auto|manual|thesis-p

enum class IdealModel : std::uint8_t { kZenk, kMergl };

// What the controller knows of the person in the seat (from the hub's profile).
struct PassengerPreference {
  IdealModel ideal = IdealModel::kZenk;
  double lumbar_preference = 0.0;  // -1 (less support) .. +1 (more), scales the cost's optimum
  std::optional<std::array<double, 2>> learned_gauge_kpa;  // warm start from the last flight
};

// The pneumatic state as the board reports it.
struct PneumaticReading {
  double t_ms = 0;
  double cabin_kpa = 101.325;
  std::array<double, 2> gauge_kpa{};  // air-spring 1 (lower), 2 (upper)
};

struct ControllerConfig {
  // Inner loop.
  double deadband_kpa = 0.15;         // hold within this (one pressure ADC count is 0.125 kPa)
  double vent_hysteresis_kpa = 0.05;  // a vent closes once the error is back within this
  double start_filter_s = 0.4;        // a fill or vent starts on the error averaged over this
  double kp_volts_per_kpa = 6.0;
  double ki_volts_per_kpa_s = 4.0;
  double integrator_limit_volts = 8.0;
  int min_run_volts = 5;                 // below this the pump does not move air against the load
  double volts_slew_per_s = 30.0;        // compressor volts change at most this fast
  double setpoint_rate_kpa_per_s = 1.2;  // gentle for the passenger
  double max_setpoint_kpa = 5.5;         // below the supervisor's 6 kPa vent limit
  // In kAuto a fill runs the compressor at 15 V (the slew limit still applies) rather than on the
  // PI: the valve closes at the set-point on the newest reading, and the search waits on the air.
  bool auto_fills_at_full_volts = true;
  // The board moves both air-springs together (the thesis link: Table 4-7's inflate / deflate /
  // close act on both). Then the search is over one pressure and the inner loop fills or vents
  // both as one; a split between them would only make the board vent both.
  bool coupled_air_springs = false;
  // Outer loop.
  double sweep_down_kpa = 2.0;         // a restarted search first sweeps down this far
  double overshoot_margin = 5.0;       // cost above its best by this (BRD% points)...
  double passed_span_kpa = 2.0;        // ...over this much pressure past the best: passed it
  double min_gain_cost = 2.5;          // a best must beat the search's start by this to be taken
  double brd_tolerance = 0.5;          // ...and its BRD% be no worse than the start's + this
  double robust_span_kpa = 0.15;       // a point's cost is the worst within this of it (0: off)
  double return_undershoot_kpa = 0.5;  // coming back, go this far below the best, then up to it
  double empty_below_kpa = 0.5;        // a best pressure below this is held empty
  double box_weight = 40.0;            // cost per unit of share-distance from the box
  double peak_weight = 1.0;            // cost per kPa of peak above peak_soft_kpa
  double peak_soft_kpa = 16.0;
  // The thesis keeps every cell under 20 kPa (§5.1, after [20]). Near it the FSRs are close to
  // saturation and read a rise of the true peak in steps of ~0.3 kPa, too late to stop on, so a
  // sweep stops going up once the measured peak reaches peak_guard_kpa, unless the passenger's
  // own peak was already over peak_limit_kpa + peak_rise_kpa when the search started: that peak
  // is not the seat's doing (a reclined back's shoulders), and the cost's peak term weighs it.
  double peak_guard_kpa = 19.0;
  double peak_limit_kpa = 20.0;
  double peak_rise_kpa = 0.5;
  // A sustained change of any of these restarts the search: a shift, a recline, a new passenger.
  // BRD% alone also moves when an element crosses the active threshold as a held air-spring
  // wanders within its deadband, so its own threshold is wide; the load on the mat and where it
  // sits are what a person's movement changes.
  double restart_brd_change = 8.0;     // [BRD% points]
  double restart_share_change = 0.06;  // lumbar region share
  double restart_load_change = 0.12;   // fraction of the mat's total force
  double restart_cop_change_m = 0.02;  // centre of pressure along the spine
  double restart_after_ms = 1500;
  int manual_levels = 10;
  // Thesis baseline (kThesisP).
  double thesis_kp_volts_per_kpa = 15.0 / 6.0;
  double thesis_setpoint_gain_kpa = 30.0;  // kPa of set-point per unit of lumbar-share error

  std::vector<std::string> validate() const;
};

// ALAS's comfort cost, lower is better: BRD% plus the region shares' distance from the ideal box
// and the peak above peak_soft_kpa, weighted as the config says. The outer loop scores the
// measured map with it; seat-lab's comfort oracle scores the simulator's true map with it.
double comfort_cost(const ControllerConfig& config, double brd_percent, double box_distance,
                    double peak_kpa);

enum class OuterPhase : std::uint8_t { kIdle, kSearching, kReturning, kHolding };
std::string_view to_string(OuterPhase phase);

struct ControllerStatus {
  ControlMode mode = ControlMode::kOff;
  OuterPhase phase = OuterPhase::kIdle;
  std::array<double, 2> setpoint_kpa{};  // what the inner loop tracks now (rate-limited)
  std::array<double, 2> target_kpa{};    // where the outer loop wants to go
  std::array<double, 2> best_kpa{};      // the air-spring pressures at the best cost so far
  double best_cost = 0;
  double cost = 0;
  double lower_share = 0.5;  // share of the lumbar push on the lower air-spring
  int searches = 0;          // restarts of the outer loop
  double integrator_volts = 0;
  int pump_limited = 0;  // times a set-point was lowered to what the pump could reach
};

class LumbarController {
 public:
  explicit LumbarController(ControllerConfig config);  // throws std::invalid_argument

  void set_mode(ControlMode mode);
  void set_manual_level(int level);  // 0..manual_levels
  void set_preference(const PassengerPreference& preference);
  // Forget the search (a lockout released, a new passenger): the next update starts over.
  void restart();

  // metrics: the newest map's metrics, or nullptr if no new frame. Returns the request.
  safety::ActuatorCommand update(double t_ms, const Metrics* metrics,
                                 const PneumaticReading& pneumatics);

  const ControllerStatus& status() const { return status_; }
  const ControllerConfig& config() const { return config_; }
  // The settings to store in the passenger's profile at deboarding.
  std::array<double, 2> learned_gauge_kpa() const { return status_.best_kpa; }

 private:
  double cost_of(const Metrics& metrics) const;
  void outer_auto(double t_ms, const Metrics& metrics);
  void outer_thesis(const Metrics& metrics);
  void detect_change(double t_ms, const Metrics& metrics);
  void start_search(double t_ms, const Metrics& metrics);
  std::array<double, 2> split(double level_kpa) const;
  void go_to(const std::array<double, 2>& wanted_kpa);
  bool at_target() const;  // set-points reached their targets and the pressures followed
  void choose_robust_best();
  std::array<double, 2> held_kpa(double level_kpa, const std::array<double, 2>& gauge_kpa) const;
  void take_hold_reference(const Metrics& metrics);  // what detect_change() compares against
  bool air_moving() const;  // the inner loop is filling, or venting one that holds air
  double measured_level() const;
  double top_level() const;  // the highest level split() can give without clipping
  safety::ActuatorCommand inner(double dt_s, const PneumaticReading& pneumatics);
  safety::ActuatorCommand inner_independent(double dt_s, const PneumaticReading& pneumatics);
  safety::ActuatorCommand inner_thesis(const PneumaticReading& pneumatics);

  ControllerConfig config_;
  ControllerStatus status_;
  PassengerPreference preference_;
  int manual_level_ = 0;
  double last_t_ms_ = -1;
  // Outer-loop search state. A "level" is the mean of the two gauge pressures; split() turns it
  // into the two set-points.
  double best_level_kpa_ = 0;
  double sweep_end_kpa_ = 0;
  bool sweeping_up_ = true;
  double smoothed_cost_ = 0;
  double smoothed_peak_kpa_ = 0;
  double search_start_peak_kpa_ = 0;
  double search_start_cost_ = 0;
  double smoothed_brd_ = 0;
  struct SweepSample {
    double level_kpa;
    double cost;
    std::array<double, 2> gauge_kpa;
    bool eligible;
  };
  std::vector<SweepSample> sweep_samples_;  // this search's sweep up
  double search_start_brd_ = 0;
  std::array<double, 2> search_start_kpa_{};
  bool search_pending_ = true;
  // Change detection while holding.
  double hold_brd_ = 0;
  double hold_lumbar_share_ = 0;
  double hold_force_n_ = 0;
  double hold_cop_y_m_ = 0;
  double hold_since_ms_ = 0;
  std::optional<std::array<double, 2>> return_kpa_;  // where go_to() is going (from below)
  double change_since_ms_ = -1;
  // Inner loop state.
  std::array<bool, 2> venting_{false, false};
  std::array<bool, 2> filling_{false, false};
  double volts_ = 0;
  double now_ms_ = 0;
  std::array<double, 2> stall_since_ms_{-1, -1};
  std::array<double, 2> stall_start_kpa_{};
  std::array<double, 2> gauge_kpa_{};     // the newest measured air-spring pressures
  std::array<double, 2> filtered_kpa_{};  // their short average (start_filter_s)
  bool have_filtered_ = false;
};

}  // namespace seat_agent
