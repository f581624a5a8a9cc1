#include "fleet/hub_link.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/local_control.hpp"
#include "fleet/erasure_plan.hpp"
#include "hub_runtime/control_socket.hpp"

namespace fleet {

namespace {

using nlohmann::json;

// The hub's answer's result, or the error it names.
Result<json> ask(const std::string& path, json request, int timeout_ms) {
  common::set_deadline(request, timeout_ms);
  const cabin_hub::ControlReply r = cabin_hub::control_request(path, request.dump(), timeout_ms);
  if (r.status == cabin_hub::ControlStatus::kNotRunning ||
      r.status == cabin_hub::ControlStatus::kTimeout) {
    return Error{ErrorCode::kUnreachable,
                 "cabin-hub on " + path + ": " + (r.error.empty() ? "not running" : r.error)};
  }
  if (r.status != cabin_hub::ControlStatus::kOk) {
    return Error{ErrorCode::kUnreachable, "cabin-hub on " + path + ": " + r.error};
  }
  json answer = json::parse(r.line, nullptr, false);
  if (!answer.is_object() || !answer.contains("ok") || !answer["ok"].is_boolean()) {
    return Error{ErrorCode::kInternal, "cabin-hub on " + path + " answered: " + r.line};
  }
  if (!answer["ok"].get<bool>()) {
    return Error{ErrorCode::kRefused,
                 "cabin-hub on " + path + " refused " + request.value("cmd", "") + ": " +
                     answer.value("error", "") + ": " + answer.value("message", "")};
  }
  return answer.value("result", json::object());
}

}  // namespace

Result<bool> HubControl::erase(const std::string& passenger_id) {
  auto result =
      ask(socket_path_, {{"cmd", "erase"}, {"actor", actor_}, {"passenger", passenger_id}},
          timeout_ms_);
  if (!result.ok()) return result.error();
  const auto had = result->find("had_profile");
  if (had == result->end() || !had->is_boolean()) {
    return Error{ErrorCode::kInternal,
                 "cabin-hub on " + socket_path_ + ": erase answered " + result->dump()};
  }
  return had->get<bool>();
}

Result<std::size_t> HubControl::load_profiles(const ManifestProfiles& profiles) {
  const json all = json::parse(profiles_to_json(profiles))["profiles"];
  std::size_t taken = 0;
  for (std::size_t at = 0; at < all.size(); at += kProfilesPerRequest) {
    json chunk = json::array();
    for (std::size_t i = at; i < std::min(all.size(), at + kProfilesPerRequest); ++i) {
      chunk.push_back(all[i]);
    }
    auto result =
        ask(socket_path_, {{"cmd", "load_profiles"}, {"actor", actor_}, {"profiles", chunk}},
            timeout_ms_);
    if (!result.ok()) return result.error();
    const auto loaded = result->find("loaded");
    if (loaded == result->end() || !loaded->is_array()) {
      return Error{ErrorCode::kInternal,
                   "cabin-hub on " + socket_path_ + ": load_profiles answered " + result->dump()};
    }
    taken += loaded->size();
  }
  return taken;
}

Result<std::string> ManifestDown::step(Uplink& uplink, CabinReader* reader, HubControl& hub) {
  std::string key;
  Result<std::vector<std::string>> ids = std::vector<std::string>{};
  std::string where = manifest_path_;
  if (!manifest_path_.empty()) {
    const auto text = common::read_file(manifest_path_);
    if (!text) return std::string();  // not there yet
    key = *text;
    ids = parse_manifest(*text);
  } else {
    if (reader == nullptr) return std::string();
    auto latest = reader->latest_manifest();
    if (!latest.ok()) return latest.error();
    if (!*latest) return std::string();  // the crew has handed the hub none yet
    key = "audit " + std::to_string((*latest)->audit_id);
    where = "the hub's manifest (audit row " + std::to_string((*latest)->audit_id) + ")";
    ids = std::move((*latest)->passengers);
  }
  if (key == done_key_) return std::string();
  failed_ = true;
  if (!ids.ok()) return Error{ids.code(), where + ": " + ids.error().message};
  auto fetched = uplink.fetch_profiles(*ids);
  if (!fetched.ok()) return Error{fetched.code(), where + ": " + fetched.error().message};
  std::string to;
  if (!profiles_path_.empty()) {
    if (auto e = common::write_file_atomically(profiles_path_, profiles_to_json(*fetched),
                                               common::Sync::kYes)) {
      return Error{ErrorCode::kUnreachable, where + ": " + *e};
    }
    to = "written to " + profiles_path_;
  } else {
    auto taken = hub.load_profiles(*fetched);
    if (!taken.ok()) return Error{taken.code(), where + ": " + taken.error().message};
    to = "handed to the hub (" + std::to_string(*taken) + " taken)";
  }
  done_key_ = key;
  failed_ = false;
  return "profiles of " + std::to_string(ids->size()) + " passengers of " + where + " " + to +
         " (" + std::to_string(fetched->unknown.size()) + " unknown to the ground)";
}

Result<ErasureRound> sync_erasures(Uplink& uplink, CabinReader& reader, HubControl& hub) {
  ErasureRound round;
  auto requested = uplink.fetch_erasures();
  if (!requested.ok()) return requested.error();
  round.requested = requested->size();
  if (requested->empty()) return round;
  auto held = reader.profiles_held(*requested);
  if (!held.ok()) return held.error();
  ErasureSteps steps = plan_erasures(*requested, *held);
  for (const std::string& p : steps.ask_hub) {
    if (auto erased = hub.erase(p); !erased.ok()) {
      // The ones the hub's file does not hold are done all the same.
      if (!steps.confirm.empty()) (void)uplink.confirm_erasures(steps.confirm);
      return erased.error();
    }
    ++round.asked_hub;
  }
  if (!steps.ask_hub.empty()) {
    auto still = reader.profiles_held(steps.ask_hub);
    if (!still.ok()) return still.error();
    for (const std::string& p : steps.ask_hub) {
      if (still->count(p) == 0) steps.confirm.push_back(p);
    }
    round.pending = still->size();
  }
  if (!steps.confirm.empty()) {
    auto moved = uplink.confirm_erasures(steps.confirm);
    if (!moved.ok()) return moved.error();
    round.confirmed = moved->size();
  }
  return round;
}

}  // namespace fleet
