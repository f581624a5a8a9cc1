#include "run_support.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cabin_sim/stats.hpp"

namespace cabin_sim::detail {

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Clock::duration ms_duration(double ms) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(ms));
}

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

Clock::duration s_duration(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

double round1(double v) { return std::round(v * 10.0) / 10.0; }
double round2(double v) { return std::round(v * 100.0) / 100.0; }

ojson summary_json(const std::vector<double>& values) {
  const std::optional<Summary> s = summarize(values);
  if (!s) return nullptr;
  return {{"count", s->count},     {"p50", round2(s->p50)}, {"p99", round2(s->p99)},
          {"max", round2(s->max)}, {"min", round2(s->min)}, {"mean", round2(s->mean)}};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

}  // namespace cabin_sim::detail
