#include "hub_core/cabin_pressure.hpp"

#include <algorithm>
#include <cmath>

#include "hub_core/isa.hpp"

namespace cabin_hub {
namespace {

constexpr double kMadToSigma = 1.4826;  // sigma of a normal distribution per unit of MAD
constexpr double kMsPerMinute = 60'000.0;

double median_of(std::vector<double> values) {
  const std::size_t n = values.size();
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(values.begin(), mid, values.end());
  if (n % 2 == 1) return *mid;
  const double upper = *mid;
  const double lower = *std::max_element(values.begin(), mid);
  return 0.5 * (lower + upper);
}

}  // namespace

CabinPressureAggregator::CabinPressureAggregator(AggregatorConfig config) : config_(config) {}

bool CabinPressureAggregator::add_reading(std::string_view seat_id, double pressure_kpa,
                                          TimeMs time_ms) {
  if (seat_id.empty() || !std::isfinite(pressure_kpa) || pressure_kpa < config_.valid_min_kpa ||
      pressure_kpa > config_.valid_max_kpa) {
    return false;
  }
  auto it = seats_.find(seat_id);
  if (it == seats_.end()) it = seats_.emplace(std::string(seat_id), SeatTrack{}).first;
  if (time_ms < it->second.time_ms) return false;  // older than what we have
  it->second.pressure_kpa = pressure_kpa;
  it->second.time_ms = time_ms;
  return true;
}

CabinPressureEstimate CabinPressureAggregator::update(TimeMs now_ms) {
  CabinPressureEstimate est;
  std::vector<double> fresh;
  fresh.reserve(seats_.size());
  for (const auto& [id, track] : seats_) {
    if (now_ms - track.time_ms > config_.stale_after_ms) {
      ++est.seats_stale;
    } else {
      fresh.push_back(track.pressure_kpa);
    }
  }
  if (fresh.size() < config_.min_seats) {
    est.seats_used = 0;
    est.seats_rejected = fresh.size();
    return est;
  }
  const double median = median_of(fresh);
  std::vector<double> deviations;
  deviations.reserve(fresh.size());
  for (double p : fresh) deviations.push_back(std::abs(p - median));
  const double mad = median_of(deviations);
  const double limit = std::max(config_.reject_sigmas * kMadToSigma * mad, config_.min_reject_kpa);

  double sum = 0.0;
  for (auto& [id, track] : seats_) {
    if (now_ms - track.time_ms > config_.stale_after_ms) continue;
    const double offset = track.pressure_kpa - median;
    // Drift episodes: open when off by more than the threshold, close below half of it.
    if (std::abs(offset) > config_.drift_threshold_kpa) {
      if (!track.off_since_ms) {
        track.off_since_ms = track.time_ms;
        track.offset_sum_kpa = 0.0;
        track.offset_count = 0;
      }
      track.offset_sum_kpa += offset;
      ++track.offset_count;
      if (!track.reported && now_ms - *track.off_since_ms >= config_.drift_duration_ms) {
        track.reported = true;
        findings_.push_back({id, track.offset_sum_kpa / static_cast<double>(track.offset_count),
                             *track.off_since_ms, now_ms});
      }
    } else if (std::abs(offset) <= 0.5 * config_.drift_threshold_kpa) {
      track.off_since_ms.reset();
      track.reported = false;
    }
    if (std::abs(offset) > limit || track.reported) {
      ++est.seats_rejected;
    } else {
      sum += track.pressure_kpa;
      ++est.seats_used;
    }
  }
  est.median_kpa = median;
  if (est.seats_used < config_.min_seats) return est;
  est.valid = true;
  est.pressure_kpa = sum / static_cast<double>(est.seats_used);
  est.altitude_ft = pressure_altitude_ft(est.pressure_kpa);
  return est;
}

std::vector<DriftFinding> CabinPressureAggregator::take_findings() {
  std::vector<DriftFinding> out;
  out.swap(findings_);
  return out;
}

std::vector<std::string> CabinPressureAggregator::drifting_seats() const {
  std::vector<std::string> out;
  for (const auto& [id, track] : seats_) {
    if (track.reported) out.push_back(id);
  }
  return out;
}

std::string_view to_string(DepressurizationCause cause) {
  switch (cause) {
    case DepressurizationCause::kNone:
      return "none";
    case DepressurizationCause::kLevel:
      return "level";
    case DepressurizationCause::kRate:
      return "rate";
  }
  return "?";
}

DepressurizationDetector::DepressurizationDetector(DepressurizationConfig config)
    : config_(config) {}

std::optional<double> DepressurizationDetector::slope_fpm() const {
  if (window_.size() < 2) return std::nullopt;
  const TimeMs span = window_.back().time_ms - window_.front().time_ms;
  if (static_cast<double>(span) <
      config_.min_window_coverage * static_cast<double>(config_.rate_window_ms)) {
    return std::nullopt;
  }
  // Theil-Sen: the median of the pairwise slopes, so one glitched estimate cannot make a rate.
  std::vector<double> slopes;
  slopes.reserve(window_.size() * (window_.size() - 1) / 2);
  for (std::size_t i = 0; i < window_.size(); ++i) {
    for (std::size_t j = i + 1; j < window_.size(); ++j) {
      const TimeMs dt = window_[j].time_ms - window_[i].time_ms;
      if (dt <= 0) continue;
      slopes.push_back((window_[j].altitude_ft - window_[i].altitude_ft) /
                       (static_cast<double>(dt) / kMsPerMinute));
    }
  }
  if (slopes.empty()) return std::nullopt;
  return median_of(std::move(slopes));
}

const DepressurizationState& DepressurizationDetector::update(double altitude_ft, TimeMs now_ms) {
  if (!std::isfinite(altitude_ft)) return state_;
  state_.altitude_ft = altitude_ft;
  window_.push_back({now_ms, altitude_ft});
  while (!window_.empty() && now_ms - window_.front().time_ms > config_.rate_window_ms) {
    window_.pop_front();
  }
  const std::optional<double> slope = slope_fpm();
  state_.climb_rate_fpm = slope.value_or(0.0);

  if (altitude_ft > config_.level_limit_ft) {
    if (!above_level_since_ms_) above_level_since_ms_ = now_ms;
  } else {
    above_level_since_ms_.reset();
  }
  if (state_.latched) return state_;
  if (above_level_since_ms_ && now_ms - *above_level_since_ms_ >= config_.level_confirm_ms) {
    state_.latched = true;
    state_.cause = DepressurizationCause::kLevel;
    state_.since_ms = now_ms;
  } else if (slope && *slope > config_.rate_limit_fpm) {
    state_.latched = true;
    state_.cause = DepressurizationCause::kRate;
    state_.since_ms = now_ms;
  }
  return state_;
}

Outcome DepressurizationDetector::reset(TimeMs now_ms) {
  if (above_level_since_ms_) {
    return Outcome::failure("cabin altitude " + std::to_string(std::lround(state_.altitude_ft)) +
                            " ft is still above the limit");
  }
  state_.latched = false;
  state_.cause = DepressurizationCause::kNone;
  state_.since_ms = now_ms;
  window_.clear();  // a rate latched on old samples must not re-trigger at once
  return Outcome::success();
}

}  // namespace cabin_hub
