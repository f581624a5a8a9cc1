#include "cabin_panel/pressure_trend.hpp"

namespace cabin_panel {

bool PressureTrend::add(std::int64_t now_ms, const nlohmann::json& cabin) {
  while (!samples_.empty() && now_ms - samples_.front().t_ms > limits_.span_ms) {
    samples_.pop_front();
  }
  if (!cabin.is_object() || !cabin.value("pressure_valid", false)) return false;
  if (!samples_.empty() && now_ms - samples_.back().t_ms < limits_.sample_period_ms) return false;
  const auto number = [&](const char* key) {
    const auto it = cabin.find(key);
    return it != cabin.end() && it->is_number() ? it->get<double>() : 0.0;
  };
  samples_.push_back({now_ms, number("pressure_kpa"), number("altitude_ft"), number("climb_fpm")});
  return true;
}

std::optional<TrendSample> PressureTrend::last() const {
  if (samples_.empty()) return std::nullopt;
  return samples_.back();
}

nlohmann::json PressureTrend::to_json(const TrendSample& s) {
  return nlohmann::json::array({s.t_ms, s.pressure_kpa, s.altitude_ft, s.climb_fpm});
}

nlohmann::json PressureTrend::to_json() const {
  nlohmann::json out = nlohmann::json::array();
  for (const TrendSample& s : samples_) out.push_back(to_json(s));
  return out;
}

}  // namespace cabin_panel
