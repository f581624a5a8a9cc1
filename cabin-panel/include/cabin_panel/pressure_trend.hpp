// The cabin pressure, altitude and climb rate of the last 30 minutes, one sample every
// `sample_period_ms` at most, for the panel's trend chart. Fed by the hub's status and a clock.
//
//   cabin_panel::PressureTrend trend({});
//   if (trend.add(now_ms, status["cabin"])) ...  // true: a new sample was kept
//   trend.to_json();  // [[t_ms, kpa, ft, fpm], ...], oldest first
#pragma once

#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>

namespace cabin_panel {

struct TrendSample {
  std::int64_t t_ms = 0;
  double pressure_kpa = 0;
  double altitude_ft = 0;
  double climb_fpm = 0;
};

struct TrendLimits {
  std::int64_t span_ms = 30 * 60 * 1000;
  std::int64_t sample_period_ms = 5000;  // 360 samples in the span
};

class PressureTrend {
 public:
  explicit PressureTrend(TrendLimits limits) : limits_(limits) {}
  // `cabin` is the hub status's "cabin" object; nothing is kept while its pressure is not valid.
  bool add(std::int64_t now_ms, const nlohmann::json& cabin);
  std::optional<TrendSample> last() const;
  nlohmann::json to_json() const;
  static nlohmann::json to_json(const TrendSample& s);
  std::size_t size() const { return samples_.size(); }

 private:
  TrendLimits limits_;
  std::deque<TrendSample> samples_;
};

}  // namespace cabin_panel
