// The cabin's pressure from every seat's own MPXHZ6130A reading, robust to a failed or drifting
// sensor, and the depressurization detector fed by it. Pure: readings and the time come in as
// values.
//
// Estimate: of the fresh readings (newer than stale_after_ms), take the median m and the median
// absolute deviation MAD; a reading farther than max(reject_sigmas * 1.4826 * MAD,
// min_reject_kpa) from m is an outlier and is left out; the estimate is the mean of the rest
// (averaging what the median kept lowers the noise by sqrt(n)). Seats with a drift finding open
// are left out too. With fewer than min_seats usable readings the estimate is invalid.
//
// Drift: a seat whose reading stays more than drift_threshold_kpa away from the median for
// drift_duration_ms is reported once as a DriftFinding (a maintenance finding); the episode ends
// when the reading comes back within half the threshold, and only then can a new finding follow.
//
//   cabin_hub::CabinPressureAggregator agg;
//   agg.add_reading("12C", 77.91, now_ms);              // false: dropped (NaN, out of range)
//   cabin_hub::CabinPressureEstimate est = agg.update(now_ms);
//   for (const auto& f : agg.take_findings()) store(f);
//   cabin_hub::DepressurizationDetector dep;
//   if (est.valid) dep.update(est.altitude_ft, now_ms);
//   if (dep.state().latched) broadcast();
#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hub_core/types.hpp"

namespace cabin_hub {

struct AggregatorConfig {
  TimeMs stale_after_ms = 3000;       // a reading older than this is ignored
  double reject_sigmas = 3.5;         // outlier beyond this many robust sigmas (1.4826 MAD)
  double min_reject_kpa = 0.3;        // never reject closer than this to the median
  double drift_threshold_kpa = 1.0;   // |reading - median| beyond this is "off"
  TimeMs drift_duration_ms = 30'000;  // off for this long -> one finding
  double valid_min_kpa = 15.0;        // MPXHZ6130A range: 15..130 kPa absolute
  double valid_max_kpa = 130.0;
  std::size_t min_seats = 3;  // fewer usable readings -> no estimate
};

struct CabinPressureEstimate {
  bool valid = false;
  double pressure_kpa = 0.0;  // absolute; meaningful only when valid
  double altitude_ft = 0.0;   // ISA pressure altitude of pressure_kpa
  double median_kpa = 0.0;
  std::size_t seats_used = 0;      // readings averaged
  std::size_t seats_rejected = 0;  // fresh readings left out as outliers or drifting
  std::size_t seats_stale = 0;     // known seats with no fresh reading
};

struct DriftFinding {
  std::string seat_id;
  double offset_kpa = 0.0;  // mean of (reading - median) over the episode
  TimeMs since_ms = 0;      // first reading of the episode that was off
  TimeMs reported_ms = 0;
};

class CabinPressureAggregator {
 public:
  explicit CabinPressureAggregator(AggregatorConfig config = {});

  // Keeps the seat's latest reading. Returns false, and keeps nothing, for an empty seat id, a
  // non-finite pressure or one outside [valid_min_kpa, valid_max_kpa].
  bool add_reading(std::string_view seat_id, double pressure_kpa, TimeMs time_ms);
  // The estimate at now_ms; also advances drift tracking (call it at a steady rate, e.g. 1 Hz).
  CabinPressureEstimate update(TimeMs now_ms);
  // Findings raised since the last call, each once per drift episode.
  std::vector<DriftFinding> take_findings();
  // Seats with an open drift episode that has been reported.
  std::vector<std::string> drifting_seats() const;
  const AggregatorConfig& config() const { return config_; }

 private:
  struct SeatTrack {
    double pressure_kpa = 0.0;
    TimeMs time_ms = 0;
    std::optional<TimeMs> off_since_ms;
    double offset_sum_kpa = 0.0;
    std::size_t offset_count = 0;
    bool reported = false;
  };
  AggregatorConfig config_;
  std::map<std::string, SeatTrack, std::less<>> seats_;
  std::vector<DriftFinding> findings_;
};

struct DepressurizationConfig {
  double level_limit_ft = 10'000.0;  // cabin altitude above this is a depressurization
  TimeMs level_confirm_ms = 2000;    // ... held this long (one noisy estimate is not enough)
  double rate_limit_fpm = 2000.0;    // cabin climb faster than this [ft/min] ...
  TimeMs rate_window_ms = 10'000;    // ... as the Theil-Sen slope over this window (feed ~1 Hz)
  double min_window_coverage = 0.8;  // the samples must span this share of the window
};

enum class DepressurizationCause : std::uint8_t { kNone = 0, kLevel = 1, kRate = 2 };
std::string_view to_string(DepressurizationCause cause);

struct DepressurizationState {
  bool latched = false;
  DepressurizationCause cause = DepressurizationCause::kNone;
  TimeMs since_ms = 0;          // when it latched
  double climb_rate_fpm = 0.0;  // latest slope over the window (0 until the window is covered)
  double altitude_ft = 0.0;     // latest altitude fed in
};

// Level and rate detection on the aggregated cabin altitude, latched until reset().
class DepressurizationDetector {
 public:
  explicit DepressurizationDetector(DepressurizationConfig config = {});
  const DepressurizationState& update(double altitude_ft, TimeMs now_ms);
  const DepressurizationState& state() const { return state_; }
  // Crew/maintenance reset; refused while the level condition still holds.
  Outcome reset(TimeMs now_ms);

 private:
  struct Sample {
    TimeMs time_ms;
    double altitude_ft;
  };
  std::optional<double> slope_fpm() const;
  DepressurizationConfig config_;
  DepressurizationState state_;
  std::deque<Sample> window_;
  std::optional<TimeMs> above_level_since_ms_;
};

}  // namespace cabin_hub
