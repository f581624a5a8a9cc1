// How long the ground keeps a passenger's profile that no flight uses (docs/fleet.md
// "Retention"), pure: a passenger whose latest flight (the deboarding time of their latest
// contribution) is older than the retention period is forgotten, as `fleet-ctl forget` would.
//
//   fleet::RetentionRule rule(*storage::parse_age_ms("730d"));        // two years
//   auto expired = rule.expired_passengers(uses, now_ms);   // {"p-old"}: fleet::forget_passenger
//   each
//
// Exactly the period old is not older than it. A latest flight in the future (a clock ahead on
// some aircraft) is not expired.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fleet/items.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct ProfileUse {
  std::string passenger_id{};
  TimeMs last_flight_ms = 0;  // the latest contribution's recorded_ms
};

class RetentionRule {
 public:
  // kInvalidArgument for a period that is not positive.
  static Result<RetentionRule> make(std::int64_t retention_ms);

  bool expired(TimeMs last_flight_ms, TimeMs now_ms) const {
    return now_ms - last_flight_ms > retention_ms_;
  }
  // The passengers whose profile has expired, sorted, each once.
  std::vector<std::string> expired_passengers(const std::vector<ProfileUse>& uses,
                                              TimeMs now_ms) const;

  std::int64_t retention_ms() const { return retention_ms_; }

 private:
  explicit RetentionRule(std::int64_t retention_ms) : retention_ms_(retention_ms) {}
  std::int64_t retention_ms_;
};

}  // namespace fleet
