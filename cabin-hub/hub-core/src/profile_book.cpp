#include "hub_core/profile_book.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cabin_hub {
namespace {

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

std::string describe(std::string_view field, double value, std::string_view unit,
                     std::string_view what) {
  std::ostringstream out;
  out << field << " = " << value << unit << ' ' << what;
  return out.str();
}

}  // namespace

std::string validate_profile(const PassengerProfile& profile, const ProfileLimits& limits) {
  if (profile.passenger_id.empty()) return "passenger_id is empty";
  if (profile.passenger_id.size() > limits.max_passenger_id) {
    return "passenger_id is longer than " + std::to_string(limits.max_passenger_id) + " characters";
  }
  if (profile.ideal_model != IdealModel::kZenk && profile.ideal_model != IdealModel::kMergl) {
    return "ideal_model is neither zenk nor mergl";
  }
  if (!in_range(profile.lumbar_preference, limits.min_lumbar_preference,
                limits.max_lumbar_preference)) {
    return describe("lumbar_preference", profile.lumbar_preference, "",
                    "is outside [-1, 1] or not a number");
  }
  for (std::size_t i = 0; i < profile.learned_air_spring_kpa.size(); ++i) {
    const double v = profile.learned_air_spring_kpa[i];
    if (!in_range(v, 0.0, limits.max_air_spring_kpa)) {
      return describe(
          "learned_air_spring_kpa[" + std::to_string(i) + "]", v, " kPa",
          "is outside [0, " + std::to_string(limits.max_air_spring_kpa) + "] kPa or not a number");
    }
  }
  return {};
}

MergeResult warm_from_ground(const std::optional<PassengerProfile>& hub,
                             const GroundProfile& ground, const ProfileLimits& limits) {
  PassengerProfile base;
  base.passenger_id = ground.passenger_id;
  if (hub) base = *hub;
  MergeResult result{base, false, {}};
  if (!ground.has_learned) {
    result.note = "the ground has learned nothing for this passenger";
    return result;
  }
  if (hub && hub->updated_ms >= ground.last_recorded_ms) {
    result.note = "the hub knows a flight at least as recent";
    return result;
  }
  PassengerProfile warm = base;
  warm.has_learned = true;
  warm.learned_air_spring_kpa = ground.air_spring_kpa;
  warm.flights_learned = ground.flights;
  warm.updated_ms = ground.last_recorded_ms;
  if (std::string why = validate_profile(warm, limits); !why.empty()) {
    result.note = why;
    return result;
  }
  return {warm, true, {}};
}

MergeResult merge_learned(const PassengerProfile& profile, const LearnedSettings& learned,
                          TimeMs now_ms, const ProfileLimits& limits) {
  MergeResult result{profile, false, {}};
  if (learned.auto_mode_s < limits.min_auto_s) {
    result.note = "only " + std::to_string(learned.auto_mode_s) + " s in automatic mode (needs " +
                  std::to_string(limits.min_auto_s) + " s)";
    return result;
  }
  for (std::size_t i = 0; i < learned.air_spring_kpa.size(); ++i) {
    const double v = learned.air_spring_kpa[i];
    if (!in_range(v, 0.0, limits.max_air_spring_kpa)) {
      result.note = describe("learned air_spring_kpa[" + std::to_string(i) + "]", v, " kPa",
                             "is out of range or not a number");
      return result;
    }
  }
  PassengerProfile& p = result.profile;
  for (std::size_t i = 0; i < learned.air_spring_kpa.size(); ++i) {
    const double target = learned.air_spring_kpa[i];
    const double merged = p.has_learned
                              ? (1.0 - limits.learn_weight) * p.learned_air_spring_kpa[i] +
                                    limits.learn_weight * target
                              : target;
    p.learned_air_spring_kpa[i] = std::clamp(merged, 0.0, limits.max_air_spring_kpa);
  }
  p.has_learned = true;
  ++p.flights_learned;
  p.updated_ms = now_ms;
  result.merged = true;
  return result;
}

ProfileBook::ProfileBook(ProfileLimits limits) : limits_(limits) {}

Outcome ProfileBook::upsert(const PassengerProfile& profile) {
  if (std::string why = validate_profile(profile, limits_); !why.empty()) {
    return Outcome::failure("profile '" + profile.passenger_id + "': " + why);
  }
  profiles_.insert_or_assign(profile.passenger_id, profile);
  return Outcome::success();
}

std::optional<PassengerProfile> ProfileBook::find(std::string_view passenger_id) const {
  const auto it = profiles_.find(passenger_id);
  if (it == profiles_.end()) return std::nullopt;
  return it->second;
}

MergeResult ProfileBook::merge_at_deboarding(std::string_view passenger_id,
                                             const LearnedSettings& learned, TimeMs now_ms) {
  const auto it = profiles_.find(passenger_id);
  if (it == profiles_.end()) {
    MergeResult r;
    r.profile.passenger_id = std::string(passenger_id);
    r.note = "no profile for passenger '" + std::string(passenger_id) + "'";
    return r;
  }
  MergeResult r = merge_learned(it->second, learned, now_ms, limits_);
  if (r.merged) it->second = r.profile;
  return r;
}

}  // namespace cabin_hub
