#include "sensing/pressure_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "firmware_bridge/electrical.hpp"
#include "sensing/pchip.hpp"

namespace seat_agent {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sensor i's normalized force from the conductance the creep gate let through: its curve (clamped
// at the curve's valid end, which flags saturation), the hysteresis correction, then its gains.
// Internal linkage and one caller, so the per-sensor loop keeps it inline.
double sensor_force_n(const CalibrationSet& calibration, std::size_t i,
                      std::span<const double> slopes, const HysteresisConfig& hysteresis,
                      double conductance_us, std::uint8_t& flags) {
  const CurveCalibration& curve =
      calibration.curves[static_cast<std::size_t>(calibration.curve_of_sensor[i])];
  double g_used = conductance_us;
  if (conductance_us > curve.valid_max_conductance_us) {
    g_used = curve.valid_max_conductance_us;
    flags |= kFlagSaturated;
  }
  double raw_force_n = std::max(0.0, curve.force_n(g_used));
  if (hysteresis.enabled) {
    const double v = divider_volts_from_conductance_us(conductance_us);
    const auto& b = hysteresis.b_n;
    raw_force_n =
        std::max(0.0, raw_force_n + b[0] + v * (b[1] + v * (b[2] + v * (b[3] + v * b[4]))));
  }
  const std::size_t r = calibration.load_point_count();
  return normalized_force_n(calibration.load_points_n,
                            std::span<const double>(calibration.gains.data() + i * r, r), slopes,
                            raw_force_n);
}

}  // namespace

double divider_volts_from_conductance_us(double conductance_us) {
  if (!(conductance_us > 0.0)) return 0.0;
  if (std::isinf(conductance_us)) return firmware_bridge::kAdcReferenceVolts;
  const double rm_g = firmware_bridge::kDividerResistanceOhm * conductance_us * 1e-6;
  return firmware_bridge::kAdcReferenceVolts * rm_g / (rm_g + 1.0);
}

double divider_volts_from_adc(std::uint16_t adc) {
  return adc * firmware_bridge::kAdcReferenceVolts / firmware_bridge::kAdcFullScale;
}

PressurePipeline::PressurePipeline(mat::MatSpec spec, SensingConfig config)
    : PressurePipeline(spec, CalibrationSet::from_mat(spec), config) {}

PressurePipeline::PressurePipeline(mat::MatSpec spec, CalibrationSet calibration,
                                   SensingConfig config)
    : spec_(std::move(spec)), calibration_(std::move(calibration)), config_(config) {
  spec_.validate("pipeline mat '" + spec_.name + "'");
  calibration_.validate("calibration '" + calibration_.id + "'", &spec_);
  config_.validate("sensing config");
  n_ = spec_.sensor_count();
  r_ = calibration_.load_point_count();
  slopes_.assign(n_ * r_, 0.0);
  for (std::size_t i = 0; i < n_; ++i) {
    pchip_slopes(calibration_.load_points_n,
                 std::span<const double>(calibration_.gains.data() + i * r_, r_),
                 std::span<double>(slopes_.data() + i * r_, r_));
  }
  neighbours_.assign(n_, {});
  neighbour_count_.assign(n_, 0);
  for (std::size_t i = 0; i < n_; ++i) {
    const mat::SensorSpec& s = spec_.sensors[i];
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (dr == 0 && dc == 0) continue;
        const int id = spec_.sensor_id_at(s.row + dr, s.col + dc);
        if (id != 0) neighbours_[i][static_cast<std::size_t>(neighbour_count_[i]++)] = id - 1;
      }
    }
  }
  map_ = make_pressure_map(spec_);
  conductance_us_.assign(n_, 0.0);
  volts_.assign(n_, 0.0);
  raw_.assign(n_, 0.0);
  input_bad_.assign(n_, 0);
  ring_t_ms_.assign(kRingCapacity, 0.0);
  ring_v_.assign(kRingCapacity * n_, 0.0);
  reset();
}

void PressurePipeline::reset() {
  state_.assign(n_, SensorState{});
  ring_head_ = ring_size_ = 0;
  have_last_ = false;
  std::fill(map_.flags.begin(), map_.flags.end(), std::uint8_t{0});
}

const PressureMap& PressurePipeline::process(const firmware_bridge::BoardFrame& frame,
                                             double t_ms) {
  if (frame.fsr_adc) return process_adc(*frame.fsr_adc, t_ms);
  return process_conductance(frame.conductance_us, t_ms);
}

const PressureMap& PressurePipeline::process_conductance(std::span<const float> conductance_us,
                                                         double t_ms) {
  if (conductance_us.size() < n_) {
    map_.t_ms = t_ms;
    map_.status = FrameStatus::kSizeMismatch;
    std::fill(map_.flags.begin(), map_.flags.end(), std::uint8_t{kFlagNoReading});
    std::fill(map_.pressure_kpa.begin(), map_.pressure_kpa.end(), kNaN);
    std::fill(map_.force_n.begin(), map_.force_n.end(), kNaN);
    map_.excluded_count = static_cast<int>(n_);
    return map_;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const double g = conductance_us[i];
    input_bad_[i] = !(g >= 0.0);  // NaN or negative
    conductance_us_[i] = input_bad_[i] ? 0.0 : g;
    volts_[i] = divider_volts_from_conductance_us(conductance_us_[i]);
    raw_[i] = g;
  }
  return run(t_ms);
}

const PressureMap& PressurePipeline::process_adc(std::span<const std::uint16_t> fsr_adc,
                                                 double t_ms) {
  if (fsr_adc.size() < n_) {
    std::array<float, 0> none{};
    return process_conductance(none, t_ms);
  }
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint16_t adc = std::min(fsr_adc[i], firmware_bridge::kAdcFullScale);
    input_bad_[i] = 0;
    conductance_us_[i] = firmware_bridge::conductance_us_from_adc(adc);
    volts_[i] = divider_volts_from_adc(adc);
    raw_[i] = adc;
  }
  return run(t_ms);
}

void PressurePipeline::update_faults(std::size_t i, double t_ms, bool have_prev) {
  const FaultConfig& fc = config_.faults;
  SensorState& st = state_[i];
  std::uint8_t& flags = map_.flags[i];
  const double g = conductance_us_[i];
  if (input_bad_[i]) flags |= kFlagNoReading;
  if (std::isinf(g) || g >= fc.shorted_conductance_us) flags |= kFlagShorted;

  // Dead: open while loaded neighbours say it should read something.
  const bool was_dead = (st.dead_since_ms >= 0) && (t_ms - st.dead_since_ms >= fc.dead_min_ms);
  if (!input_bad_[i] && g <= fc.open_conductance_us) {
    int loaded = 0;
    for (int k = 0; k < neighbour_count_[i]; ++k) {
      const double gn = conductance_us_[static_cast<std::size_t>(neighbours_[i][k])];
      loaded += std::isfinite(gn) && gn >= fc.loaded_conductance_us;
    }
    if (loaded >= fc.dead_min_loaded_neighbours) {
      if (st.dead_since_ms < 0) st.dead_since_ms = t_ms;
    } else if (!was_dead) {
      st.dead_since_ms = -1;  // unloaded neighbours: no evidence either way
    }
    if (st.dead_since_ms >= 0 && t_ms - st.dead_since_ms >= fc.dead_min_ms) flags |= kFlagDead;
  } else {
    st.dead_since_ms = -1;
  }

  // Stuck: the same non-zero raw reading frame after frame while the neighbours move.
  if (have_prev && raw_[i] == st.raw_bits_prev && g > fc.open_conductance_us && std::isfinite(g)) {
    ++st.same_frames;
    double largest = 0;
    for (int k = 0; k < neighbour_count_[i]; ++k) {
      const auto j = static_cast<std::size_t>(neighbours_[i][k]);
      largest = std::max(largest, std::abs(volts_[j] - state_[j].prev_volts));
    }
    st.neighbour_activity_v += largest;
  } else {
    st.same_frames = 0;
    st.neighbour_activity_v = 0;
  }
  if (st.same_frames + 1 >= fc.stuck_min_frames &&
      st.neighbour_activity_v >= fc.stuck_min_neighbour_activity_v) {
    flags |= kFlagStuck;
  }
}

const PressureMap& PressurePipeline::run(double t_ms) {
  const CreepGateConfig& cg = config_.creep;
  const bool have_prev = begin_frame(t_ms);
  const std::size_t ref = creep_reference(t_ms);
  const double ref_dt_s = ref < kRingCapacity ? (t_ms - ring_t_ms_[ref]) * 1e-3 : 0.0;

  const double area_m2 = spec_.active_area_m2;
  int excluded = 0, saturated = 0, held = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    map_.flags[i] = 0;
    update_faults(i, t_ms, have_prev);
    std::uint8_t& flags = map_.flags[i];
    SensorState& st = state_[i];
    if (flags & kExcludedFlags) {
      ++excluded;
      map_.force_n[i] = kNaN;
      map_.pressure_kpa[i] = kNaN;
      continue;
    }
    // Eq. 3-40/3-41: keep the previous value when |dV/dt| < threshold.
    bool accept = true;
    if (ref < kRingCapacity && ref_dt_s > 0) {
      const double rate = std::abs(volts_[i] - ring_v_[ref * n_ + i]) / ref_dt_s;
      accept = rate >= cg.threshold_v_per_s;
    }
    if (!accept && have_prev && cg.max_held_drift_fraction > 0) {
      const double held_v = divider_volts_from_conductance_us(st.accepted_conductance_us);
      accept = std::abs(volts_[i] - held_v) >
               cg.max_held_drift_fraction *
                   std::max(held_v, cg.held_drift_floor_v / cg.max_held_drift_fraction);
    }
    if (accept || !have_prev) {
      st.accepted_conductance_us = conductance_us_[i];
    } else {
      flags |= kFlagCreepHeld;
      ++held;
    }
    const double force_n =
        sensor_force_n(calibration_, i, std::span<const double>(slopes_.data() + i * r_, r_),
                       config_.hysteresis, st.accepted_conductance_us, flags);
    const double pressure_kpa = force_n / area_m2 * 1e-3;  // Eq. 3-12
    if (pressure_kpa > config_.saturation.saturation_pressure_kpa) flags |= kFlagSaturated;
    saturated += (flags & kFlagSaturated) != 0;
    map_.force_n[i] = force_n;
    map_.pressure_kpa[i] = pressure_kpa;
  }
  map_.excluded_count = excluded;
  map_.saturated_count = saturated;
  map_.creep_held_count = held;
  end_frame(t_ms);
  return map_;
}

bool PressurePipeline::begin_frame(double t_ms) {
  const CreepGateConfig& cg = config_.creep;
  map_.t_ms = t_ms;
  map_.status = FrameStatus::kOk;
  bool have_prev = have_last_;
  if (have_last_ && (!(t_ms > last_t_ms_) || t_ms - last_t_ms_ > cg.max_gap_ms)) {
    map_.status = FrameStatus::kTimeReset;
    ring_head_ = ring_size_ = 0;
    for (SensorState& st : state_) {
      if (st.dead_since_ms >= 0 && !(t_ms - st.dead_since_ms >= config_.faults.dead_min_ms)) {
        st.dead_since_ms = -1;
      }
    }
    have_prev = false;
  }
  return have_prev;
}

std::size_t PressurePipeline::creep_reference(double t_ms) const {
  const CreepGateConfig& cg = config_.creep;
  // The newest sample at least window_ms old, else the oldest.
  std::size_t ref = kRingCapacity;  // none
  if (cg.enabled && ring_size_ > 0) {
    for (std::size_t back = 1; back <= ring_size_; ++back) {
      const std::size_t k = (ring_head_ + kRingCapacity - back) % kRingCapacity;
      ref = k;
      if (t_ms - ring_t_ms_[k] >= cg.window_ms) break;
    }
  }
  return ref;
}

void PressurePipeline::end_frame(double t_ms) {
  for (std::size_t i = 0; i < n_; ++i) {
    state_[i].prev_volts = volts_[i];
    state_[i].raw_bits_prev = raw_[i];
  }
  if (config_.creep.enabled) {
    ring_t_ms_[ring_head_] = t_ms;
    std::copy(volts_.begin(), volts_.end(),
              ring_v_.begin() + static_cast<std::ptrdiff_t>(ring_head_ * n_));
    ring_head_ = (ring_head_ + 1) % kRingCapacity;
    ring_size_ = std::min(ring_size_ + 1, kRingCapacity);
  }
  last_t_ms_ = t_ms;
  have_last_ = true;
}

}  // namespace seat_agent
