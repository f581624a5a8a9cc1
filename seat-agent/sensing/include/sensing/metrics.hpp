// Comfort metrics of one pressure map (thesis §3.1, Table 3-1, Eq. 3-23/24/37) plus the indices
// seating engineers read off commercial mats, and a small accumulator for the time spent above
// the physiological pressure thresholds. Definitions: docs/sensing.md "Metrics".
//
//   seat_agent::Metrics m = seat_agent::compute_metrics(spec, config.metrics, map);
//   double brd = m.brd_percent;                  // Eq. 3-37
//   double d = m.zenk.distance;                  // 0 inside the (renormalised) Zenk box
//   seat_agent::MetricsAccumulator acc;
//   acc.add(m);                                  // per frame, in time order
//   double s = acc.seconds_above(mat::Region::kA5, 2);   // A5 above 8.8 kPa
#pragma once

#include <array>
#include <cstddef>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_map.hpp"
#include "sensing/sensing_config.hpp"

namespace seat_agent {

using RegionArray = std::array<double, mat::kRegionCount>;  // indexed by mat::Region (A1..A5)

// A box of ideal load shares k1..k5 (Table 3-1); k values are fractions of the body load.
struct ComfortBox {
  RegionArray lo{}, hi{};
};
// Zenk 2008: 0.05<=k1<=0.12, 0<=k2=k3<0.03, 0.11<=k4<=0.34, 0.24<=k5<=0.38.
ComfortBox zenk_2008_box();
// Mergl 2006: as Zenk but 0.20<=k4<=0.50.
ComfortBox mergl_2006_box();

struct BoxFit {
  // Euclidean distance (share units) from the measured share vector s (sum 1) to the box
  // renormalised to the backrest load, i.e. to the points mu * k, k in the box,
  // mu in [1 / sum(hi), 1 / sum(lo)]. 0 exactly when some k in the box has k / sum(k) = s.
  double distance = 0;
  RegionArray nearest_share{};  // the nearest such point: a share set-point for the controller
  double scale = 0;             // its mu
};
BoxFit fit_box(const RegionArray& share, const ComfortBox& box);

struct Metrics {
  double t_ms = 0;
  bool has_contact = false;  // at least one active element; otherwise all below are 0
  int valid_count = 0;       // sensors not excluded
  int excluded_count = 0;
  int saturated_count = 0;
  int creep_held_count = 0;
  int active_count = 0;        // e_a: valid elements >= active_threshold_kpa
  double contact_area_m2 = 0;  // A_c = e_a A_e (Eq. 3-23, A_e = pitch x pitch, Eq. 3-24)
  double total_force_n = 0;    // sum of force over active elements
  double peak_kpa = 0;
  int peak_sensor_id = 0;
  double mean_kpa = 0;     // over active elements
  double sd_kpa = 0;       // population SD over active elements
  double cv_percent = 0;   // coefficient of variation: sd / mean x 100
  double brd_percent = 0;  // Eq. 3-37: sum (p - mean)^2 / (4 e_a mean^2) x 100
  double ppi_kpa = 0;      // peak pressure index: mean over the peak's window (ppi_radius)
  double dispersion_index_percent = 0;  // pressure in the peak's window / all active x 100
  double cop_x_m = 0, cop_y_m = 0;      // centre of pressure (from the bottom-left sensor)
  RegionArray region_force_n{};   // active force, excluded sensors imputed at the region's mean
  RegionArray region_share{};     // region_force_n / sum (sums to 1 with contact)
  RegionArray region_peak_kpa{};  // largest valid pressure in the region
  std::array<int, mat::kRegionCount> region_valid_count{};
  BoxFit zenk, mergl;
};

Metrics compute_metrics(const mat::MatSpec& spec, const MetricsConfig& config,
                        const PressureMap& map);

// Physiological thresholds (thesis §4.x, shared README): capillary closure, prolonged-sitting
// discomfort, ischemia, blood flow stops, short-term limit.
inline constexpr std::array<double, 5> kPressureThresholdsKpa{4.3, 6.4, 8.8, 16.0, 20.0};

// Seconds each region (and the whole mat) spent with its peak at or above each threshold. A
// frame's state holds until the next frame (sample and hold); gaps longer than max_gap_ms count
// max_gap_ms.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double max_gap_ms = 1000.0) : max_gap_ms_(max_gap_ms) {}
  void add(const Metrics& metrics);
  void reset();
  double seconds_above(mat::Region region, std::size_t threshold_index) const {
    return region_s_[static_cast<std::size_t>(region)][threshold_index];
  }
  double mat_seconds_above(std::size_t threshold_index) const { return mat_s_[threshold_index]; }
  double observed_seconds() const { return observed_s_; }
  std::size_t frames() const { return frames_; }

 private:
  double max_gap_ms_;
  std::array<std::array<double, 5>, mat::kRegionCount> region_s_{};
  std::array<double, 5> mat_s_{};
  double observed_s_ = 0;
  std::size_t frames_ = 0;
  double prev_t_ms_ = 0;
  RegionArray prev_region_peak_{};
  double prev_peak_ = 0;
};

}  // namespace seat_agent
