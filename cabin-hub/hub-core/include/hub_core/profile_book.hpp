// Passenger comfort profiles, the pure part: validating a profile, merging what a seat learned
// during a flight into it at deboarding, and an in-memory book keyed by the pseudonymous
// passenger id. Storage (SQLite) keeps the book across hub restarts; this file never does I/O.
//
// Merge rule at deboarding: a flight counts only if the seat ran in automatic mode with this
// passenger for at least min_auto_s and its learned air-spring pressures are finite and within
// [0, max_air_spring_kpa]; the first such flight sets the learned values, later ones move them
// by learn_weight towards the new values (an exponential average over flights), clamped to range.
//
//   cabin_hub::ProfileBook book;
//   book.upsert(profile);                                  // validated
//   auto merged = book.merge_at_deboarding("p-7f3a", {{2.1, 1.4}, 1800}, now_ms);
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "hub_core/types.hpp"

namespace cabin_hub {

// Ideal load-share model (thesis Table 3-1); ordinals match cabin::IdealModel in the IDL.
enum class IdealModel : std::uint8_t { kZenk = 0, kMergl = 1 };

struct ProfileLimits {
  double max_air_spring_kpa = 6.0;  // gauge; the air-springs' range is 0..6 kPa
  double min_lumbar_preference = -1.0;
  double max_lumbar_preference = 1.0;
  std::uint32_t min_auto_s = 300;  // time in automatic mode a flight needs to count
  double learn_weight = 0.3;       // share of a new flight in the learned values
  std::size_t max_passenger_id = 32;
};

struct PassengerProfile {
  std::string passenger_id;  // pseudonymous, 1..32 characters
  IdealModel ideal_model = IdealModel::kZenk;
  double lumbar_preference = 0.0;  // -1 less support .. +1 more, relative to the model
  bool has_learned = false;
  std::array<double, 2> learned_air_spring_kpa = {0.0, 0.0};  // gauge, [0] lower, [1] upper
  std::uint32_t flights_learned = 0;
  TimeMs updated_ms = 0;
};

struct LearnedSettings {
  std::array<double, 2> air_spring_kpa = {0.0, 0.0};  // gauge, what the controller settled on
  std::uint32_t auto_mode_s = 0;                      // time in automatic mode this flight
};

// Empty when valid, else what is wrong ("learned_air_spring_kpa[1] = 7.2 kPa is above 6").
std::string validate_profile(const PassengerProfile& profile, const ProfileLimits& limits = {});

struct MergeResult {
  PassengerProfile profile;  // the merged profile (unchanged when not merged)
  bool merged = false;
  std::string note;  // why not merged, when not
};
MergeResult merge_learned(const PassengerProfile& profile, const LearnedSettings& learned,
                          TimeMs now_ms, const ProfileLimits& limits = {});

// A passenger's profile as the ground merged it from all their flights (docs/fleet.md
// "Profiles"), brought down for the next flight's manifest.
struct GroundProfile {
  std::string passenger_id;
  std::uint32_t flights = 0;
  bool has_learned = false;
  std::array<double, 2> air_spring_kpa = {0.0, 0.0};  // gauge, [0] lower, [1] upper
  TimeMs last_recorded_ms = 0;                        // the latest flight's deboarding
};

// The profile the hub starts the flight from: its own when the ground learned nothing or the hub
// knows a flight at least as recent (its updated_ms >= the ground's last_recorded_ms; merged
// false, note says why); else the ground's learned values and flight count, keeping the hub's
// ideal model and lumbar preference (the crew's choices), the defaults for a passenger new here,
// updated_ms the ground's last flight. Values outside the limits are not taken (note says which).
MergeResult warm_from_ground(const std::optional<PassengerProfile>& hub,
                             const GroundProfile& ground, const ProfileLimits& limits = {});

class ProfileBook {
 public:
  explicit ProfileBook(ProfileLimits limits = {});
  // Adds or replaces a profile; refused (book unchanged) when it does not validate.
  Outcome upsert(const PassengerProfile& profile);
  std::optional<PassengerProfile> find(std::string_view passenger_id) const;
  // Merges a seat's learned settings into the passenger's profile; unknown passenger -> refused.
  MergeResult merge_at_deboarding(std::string_view passenger_id, const LearnedSettings& learned,
                                  TimeMs now_ms);
  std::size_t size() const { return profiles_.size(); }

 private:
  ProfileLimits limits_;
  std::map<std::string, PassengerProfile, std::less<>> profiles_;
};

}  // namespace cabin_hub
