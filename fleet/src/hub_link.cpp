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

Result<std::string> HubControl::import_calibration(const UnitCalibration& set) {
  const json body = {{"aircraft_id", set.aircraft_id},
                     {"set_id", set.set_id},
                     {"seat_id", set.seat_id},
                     {"unit", set.unit},
                     {"format_version", set.format_version},
                     {"mat_name", set.mat_name},
                     {"created_ms", set.created_ms},
                     {"calibration_json", set.calibration_json}};
  auto result = ask(socket_path_, {{"cmd", "import_calibration"}, {"actor", actor_}, {"set", body}},
                    timeout_ms_);
  if (!result.ok()) return result.error();
  const auto outcome = result->find("outcome");
  if (outcome == result->end() || !outcome->is_string()) {
    return Error{ErrorCode::kInternal, "cabin-hub on " + socket_path_ +
                                           ": import_calibration answered " + result->dump()};
  }
  return outcome->get<std::string>();
}

Result<UnitCalibrationRound> UnitCalibrationsDown::step(Uplink& uplink, CabinReader& reader,
                                                        HubControl& hub) {
  UnitCalibrationRound round;
  auto offered = uplink.fetch_unit_calibrations();
  if (!offered.ok()) return offered.error();
  round.offered = offered->size();
  if (offered->empty()) return round;
  std::vector<std::string> units;
  std::vector<std::string> ids;
  for (const UnitCalibration& s : *offered) {
    units.push_back(s.unit);
    if (auto id = imported_set_id(s.aircraft_id, s.set_id); id.ok()) ids.push_back(*id);
  }
  auto on_board = reader.unit_sets(units, ids);
  if (!on_board.ok()) return on_board.error();
  for (const PlannedUnitCalibration& p : plan_unit_calibrations(*offered, *on_board)) {
    switch (p.step) {
      case UnitCalibrationStep::kImport: {
        auto stored = hub.import_calibration(p.set);
        if (!stored.ok()) {
          return Error{stored.code(), "calibration set " + p.hub_set_id + " of unit " + p.set.unit +
                                          ": " + stored.error().message};
        }
        ++(*stored == "queued" ? round.imported : round.held);
        break;
      }
      case UnitCalibrationStep::kHeld:
      case UnitCalibrationStep::kNotNewer:
        ++round.held;
        break;
      case UnitCalibrationStep::kConflict:
      case UnitCalibrationStep::kUnusable: {
        ++round.conflicts;
        const std::string note = "calibration set " + p.set.aircraft_id + " " + p.set.set_id +
                                 " of unit " + p.set.unit + " not brought down: " + p.note;
        if (reported_.insert(note).second) round.new_notes.push_back(note);
        break;
      }
    }
  }
  return round;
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
