#include "control/lumbar_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace seat_agent {
namespace {

constexpr double kMaxVolts = safety::kMaxVolts;
constexpr std::size_t kA5 = static_cast<std::size_t>(mat::Region::kA5);
// The inner loop is "at" its set-point within this (the outer loop judges only then).
constexpr double kAtSetpointKpa = 0.15;
// A sweep up lasts well under a minute at 25 Hz; more samples than this are not kept.
constexpr std::size_t kMaxSweepSamples = 4096;

double approach(double value, double target, double max_step) {
  return value + std::clamp(target - value, -max_step, max_step);
}

}  // namespace

std::string_view to_string(ControlMode mode) {
  switch (mode) {
    case ControlMode::kOff:
      return "off";
    case ControlMode::kAuto:
      return "auto";
    case ControlMode::kManual:
      return "manual";
    case ControlMode::kThesisP:
      return "thesis-p";
  }
  return "unknown";
}

std::optional<ControlMode> parse_control_mode(std::string_view text) {
  for (const ControlMode m :
       {ControlMode::kOff, ControlMode::kAuto, ControlMode::kManual, ControlMode::kThesisP}) {
    if (to_string(m) == text) return m;
  }
  return std::nullopt;
}

std::string_view to_string(OuterPhase phase) {
  switch (phase) {
    case OuterPhase::kIdle:
      return "idle";
    case OuterPhase::kSearching:
      return "searching";
    case OuterPhase::kReturning:
      return "returning";
    case OuterPhase::kHolding:
      return "holding";
  }
  return "unknown";
}

std::vector<std::string> ControllerConfig::validate() const {
  std::vector<std::string> problems;
  const auto need = [&](bool ok, const char* what) {
    if (!ok) problems.emplace_back(what);
  };
  need(deadband_kpa > 0 && deadband_kpa < 1, "deadband_kpa must be in (0, 1)");
  need(vent_hysteresis_kpa >= 0 && vent_hysteresis_kpa < deadband_kpa,
       "vent_hysteresis_kpa must be in [0, deadband_kpa)");
  need(start_filter_s >= 0 && start_filter_s <= 5, "start_filter_s must be in [0, 5]");
  need(kp_volts_per_kpa >= 0 && ki_volts_per_kpa_s >= 0, "gains must be >= 0");
  need(integrator_limit_volts >= 0 && integrator_limit_volts <= kMaxVolts,
       "integrator_limit_volts must be in [0, 15]");
  need(min_run_volts >= 0 && min_run_volts <= 15, "min_run_volts must be in [0, 15]");
  need(volts_slew_per_s > 0, "volts_slew_per_s must be > 0");
  need(setpoint_rate_kpa_per_s > 0 && setpoint_rate_kpa_per_s <= 5,
       "setpoint_rate_kpa_per_s must be in (0, 5]");
  need(max_setpoint_kpa > 0 && max_setpoint_kpa < 6.0,
       "max_setpoint_kpa must be in (0, 6) (the supervisor vents at 6 kPa)");
  need(sweep_down_kpa >= 0 && sweep_down_kpa <= 6, "sweep_down_kpa must be in [0, 6]");
  need(passed_span_kpa > 0 && passed_span_kpa <= 6, "passed_span_kpa must be in (0, 6]");
  need(empty_below_kpa >= 0 && empty_below_kpa <= 2, "empty_below_kpa must be in [0, 2]");
  need(return_undershoot_kpa >= 0 && return_undershoot_kpa <= 6,
       "return_undershoot_kpa must be in [0, 6]");
  need(overshoot_margin > 0, "overshoot_margin must be > 0");
  need(min_gain_cost >= 0, "min_gain_cost must be >= 0");
  need(brd_tolerance >= 0, "brd_tolerance must be >= 0");
  need(robust_span_kpa >= 0 && robust_span_kpa <= 2, "robust_span_kpa must be in [0, 2]");
  need(peak_guard_kpa > peak_soft_kpa && peak_guard_kpa <= peak_limit_kpa,
       "peak_guard_kpa must be in (peak_soft_kpa, peak_limit_kpa]");
  need(peak_limit_kpa > 0 && peak_limit_kpa <= 40, "peak_limit_kpa must be in (0, 40]");
  need(peak_rise_kpa > 0 && peak_rise_kpa <= 5, "peak_rise_kpa must be in (0, 5]");
  need(restart_brd_change > 0 && restart_share_change > 0 && restart_load_change > 0 &&
           restart_cop_change_m > 0,
       "restart_* thresholds must be > 0");
  need(manual_levels >= 1 && manual_levels <= 100, "manual_levels must be in [1, 100]");
  need(thesis_kp_volts_per_kpa > 0, "thesis_kp_volts_per_kpa must be > 0");
  return problems;
}

LumbarController::LumbarController(ControllerConfig config) : config_(config) {
  if (const auto problems = config_.validate(); !problems.empty()) {
    std::string text = "invalid controller configuration:";
    for (const auto& p : problems) text += " " + p + ";";
    throw std::invalid_argument(text);
  }
  sweep_samples_.reserve(kMaxSweepSamples);  // no allocation in the control loop
}

void LumbarController::set_mode(ControlMode mode) {
  if (mode == status_.mode) return;
  status_.mode = mode;
  restart();
}

void LumbarController::set_manual_level(int level) {
  manual_level_ = std::clamp(level, 0, config_.manual_levels);
}

void LumbarController::set_preference(const PassengerPreference& preference) {
  preference_ = preference;
  restart();
}

void LumbarController::restart() {
  search_pending_ = true;
  status_.phase = OuterPhase::kIdle;
  change_since_ms_ = -1;
  status_.integrator_volts = 0;
}

double comfort_cost(const ControllerConfig& config, double brd_percent, double box_distance,
                    double peak_kpa) {
  return brd_percent + config.box_weight * box_distance +
         config.peak_weight * std::max(0.0, peak_kpa - config.peak_soft_kpa);
}

double LumbarController::cost_of(const Metrics& m) const {
  const BoxFit& box = preference_.ideal == IdealModel::kMergl ? m.mergl : m.zenk;
  return comfort_cost(config_, m.brd_percent, box.distance, m.peak_kpa);
}

std::array<double, 2> LumbarController::split(double level_kpa) const {
  // level is the mean of the two set-points; lower_share of their sum goes to the lower one.
  const double s = status_.lower_share;
  return {std::clamp(2.0 * level_kpa * s, 0.0, config_.max_setpoint_kpa),
          std::clamp(2.0 * level_kpa * (1.0 - s), 0.0, config_.max_setpoint_kpa)};
}

void LumbarController::start_search(double t_ms, const Metrics& m) {
  (void)t_ms;
  ++status_.searches;
  search_pending_ = false;
  return_kpa_.reset();
  // An even split: the sweep heads for the range's top corner, where the comfort optimum of most
  // passengers lies (docs/decisions/043-alas-sweeps-to-the-corner-at-full-volts.md). A split by
  // occupant size ended its sweep short of that corner, with one air-spring at 3 kPa or less.
  status_.lower_share = 0.5;
  status_.best_cost = std::numeric_limits<double>::infinity();
  smoothed_cost_ = cost_of(m);
  smoothed_peak_kpa_ = m.peak_kpa;
  search_start_peak_kpa_ = m.peak_kpa;
  search_start_cost_ = smoothed_cost_;
  smoothed_brd_ = m.brd_percent;
  search_start_brd_ = m.brd_percent;
  search_start_kpa_ = gauge_kpa_;
  sweep_samples_.clear();
  const auto& learned = preference_.learned_gauge_kpa;
  if (learned && status_.searches == 1) {
    // Warm start: go straight to what this passenger liked last time, then watch for changes.
    best_level_kpa_ = 0.5 * ((*learned)[0] + (*learned)[1]);
    status_.best_kpa = config_.coupled_air_springs
                           ? std::array<double, 2>{best_level_kpa_, best_level_kpa_}
                           : *learned;
    for (double& kpa : status_.best_kpa) kpa = std::clamp(kpa, 0.0, config_.max_setpoint_kpa);
    go_to(status_.best_kpa);
    return;
  }
  // Sweep: first down by up to sweep_down_kpa from where we are (a restart may sit above the new
  // optimum), then up to the top of the range, scoring the cost at the measured level.
  status_.phase = OuterPhase::kSearching;
  const double now_level = measured_level();
  sweeping_up_ = now_level < kAtSetpointKpa;
  sweep_end_kpa_ = sweeping_up_ ? top_level() : std::max(0.0, now_level - config_.sweep_down_kpa);
  status_.target_kpa = split(sweep_end_kpa_);
}

// Come back to where it was best (thesis §4.1.1 IV), from below, as the sweep went: where the
// membrane is slack the pressure changes little with volume, and coming down onto a pressure
// from above leaves far less air in the air-spring than going up to it had.
void LumbarController::go_to(const std::array<double, 2>& wanted_kpa) {
  return_kpa_.reset();
  // A set-point leading the pressure (the pump is slower than the set-point's rate limit) would
  // keep the fill valve open while it walks back at that rate: the air would go on past the
  // decision for seconds. Bring it back to the pressure at once; that moves no air.
  for (std::size_t k = 0; k < 2; ++k) {
    status_.setpoint_kpa[k] = std::min(status_.setpoint_kpa[k], std::max(gauge_kpa_[k], 0.0));
  }
  // Below the membrane's opening pressure an air-spring carries nothing: hold it empty rather
  // than chase a fraction of a kPa it cannot keep still.
  std::array<double, 2> kpa = wanted_kpa;
  for (double& p : kpa) {
    if (p < config_.empty_below_kpa) p = 0.0;
  }
  std::array<double, 2> first = kpa;
  bool from_above = false;
  for (std::size_t k = 0; k < 2; ++k) {
    if (kpa[k] > 0 && kpa[k] < gauge_kpa_[k] - kAtSetpointKpa) {
      first[k] = std::max(0.0, kpa[k] - config_.return_undershoot_kpa);
      from_above = true;
    }
  }
  if (from_above) return_kpa_ = kpa;
  status_.target_kpa = first;
  status_.phase = OuterPhase::kReturning;
}

double LumbarController::measured_level() const { return 0.5 * (gauge_kpa_[0] + gauge_kpa_[1]); }

double LumbarController::top_level() const {
  return config_.max_setpoint_kpa /
         (2.0 * std::max(status_.lower_share, 1.0 - status_.lower_share));
}

void LumbarController::detect_change(double t_ms, const Metrics& m) {
  const bool changed =
      std::abs(m.brd_percent - hold_brd_) > config_.restart_brd_change ||
      std::abs(m.region_share[kA5] - hold_lumbar_share_) > config_.restart_share_change ||
      std::abs(m.total_force_n - hold_force_n_) >
          config_.restart_load_change * std::max(hold_force_n_, 1.0) ||
      std::abs(m.cop_y_m - hold_cop_y_m_) > config_.restart_cop_change_m;
  if (!changed) {
    change_since_ms_ = -1;
    return;
  }
  if (change_since_ms_ < 0) change_since_ms_ = t_ms;
  // A shift, a recline or a new passenger: sustained, not a cough.
  if (t_ms - change_since_ms_ >= config_.restart_after_ms) start_search(t_ms, m);
}

void LumbarController::outer_auto(double t_ms, const Metrics& m) {
  if (!m.has_contact) {
    status_.phase = OuterPhase::kIdle;
    status_.target_kpa = {0.0, 0.0};
    search_pending_ = true;
    return;
  }
  if (search_pending_) start_search(t_ms, m);
  status_.cost = cost_of(m);
  // One frame's BRD% jumps as elements cross the active threshold: judge a short average.
  constexpr double kCostSmoothing = 0.25;
  smoothed_cost_ += kCostSmoothing * (status_.cost - smoothed_cost_);
  smoothed_peak_kpa_ += kCostSmoothing * (m.peak_kpa - smoothed_peak_kpa_);
  smoothed_brd_ += kCostSmoothing * (m.brd_percent - smoothed_brd_);
  // The seat must not be what pushes a cell over the limit (see peak_guard_kpa): the sweep stops
  // on the averaged peak, and no frame's peak over the guard is taken as the best.
  const bool guarded = search_start_peak_kpa_ < config_.peak_limit_kpa + config_.peak_rise_kpa;
  const bool peak_high = guarded && smoothed_peak_kpa_ >= config_.peak_guard_kpa;
  const bool any_peak_high =
      guarded && std::max(m.peak_kpa, smoothed_peak_kpa_) >= config_.peak_guard_kpa;
  switch (status_.phase) {
    case OuterPhase::kIdle:
      break;
    case OuterPhase::kSearching: {
      const double level = measured_level();
      // The first point is always a candidate, so a sweep stopped at once goes back to it.
      // Nor is a point where BRD% is worse than where the search started: the box is sought
      // while lowering BRD%, not at its expense.
      const bool brd_worse = smoothed_brd_ > search_start_brd_ + config_.brd_tolerance;
      const bool eligible = std::isinf(status_.best_cost) || !(any_peak_high || brd_worse);
      if (sweeping_up_ && sweep_samples_.size() < kMaxSweepSamples) {
        sweep_samples_.push_back({level, smoothed_cost_, gauge_kpa_, eligible});
      }
      if (eligible && smoothed_cost_ < status_.best_cost) {
        status_.best_cost = smoothed_cost_;
        best_level_kpa_ = level;
        status_.best_kpa = held_kpa(level, gauge_kpa_);
      }
      if (!sweeping_up_) {
        if (at_target()) {
          sweeping_up_ = true;
          sweep_end_kpa_ = top_level();
          status_.target_kpa = split(sweep_end_kpa_);
        }
        break;
      }
      // Past the optimum: the cost has stayed well above its best over a stretch of pressure.
      const bool passed_optimum = smoothed_cost_ > status_.best_cost + config_.overshoot_margin &&
                                  level > best_level_kpa_ + config_.passed_span_kpa;
      // The top: the range's end, or as far as the pump could take it (see inner()).
      const bool at_top = level >= top_level() - kAtSetpointKpa || at_target();
      if (passed_optimum || at_top || peak_high) {
        // Come back to where it was best (thesis §4.1.1 IV), adjusted by the passenger's taste;
        // a best no clearer than that over where the search started is noise (an element
        // crossing the active threshold): go back to the start.
        choose_robust_best();
        if (status_.best_cost > search_start_cost_ - config_.min_gain_cost) {
          status_.best_kpa = search_start_kpa_;
        }
        std::array<double, 2> chosen{};
        for (std::size_t k = 0; k < 2; ++k) {
          chosen[k] = std::clamp(status_.best_kpa[k] * (1.0 + 0.3 * preference_.lumbar_preference),
                                 0.0, config_.max_setpoint_kpa);
        }
        go_to(chosen);
      }
      break;
    }
    case OuterPhase::kReturning:
      if (at_target() && return_kpa_) {
        status_.target_kpa = *return_kpa_;  // down first; now up onto it
        return_kpa_.reset();
        break;
      }
      if (at_target()) {
        status_.phase = OuterPhase::kHolding;
        take_hold_reference(m);
        hold_since_ms_ = t_ms;
        change_since_ms_ = -1;
      }
      break;
    case OuterPhase::kHolding:
      // Air still moving (a refill, a vent) changes the map by the seat's own doing: that is no
      // passenger moving, so the reference follows until the air-springs are still again.
      if (air_moving()) hold_since_ms_ = t_ms;
      if (t_ms - hold_since_ms_ < config_.restart_after_ms) {
        // The map still settles after the last move (foam, creep): the reference for "the
        // passenger moved" is what it settles to, not the moment the set-point was reached.
        take_hold_reference(m);
        break;
      }
      detect_change(t_ms, m);
      break;
  }
}

// The lowest cost of the sweep often sits at the edge of a cliff (an element about to cross the
// active threshold), and a return lands within a pressure count or two of it: judge each point by
// the worst cost within robust_span_kpa of it and take the best of those.
void LumbarController::choose_robust_best() {
  if (config_.robust_span_kpa <= 0) return;
  double chosen_cost = std::numeric_limits<double>::infinity();
  const SweepSample* chosen = nullptr;
  for (const SweepSample& a : sweep_samples_) {
    if (!a.eligible) continue;
    double worst = a.cost;
    for (const SweepSample& b : sweep_samples_) {
      if (std::abs(b.level_kpa - a.level_kpa) <= config_.robust_span_kpa) {
        worst = std::max(worst, b.cost);
      }
    }
    if (worst < chosen_cost) {
      chosen_cost = worst;
      chosen = &a;
    }
  }
  if (chosen == nullptr) return;
  status_.best_cost = chosen_cost;
  best_level_kpa_ = chosen->level_kpa;
  status_.best_kpa = held_kpa(chosen->level_kpa, chosen->gauge_kpa);
}

// What the air-springs really held at a point of the sweep: the shared pump fills both, and
// their pressures need not follow the split of the set-points they are ramping toward.
std::array<double, 2> LumbarController::held_kpa(double level_kpa,
                                                 const std::array<double, 2>& gauge_kpa) const {
  return config_.coupled_air_springs ? std::array<double, 2>{level_kpa, level_kpa} : gauge_kpa;
}

void LumbarController::take_hold_reference(const Metrics& m) {
  hold_brd_ = m.brd_percent;
  hold_lumbar_share_ = m.region_share[kA5];
  hold_force_n_ = m.total_force_n;
  hold_cop_y_m_ = m.cop_y_m;
}

bool LumbarController::air_moving() const {
  for (std::size_t k = 0; k < 2; ++k) {
    // An air-spring venting to empty carries nothing whatever its valve does.
    if (filling_[k] || (venting_[k] && gauge_kpa_[k] > config_.empty_below_kpa)) return true;
  }
  return false;
}

bool LumbarController::at_target() const {
  for (std::size_t i = 0; i < 2; ++i) {
    if (std::abs(status_.setpoint_kpa[i] - status_.target_kpa[i]) > 1e-9) return false;
    if (std::abs(gauge_kpa_[i] - status_.setpoint_kpa[i]) > kAtSetpointKpa) return false;
  }
  return true;
}

void LumbarController::outer_thesis(const Metrics& m) {
  // The thesis's loop: the set-point follows the lumbar share's distance from the ideal,
  // recomputed from the measured pressure every frame (Fig. 5-9); no search, no memory.
  status_.phase = m.has_contact ? OuterPhase::kHolding : OuterPhase::kIdle;
  if (!m.has_contact) {
    status_.target_kpa = {0.0, 0.0};
    return;
  }
  const BoxFit& box = preference_.ideal == IdealModel::kMergl ? m.mergl : m.zenk;
  const double error = box.nearest_share[kA5] - m.region_share[kA5];
  const double setpoint = std::clamp(gauge_kpa_[0] + config_.thesis_setpoint_gain_kpa * error, 0.0,
                                     config_.max_setpoint_kpa);
  status_.target_kpa = {setpoint, setpoint};
  status_.setpoint_kpa = status_.target_kpa;  // no rate limit in the thesis loop
  status_.cost = cost_of(m);
  status_.best_kpa = status_.target_kpa;
}

safety::ActuatorCommand LumbarController::inner_thesis(const PneumaticReading& pn) {
  // P control on air-spring 1's signal, both in parallel; negative errors open the exits.
  const double error = status_.setpoint_kpa[0] - pn.gauge_kpa[0];
  if (error > 0) {
    const double volts = std::round(config_.thesis_kp_volts_per_kpa * error);
    const auto v = static_cast<std::uint8_t>(std::clamp(volts, 0.0, kMaxVolts));
    if (v == 0) return {};
    return {static_cast<std::uint8_t>(safety::kInlet | safety::kFill[0] | safety::kFill[1]), v};
  }
  if (error < 0) return {safety::kVentBoth, 0};
  return {};
}

safety::ActuatorCommand LumbarController::inner(double dt_s, const PneumaticReading& pn) {
  if (config_.coupled_air_springs) {
    // One pressure: both set-points are equal (split() at 0.5) and the board fills or vents both,
    // so judge and drive their mean as if it were one air-spring.
    PneumaticReading one = pn;
    const double mean_kpa = 0.5 * (pn.gauge_kpa[0] + pn.gauge_kpa[1]);
    one.gauge_kpa = {mean_kpa, mean_kpa};
    status_.setpoint_kpa[1] = status_.setpoint_kpa[0];
    status_.target_kpa[1] = status_.target_kpa[0];
    safety::ActuatorCommand out = inner_independent(dt_s, one);
    if ((out.valves & safety::kVentBoth) != 0) return {safety::kVentBoth, 0};
    if ((out.valves & (safety::kFill[0] | safety::kFill[1])) != 0) {
      out.valves = safety::kInlet | safety::kFill[0] | safety::kFill[1];
    }
    return out;
  }
  return inner_independent(dt_s, pn);
}

safety::ActuatorCommand LumbarController::inner_independent(double dt_s,
                                                            const PneumaticReading& pn) {
  safety::ActuatorCommand out;
  double fill_error = 0;
  bool any_filling = false;
  // One pressure count is 0.125 kPa and each reading carries ~0.1 kPa of noise: starting a fill or
  // a vent on one frame would make a held air-spring chatter (and run the pump) on noise alone.
  // Starting judges a short average; stopping judges the newest reading, so nothing overshoots.
  const double alpha =
      config_.start_filter_s > 0 ? std::clamp(dt_s / config_.start_filter_s, 0.0, 1.0) : 1.0;
  for (std::size_t i = 0; i < 2; ++i) {
    filtered_kpa_[i] = have_filtered_
                           ? filtered_kpa_[i] + alpha * (pn.gauge_kpa[i] - filtered_kpa_[i])
                           : pn.gauge_kpa[i];
  }
  have_filtered_ = true;
  for (std::size_t i = 0; i < 2; ++i) {
    const double error = status_.setpoint_kpa[i] - pn.gauge_kpa[i];
    const double steady_error = status_.setpoint_kpa[i] - filtered_kpa_[i];
    if (venting_[i]) {
      venting_[i] = error < -config_.vent_hysteresis_kpa;
    } else if (steady_error < -config_.deadband_kpa && error < -config_.deadband_kpa) {
      venting_[i] = true;
    }
    if (filling_[i]) {
      filling_[i] = error > 0;
    } else if (steady_error > config_.deadband_kpa && error > config_.deadband_kpa &&
               status_.setpoint_kpa[i] > config_.deadband_kpa) {
      // (An empty set-point is never filled toward: a reading a count below zero is the
      // sensor's offset, not air to make up.)
      filling_[i] = true;
    }
    if (venting_[i]) filling_[i] = false;
    // The pump's limit: filling at high volts with no rise for a while means this set-point is
    // out of reach (the load on the membrane, the pump's stall pressure). Take what we have
    // rather than run the compressor into its duty limit.
    constexpr double kStallWindowMs = 3000.0;
    constexpr double kStallMinRiseKpa = 0.1;
    constexpr int kStallVolts = 12;
    if (filling_[i] && volts_ >= kStallVolts) {
      if (stall_since_ms_[i] < 0) {
        stall_since_ms_[i] = now_ms_;
        stall_start_kpa_[i] = pn.gauge_kpa[i];
      } else if (pn.gauge_kpa[i] - stall_start_kpa_[i] >= kStallMinRiseKpa) {
        stall_since_ms_[i] = -1;
      } else if (now_ms_ - stall_since_ms_[i] >= kStallWindowMs) {
        status_.target_kpa[i] = std::min(status_.target_kpa[i], pn.gauge_kpa[i]);
        status_.setpoint_kpa[i] = status_.target_kpa[i];
        filling_[i] = false;
        stall_since_ms_[i] = -1;
        ++status_.pump_limited;
      }
    } else {
      stall_since_ms_[i] = -1;
    }
    if (filling_[i]) {
      out.valves |= safety::kFill[i];
      any_filling = true;
      fill_error = std::max(fill_error, error);
    }
    if (venting_[i]) out.valves |= safety::kVent[i];
  }
  if (!any_filling) {
    // Stopping is always allowed at once; the integrator starts afresh next time.
    status_.integrator_volts = 0;
    volts_ = 0;
    return out;
  }
  out.valves |= safety::kInlet;
  double u = config_.kp_volts_per_kpa * fill_error + status_.integrator_volts;
  const bool saturated = u >= kMaxVolts;
  if (!saturated) {  // anti-windup: integrate only while the output can still follow
    status_.integrator_volts =
        std::clamp(status_.integrator_volts + config_.ki_volts_per_kpa_s * fill_error * dt_s,
                   -config_.integrator_limit_volts, config_.integrator_limit_volts);
  }
  u = std::clamp(u, static_cast<double>(config_.min_run_volts), kMaxVolts);
  // The outer loop's fills go at the pump's fastest: the fill valve closes on the newest reading
  // the moment it reaches the set-point, so speed costs no overshoot, and the PI's slowing near
  // the set-point only added seconds to every search (the minimum fill time is at 15 V).
  if (status_.mode == ControlMode::kAuto && config_.auto_fills_at_full_volts) u = kMaxVolts;
  volts_ = approach(volts_, u, config_.volts_slew_per_s * dt_s);
  volts_ = std::max(volts_, static_cast<double>(config_.min_run_volts));
  out.compressor_volts = static_cast<std::uint8_t>(std::lround(std::clamp(volts_, 0.0, kMaxVolts)));
  return out;
}

safety::ActuatorCommand LumbarController::update(double t_ms, const Metrics* metrics,
                                                 const PneumaticReading& pn) {
  const double dt_s = last_t_ms_ < 0 ? 0.0 : std::clamp((t_ms - last_t_ms_) / 1000.0, 0.0, 0.5);
  last_t_ms_ = t_ms;
  now_ms_ = t_ms;
  gauge_kpa_ = pn.gauge_kpa;
  switch (status_.mode) {
    case ControlMode::kOff:
      filling_ = {false, false};
      venting_ = {false, false};
      volts_ = 0;
      return {};
    case ControlMode::kThesisP:
      if (metrics != nullptr) outer_thesis(*metrics);
      return inner_thesis(pn);
    case ControlMode::kManual: {
      const double level = config_.max_setpoint_kpa * manual_level_ / config_.manual_levels;
      status_.target_kpa = {level, level};
      status_.phase = OuterPhase::kHolding;
      break;
    }
    case ControlMode::kAuto:
      if (metrics != nullptr) outer_auto(t_ms, *metrics);
      break;
  }
  const double max_step = config_.setpoint_rate_kpa_per_s * dt_s;
  for (std::size_t i = 0; i < 2; ++i) {
    status_.setpoint_kpa[i] = approach(status_.setpoint_kpa[i], status_.target_kpa[i], max_step);
  }
  return inner(dt_s, pn);
}

}  // namespace seat_agent
