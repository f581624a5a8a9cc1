#include "sim/seat_source.hpp"

#include <algorithm>
#include <cmath>

namespace sim {

SeatSource::SeatSource(SeatConfig config, std::uint64_t seed) : model_(std::move(config), seed) {}

RawSample SeatSource::sample(std::uint32_t now_ms, const ActuatorState& actuators) {
  if (!started_) {
    started_ = true;
    last_ms_ = now_ms;
  }
  // Unsigned difference: a wrapped millisecond clock still gives the right elapsed time.
  double remaining_s = static_cast<std::uint32_t>(now_ms - last_ms_) / 1000.0;
  last_ms_ = now_ms;
  const int steps = static_cast<int>(std::ceil(remaining_s / kMaxStepS));
  for (int i = 0; i < steps; ++i) {
    const double dt = std::min(kMaxStepS, remaining_s);
    model_.step(dt, actuators);
    remaining_s -= dt;
  }
  return model_.sample();
}

}  // namespace sim
