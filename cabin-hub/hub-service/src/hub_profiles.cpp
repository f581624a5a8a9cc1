// Passenger profiles: assigning a passenger to a seat (the profile sent with the command),
// clearing it, resending it to a restarted seat, and learning from each seat at deboarding.
// Profiles are cached (profiles_) and written through the queue.
#include <algorithm>
#include <cmath>
#include <utility>
#include <variant>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::failure;

// A seat may take this long to report a passenger it was just sent before it is sent again.
constexpr TimeMs kProfileResendAfterMs = 5000;

// storage keeps a profile's learned part as JSON: {"air_spring_kpa": [lower, upper],
// "flights": n}, or {} before the first counted flight.
PassengerProfile to_core(const storage::Profile& p) {
  PassengerProfile out;
  out.passenger_id = p.passenger_id;
  out.ideal_model = static_cast<IdealModel>(p.ideal_model);
  out.lumbar_preference = p.lumbar_preference;
  out.updated_ms = p.updated_ms;
  const json learned = json::parse(p.learned_settings_json, nullptr, false);
  if (learned.is_object() && learned.contains("air_spring_kpa")) {
    const json& kpa = learned["air_spring_kpa"];
    if (kpa.is_array() && kpa.size() == 2 && kpa[0].is_number() && kpa[1].is_number()) {
      out.has_learned = true;
      out.learned_air_spring_kpa = {kpa[0].get<double>(), kpa[1].get<double>()};
      out.flights_learned = learned.value("flights", 1U);
    }
  }
  return out;
}

storage::Profile to_store(const PassengerProfile& p) {
  storage::Profile out;
  out.passenger_id = p.passenger_id;
  out.ideal_model = static_cast<storage::IdealModel>(p.ideal_model);
  out.lumbar_preference = p.lumbar_preference;
  out.updated_ms = p.updated_ms;
  json learned = json::object();
  if (p.has_learned) {
    learned["air_spring_kpa"] = {p.learned_air_spring_kpa[0], p.learned_air_spring_kpa[1]};
    learned["flights"] = p.flights_learned;
  }
  out.learned_settings_json = learned.dump();
  return out;
}

cabin::PassengerProfile to_idl(const PassengerProfile& p) {
  cabin::PassengerProfile out;
  out.passenger_id(p.passenger_id);
  out.ideal_model(static_cast<cabin::IdealModel>(p.ideal_model));
  out.lumbar_preference(static_cast<float>(p.lumbar_preference));
  out.has_learned(p.has_learned);
  out.learned_air_spring_kpa({static_cast<float>(p.learned_air_spring_kpa[0]),
                              static_cast<float>(p.learned_air_spring_kpa[1])});
  out.flights_learned(p.flights_learned);
  out.updated_ms(p.updated_ms);
  return out;
}

json profile_json(const PassengerProfile& p) {
  return {{"passenger", p.passenger_id},
          {"ideal_model", p.ideal_model == IdealModel::kMergl ? "mergl" : "zenk"},
          {"lumbar_preference", p.lumbar_preference},
          {"has_learned", p.has_learned},
          {"learned_air_spring_kpa", p.learned_air_spring_kpa},
          {"flights_learned", p.flights_learned},
          {"updated_ms", p.updated_ms}};
}

storage::Profile new_profile(const std::string& passenger_id, TimeMs now_ms) {
  return storage::Profile{passenger_id, storage::IdealModel::kZenk, 0.0, "{}", now_ms};
}

// The checks of an assignment's values, in the order the crew reads them; `model` is the ideal
// model parsed.
std::optional<Reply> check_assignment(std::string_view passenger_id,
                                      const std::optional<std::string>& ideal_model,
                                      std::optional<double> lumbar,
                                      std::optional<storage::IdealModel>& model) {
  if (!proto::is_valid_token(passenger_id) || passenger_id.size() > cabin::PASSENGER_ID_MAX) {
    return failure(RequestError::kBadRequest,
                   "passenger id '" + std::string(passenger_id) + "' must be 1.." +
                       std::to_string(cabin::PASSENGER_ID_MAX) +
                       " printable characters without spaces (a pseudonym, never a name)");
  }
  if (ideal_model) {
    auto parsed = storage::parse_ideal_model(*ideal_model);
    if (!parsed.ok()) {
      return failure(RequestError::kBadRequest,
                     "ideal model '" + *ideal_model + "' is not zenk or mergl");
    }
    model = *parsed;
  }
  if (lumbar && !(std::isfinite(*lumbar) && *lumbar >= -1.0 && *lumbar <= 1.0)) {
    return failure(RequestError::kBadRequest, "lumbar preference must be in [-1, 1]");
  }
  return std::nullopt;
}

// The crew's choices applied to the profile; true when they changed it.
bool apply_choices(storage::Profile& profile, std::optional<storage::IdealModel> model,
                   std::optional<double> lumbar) {
  bool changed = false;
  if (model && *model != profile.ideal_model) {
    profile.ideal_model = *model;
    changed = true;
  }
  if (lumbar && *lumbar != profile.lumbar_preference) {
    profile.lumbar_preference = *lumbar;
    changed = true;
  }
  return changed;
}

}  // namespace

storage::Result<std::optional<storage::Profile>> Hub::find_profile(
    const std::string& passenger_id) {
  if (auto it = profiles_.find(passenger_id); it != profiles_.end()) {
    return std::optional<storage::Profile>(it->second);
  }
  storage::Result<storage::Profile> stored = store_.profile(passenger_id);
  if (stored.ok()) {
    profiles_[passenger_id] = *stored;
    return std::optional<storage::Profile>(*stored);
  }
  if (stored.code() == storage::ErrorCode::kNotFound) {
    return std::optional<storage::Profile>();
  }
  return stored.error();
}

Reply Hub::assign_passenger(std::string_view seat_id, std::string_view passenger_id,
                            std::optional<std::string> ideal_model,
                            std::optional<double> lumbar_preference, std::string_view actor,
                            TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  std::optional<storage::IdealModel> model;
  if (auto bad = check_assignment(passenger_id, ideal_model, lumbar_preference, model)) {
    return std::move(*bad);
  }
  const std::string pid(passenger_id);
  erased_.erase(pid);  // assigned again after an erasure: a new boarding, learned from again
  auto found = find_profile(pid);
  if (!found.ok()) return failure(RequestError::kStorage, found.error().message);
  const bool is_new = !found->has_value();
  storage::Profile profile = is_new ? new_profile(pid, now_ms) : **found;
  if (apply_choices(profile, model, lumbar_preference) || is_new) {
    profile.updated_ms = std::max(profile.updated_ms, now_ms);
    profiles_[pid] = profile;
    writes_.push_back(profile);
  }
  const PassengerProfile core = to_core(profile);
  cabin::SeatCommand command =
      new_command(std::string(seat_id), cabin::CMD_ASSIGN_PASSENGER, now_ms);
  command.profile(to_idl(core));
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  if (!reply.ok()) return reply;
  seats_[std::string(seat_id)].assigned_passenger = pid;
  audit(now_ms, actor, storage::audit_kind::kAssign, std::string(seat_id),
        {{"passenger", pid},
         {"command_id", reply.result["command_id"]},
         {"new_profile", is_new},
         {"has_learned", core.has_learned}});
  reply.result["seat"] = seat_id;
  reply.result["profile"] = profile_json(core);
  reply.result["new_profile"] = is_new;
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::clear_passenger(std::string_view seat_id, std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  Reply reply;
  send(new_command(std::string(seat_id), cabin::CMD_CLEAR_PASSENGER, now_ms), actor, now_ms, reply);
  if (!reply.ok()) return reply;
  SeatEntry& seat = seats_[std::string(seat_id)];
  audit(now_ms, actor, storage::audit_kind::kAssign, std::string(seat_id),
        {{"cleared", seat.assigned_passenger}, {"command_id", reply.result["command_id"]}});
  seat.assigned_passenger.clear();
  reply.result["seat"] = seat_id;
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::erase_passenger(std::string_view passenger_id, std::string_view actor, TimeMs now_ms) {
  std::optional<storage::IdealModel> unused;
  if (auto bad = check_assignment(passenger_id, std::nullopt, std::nullopt, unused)) {
    return std::move(*bad);
  }
  const std::string pid(passenger_id);
  if (erased_.count(pid) > 0) {
    // Asked before in this run, and not assigned since: its delete is queued or done already.
    Reply again;
    again.result = {{"passenger", pid}, {"had_profile", false}, {"seats", json::array()}};
    return again;
  }
  auto found = find_profile(pid);
  if (!found.ok()) return failure(RequestError::kStorage, found.error().message);
  const bool had_profile = found->has_value();
  profiles_.erase(pid);
  erased_.insert(pid);
  json seats = json::array();
  for (auto& [id, seat] : seats_) {
    if (seat.assigned_passenger == pid) {
      seat.assigned_passenger.clear();
      seats.push_back(id);
    }
  }
  audit(now_ms, actor, storage::audit_kind::kErasure, std::nullopt,
        {{"passenger", pid}, {"had_profile", had_profile}, {"seats", seats}});
  // After any queued write of the profile (it goes too), and after its audit entry: once the
  // profile is gone from the file, the erasure is audited there.
  writes_.push_back(ErasureWrite{pid});
  log(Level::kInfo, "profile_erased", {{"passenger", pid}, {"had_profile", had_profile}});
  Reply reply;
  reply.result = {{"passenger", pid}, {"had_profile", had_profile}, {"seats", seats}};
  flush(now_ms, reply.output, false);
  return reply;
}

namespace {

constexpr std::size_t kMaxManifestPassengers = 1000;

// One ground profile (fleet's "fleet-profiles" entry) from the request, or what is wrong with it.
std::variant<GroundProfile, std::string> ground_profile(const json& p) {
  if (!p.is_object()) return std::string("is not an object");
  try {
    GroundProfile g;
    g.passenger_id = p.at("passenger_id").get<std::string>();
    g.flights = p.at("flights").get<std::uint32_t>();
    g.has_learned = p.at("has_learned").get<bool>();
    g.air_spring_kpa = p.at("air_spring_kpa").get<std::array<double, 2>>();
    g.last_recorded_ms = p.at("last_recorded_ms").get<TimeMs>();
    return g;
  } catch (const json::exception& e) {
    return std::string(e.what());
  }
}

}  // namespace

Reply Hub::take_manifest(const std::vector<std::string>& passengers, std::string_view actor,
                         TimeMs now_ms) {
  if (passengers.size() > kMaxManifestPassengers) {
    return failure(RequestError::kBadRequest,
                   "a manifest lists at most " + std::to_string(kMaxManifestPassengers) +
                       " passengers, this one " + std::to_string(passengers.size()));
  }
  std::optional<storage::IdealModel> unused;
  for (std::size_t i = 0; i < passengers.size(); ++i) {
    if (auto bad = check_assignment(passengers[i], std::nullopt, std::nullopt, unused)) {
      bad->message = "passengers[" + std::to_string(i) + "]: " + bad->message;
      return std::move(*bad);
    }
  }
  audit(now_ms, actor, storage::audit_kind::kManifest, std::nullopt, {{"passengers", passengers}});
  log(Level::kInfo, "manifest", {{"passengers", passengers.size()}});
  Reply reply;
  reply.result = {{"passengers", passengers.size()}};
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::load_profiles(const json& profiles, std::string_view actor, TimeMs now_ms) {
  if (profiles.size() > kMaxManifestPassengers) {
    return failure(RequestError::kBadRequest,
                   "at most " + std::to_string(kMaxManifestPassengers) + " profiles at once");
  }
  std::vector<GroundProfile> ground;
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    auto parsed = ground_profile(profiles[i]);
    if (auto* why = std::get_if<std::string>(&parsed)) {
      return failure(RequestError::kBadRequest, "profiles[" + std::to_string(i) + "]: " + *why);
    }
    ground.push_back(std::get<GroundProfile>(parsed));
  }
  json loaded = json::array();
  json kept = json::array();
  for (const GroundProfile& g : ground) {
    if (erased_.count(g.passenger_id) > 0) {
      kept.push_back({{"passenger", g.passenger_id}, {"note", "erased"}});
      continue;
    }
    auto found = find_profile(g.passenger_id);
    if (!found.ok()) return failure(RequestError::kStorage, found.error().message);
    std::optional<PassengerProfile> hub;
    if (found->has_value()) hub = to_core(**found);
    const MergeResult warm = warm_from_ground(hub, g, config_.profiles);
    if (!warm.merged) {
      kept.push_back({{"passenger", g.passenger_id}, {"note", warm.note}});
      continue;
    }
    const storage::Profile updated = to_store(warm.profile);
    profiles_[g.passenger_id] = updated;
    writes_.push_back(updated);
    loaded.push_back(g.passenger_id);
  }
  audit(now_ms, actor, storage::audit_kind::kProfilesLoaded, std::nullopt,
        {{"loaded", loaded}, {"kept", kept}});
  log(Level::kInfo, "profiles_loaded", {{"loaded", loaded.size()}, {"kept", kept.size()}});
  Reply reply;
  reply.result = {{"loaded", loaded}, {"kept", kept}};
  flush(now_ms, reply.output, false);
  return reply;
}

// A seat that reports no passenger while one is assigned has restarted (a new seat computer,
// a crashed agent): it gets the profile again, so the passenger keeps their settings.
void Hub::resend_profile_if_restarted(const SeatEntry& seat, const std::string& seat_id,
                                      const cabin::SeatStatus& status, TimeMs now_ms,
                                      HubOutput& out) {
  if (seat.assigned_passenger.empty() || !status.passenger_id().to_string().empty() ||
      !seat.last_command || now_ms - seat.last_command->issued_ms < kProfileResendAfterMs) {
    return;
  }
  const std::string passenger = seat.assigned_passenger;
  Reply resent =
      assign_passenger(seat_id, passenger, std::nullopt, std::nullopt, detail::kHubActor, now_ms);
  log(resent.ok() ? Level::kInfo : Level::kWarn, "profile_resent",
      {{"seat", seat_id},
       {"passenger", passenger},
       {"cause", "the seat reports no passenger (restarted)"},
       {"ok", resent.ok()}});
  out.append(std::move(resent.output));
}

void Hub::deboard(std::string_view actor, TimeMs now_ms) {
  for (auto& [id, seat] : seats_) deboard_seat(id, seat, actor, now_ms);
}

// The passenger the seat reports (else the one assigned) leaves: what the seat learned is merged
// into their profile, if the flight counts (ProfileLimits), and the seat forgets them.
void Hub::deboard_seat(const std::string& seat_id, SeatEntry& seat, std::string_view actor,
                       TimeMs now_ms) {
  std::string pid = seat.last ? seat.last->passenger_id().to_string() : std::string();
  if (pid.empty()) pid = seat.assigned_passenger;
  seat.assigned_passenger.clear();
  if (pid.empty()) return;
  if (erased_.count(pid) > 0) {  // erased on request: nothing of this flight is kept
    log(Level::kInfo, "deboard", {{"passenger", pid}, {"merged", false}, {"note", "erased"}});
    return;
  }
  auto found = find_profile(pid);
  if (!found.ok()) {
    log(Level::kError, "profile_unreadable",
        {{"passenger", pid}, {"error", found.error().message}});
    return;
  }
  const storage::Profile profile = found->has_value() ? **found : new_profile(pid, now_ms);
  LearnedSettings learned;
  if (seat.last) {
    learned.air_spring_kpa = {seat.last->learned_air_spring_kpa()[0],
                              seat.last->learned_air_spring_kpa()[1]};
    learned.auto_mode_s = seat.last->auto_mode_s();
  }
  const MergeResult merged = merge_learned(to_core(profile), learned, now_ms, config_.profiles);
  json detail = {{"passenger", pid}, {"merged", merged.merged}};
  if (merged.merged) {
    storage::Profile updated = to_store(merged.profile);
    profiles_[pid] = updated;
    writes_.push_back(updated);
    detail["learned_air_spring_kpa"] = merged.profile.learned_air_spring_kpa;
    detail["flights_learned"] = merged.profile.flights_learned;
    // This flight's own values: the ground merges flights, not the hub's average (docs/fleet.md).
    detail["flight"] = {{"air_spring_kpa", learned.air_spring_kpa},
                        {"auto_mode_s", learned.auto_mode_s}};
  } else {
    detail["note"] = merged.note;
  }
  log(Level::kInfo, "deboard", detail);
  audit(now_ms, actor, storage::audit_kind::kDeboard, seat_id, detail);
}

}  // namespace cabin_hub
