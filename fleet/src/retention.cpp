#include "fleet/retention.hpp"

#include <algorithm>
#include <map>

namespace fleet {

Result<RetentionRule> RetentionRule::make(std::int64_t retention_ms) {
  if (retention_ms <= 0) {
    return Error{ErrorCode::kInvalidArgument, "retention: the period must be positive, got " +
                                                  std::to_string(retention_ms) + " ms"};
  }
  return RetentionRule(retention_ms);
}

std::vector<std::string> RetentionRule::expired_passengers(const std::vector<ProfileUse>& uses,
                                                           TimeMs now_ms) const {
  // A passenger listed twice counts by their latest flight.
  std::map<std::string, TimeMs> latest;
  for (const ProfileUse& u : uses) {
    auto [it, inserted] = latest.emplace(u.passenger_id, u.last_flight_ms);
    if (!inserted) it->second = std::max(it->second, u.last_flight_ms);
  }
  std::vector<std::string> out;
  for (const auto& [passenger, last_ms] : latest) {
    if (expired(last_ms, now_ms)) out.push_back(passenger);
  }
  return out;
}

}  // namespace fleet
