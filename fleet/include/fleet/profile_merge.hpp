// A passenger's profile as a pure function of the set of their flights' contributions: the
// air-spring pressures each flight's seat settled on, weighted by how long it ran in automatic
// mode (a setting the passenger lived with for 9 hours says more than one from a 40-minute hop),
// and the totals. Contributions may arrive in any order and any number of times: the result is
// the same bit for bit (docs/fleet.md "Profiles").
//
//   fleet::ProfileMerge merge("p-7f3a");
//   for (const auto& c : contributions) merge.add(c);
//   fleet::MergedProfile profile = merge.result();
//   if (profile.has_learned) send(profile.air_spring_kpa);
//
// Set semantics: one contribution per flight. The store never holds two for a flight (the
// second with other content is a conflict, fleet/ingest_plan.hpp); given two here anyway, the
// smaller by content is kept, whichever came first.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

#include "fleet/items.hpp"

namespace fleet {

struct MergedProfile {
  std::string passenger_id{};
  std::size_t flights = 0;           // distinct flights counted
  std::int64_t time_in_auto_ms = 0;  // over those flights
  bool has_learned = false;          // some flight ran in auto: air_spring_kpa means something
  std::array<double, 2> air_spring_kpa{};  // lower, upper: the mean weighted by time in auto
  TimeMs last_recorded_ms = 0;             // the latest flight's deboarding
  std::string last_seat_id{};              // and its seat
  std::size_t ignored = 0;                 // contributions of another passenger, or malformed
  friend bool operator==(const MergedProfile&, const MergedProfile&) = default;
};

class ProfileMerge {
 public:
  explicit ProfileMerge(std::string passenger_id) : passenger_id_(std::move(passenger_id)) {}

  void add(const ProfileContribution& contribution);
  MergedProfile result() const;

 private:
  std::string passenger_id_;
  std::map<std::string, ProfileContribution, std::less<>> by_flight_;
  std::size_t ignored_ = 0;
};

}  // namespace fleet
