#include "fleet/profile_merge.hpp"

#include <cmath>
#include <tuple>

namespace fleet {

namespace {

auto content_tuple(const ProfileContribution& c) {
  return std::tie(c.recorded_ms, c.seat_id, c.air_spring_kpa, c.time_in_auto_ms);
}

bool well_formed(const ProfileContribution& c) {
  return c.time_in_auto_ms >= 0 && std::isfinite(c.air_spring_kpa[0]) &&
         std::isfinite(c.air_spring_kpa[1]);
}

}  // namespace

void ProfileMerge::add(const ProfileContribution& contribution) {
  // A different passenger's is counted as ignored every time it is added: the caller mixed
  // sets, and the count shows it (it does not enter the merge, so order cannot matter).
  if (contribution.passenger_id != passenger_id_ || !well_formed(contribution)) {
    ++ignored_;
    return;
  }
  auto [it, inserted] = by_flight_.try_emplace(contribution.flight_id, contribution);
  if (!inserted && content_tuple(contribution) < content_tuple(it->second)) {
    it->second = contribution;
  }
}

MergedProfile ProfileMerge::result() const {
  MergedProfile out;
  out.passenger_id = passenger_id_;
  out.ignored = ignored_;
  // The sums run in flight order (the map's), never in arrival order: floating-point addition
  // is not associative, and the result must not depend on which flight came first.
  std::array<double, 2> weighted{};
  for (const auto& [flight, c] : by_flight_) {
    (void)flight;
    ++out.flights;
    out.time_in_auto_ms += c.time_in_auto_ms;
    const auto weight = static_cast<double>(c.time_in_auto_ms);
    weighted[0] += weight * c.air_spring_kpa[0];
    weighted[1] += weight * c.air_spring_kpa[1];
    // Latest deboarding; among equal times the greatest flight id (the last in map order).
    if (out.flights == 1 || c.recorded_ms >= out.last_recorded_ms) {
      out.last_recorded_ms = c.recorded_ms;
      out.last_seat_id = c.seat_id;
    }
  }
  if (out.time_in_auto_ms > 0) {
    out.has_learned = true;
    const auto total = static_cast<double>(out.time_in_auto_ms);
    out.air_spring_kpa = {weighted[0] / total, weighted[1] / total};
  }
  return out;
}

}  // namespace fleet
