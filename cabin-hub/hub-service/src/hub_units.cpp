// Seat units: which unit (the hardware, by serial number) is at each seat, from the seats' own
// SeatUnit messages; installations stored and audited; the unit's calibration sets restored.
#include <iterator>
#include <set>
#include <utility>
#include <variant>

#include "common/unit_serial.hpp"
#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::failure;
using detail::kHubActor;

json installation_json(const storage::Installation& i) {
  json j = {{"installation_id", i.installation_id},
            {"unit", i.unit_serial},
            {"seat", i.seat_id},
            {"from_ms", i.from_ms}};
  if (i.to_ms) j["to_ms"] = *i.to_ms;
  return j;
}

// The cabin's record ids (RecordId): an imported set's id must fit one to be restored.
constexpr std::size_t kMaxImportedIdBytes = cabin::RECORD_ID_MAX;

// A part of an imported set's id: printable, no space, no '/' (the separator).
bool id_part(const std::string& part) {
  return proto::is_valid_token(part) && part.find('/') == std::string::npos;
}

struct ImportedSet {
  std::string aircraft_id;  // where it was measured
  std::string origin_seat;
  std::string origin_set_id;
  std::string unit;
  storage::StoredCalibrationSet set;  // seat_id and set_id filled by the hub
};

// The request's set, checked as a seat's would be, or what is wrong with it.
std::variant<ImportedSet, std::string> imported_set(const json& j) {
  ImportedSet in;
  try {
    in.aircraft_id = j.at("aircraft_id").get<std::string>();
    in.origin_set_id = j.at("set_id").get<std::string>();
    in.origin_seat = j.at("seat_id").get<std::string>();
    in.unit = j.at("unit").get<std::string>();
    in.set.format_version = j.at("format_version").get<int>();
    in.set.mat_name = j.at("mat_name").get<std::string>();
    in.set.created_ms = j.at("created_ms").get<TimeMs>();
    in.set.calibration_json = j.at("calibration_json").get<std::string>();
  } catch (const json::exception& e) {
    return std::string(e.what());
  }
  for (const auto& [key, unused] : j.items()) {
    static const std::set<std::string> kKeys = {"aircraft_id", "set_id",          "seat_id",
                                                "unit",        "format_version",  "mat_name",
                                                "created_ms",  "calibration_json"};
    if (kKeys.count(key) == 0) return "unknown key \"" + key + "\"";
  }
  if (!id_part(in.aircraft_id)) return "aircraft_id '" + in.aircraft_id + "' is not an id";
  if (!id_part(in.origin_set_id)) return "set_id '" + in.origin_set_id + "' is not an id";
  if (!storage::validate_seat_id(in.origin_seat).ok()) {
    return "seat_id '" + in.origin_seat + "' is not a seat id";
  }
  if (std::string why = common::unit_serial_problem(in.unit); !why.empty()) {
    return "unit '" + in.unit + "' " + why;
  }
  in.set.set_id = in.aircraft_id + "/" + in.origin_set_id;
  if (in.set.set_id.size() > kMaxImportedIdBytes) {
    return "its id here, " + in.set.set_id + ", is longer than " +
           std::to_string(kMaxImportedIdBytes) + " bytes";
  }
  if (in.set.format_version < 1 || in.set.format_version > 65535) {
    return "format_version " + std::to_string(in.set.format_version) + " is not 1..65535";
  }
  if (in.set.created_ms < 0) return "created_ms is negative";
  if (std::string why = proto::check_calibration_json(
          in.set.calibration_json, static_cast<unsigned>(in.set.format_version), in.set.mat_name);
      !why.empty()) {
    return why;
  }
  const json doc = json::parse(in.set.calibration_json, nullptr, false);
  if (doc.value("unit", std::string()) != in.unit) {
    return "calibration_json does not name unit '" + in.unit + "'";
  }
  return in;
}

}  // namespace

Reply Hub::import_calibration(const json& request_set, std::string_view actor, TimeMs now_ms) {
  auto parsed = imported_set(request_set);
  if (auto* why = std::get_if<std::string>(&parsed)) {
    return failure(RequestError::kBadRequest, "set: " + *why);
  }
  ImportedSet in = std::move(std::get<ImportedSet>(parsed));
  const std::string& id = in.set.set_id;
  std::string seat;
  for (const auto& [seat_id, serial] : units_) {
    if (serial == in.unit) seat = seat_id;
  }
  if (seat.empty()) {
    return failure(RequestError::kRefused,
                   "unit " + in.unit + " is not installed at any seat of this hub");
  }
  in.set.seat_id = seat;
  Reply reply;
  reply.result = {{"set_id", id}, {"unit", in.unit}, {"seat", seat}};
  const auto answer = [&](std::string outcome, std::string note) {
    log(Level::kInfo, "calibration_import",
        {{"set_id", id}, {"unit", in.unit}, {"seat", seat}, {"outcome", outcome}, {"note", note}});
    reply.result["outcome"] = std::move(outcome);
    reply.result["note"] = std::move(note);
    return reply;
  };
  if (queued_seat_writes_.count(id) > 0) return answer("queued", "queued already");
  storage::Result<storage::StoredCalibrationSet> restored = store_.latest_unit_calibration(in.unit);
  if (!restored.ok() && restored.code() != storage::ErrorCode::kNotFound) {
    return failure(RequestError::kStorage, restored.error().message);
  }
  if (restored.ok() && restored->set_id == id) {
    if (json::parse(restored->calibration_json, nullptr, false) ==
        json::parse(in.set.calibration_json, nullptr, false)) {
      return answer("duplicate", "held as version " + std::to_string(restored->version) +
                                     " of seat " + restored->seat_id);
    }
    const std::string why = "another document is stored under " + id + "; the stored set is kept";
    audit(now_ms, actor, storage::audit_kind::kFinding, seat, {{"set_id", id}, {"conflict", why}});
    flush(now_ms, reply.output, false);
    return answer("conflict", why);
  }
  if (restored.ok() && restored->created_ms >= in.set.created_ms) {
    return answer("not_newer", "the unit's set " + restored->set_id + " made at " +
                                   std::to_string(restored->created_ms) + " is restored");
  }
  if (!take_seat_write(id, "calibration set", now_ms)) {
    return failure(RequestError::kRefused, "the write queue is full; asked again later");
  }
  writes_.push_back(CalibrationWrite{in.set, "", std::string(actor),
                                     json{{"aircraft_id", in.aircraft_id},
                                          {"seat_id", in.origin_seat},
                                          {"set_id", in.origin_set_id}}});
  flush(now_ms, reply.output, false);
  return answer("queued", "stored behind this answer at seat " + seat);
}

void Hub::load_installations() {
  auto current = store_.current_installations();
  if (!current.ok()) {
    log(Level::kError, "installations_unreadable", {{"error", current.error().message}});
    return;
  }
  for (const storage::Installation& i : *current) units_[i.seat_id] = i.unit_serial;
}

HubOutput Hub::on_seat_unit(const cabin::SeatUnit& unit, TimeMs now_ms) {
  HubOutput out;
  ++counters_.seat_units;
  if (std::string why = detail::why_unusable(unit, "SeatUnit"); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string seat_id = unit.seat_id().to_string();
  const std::string serial = unit.unit_serial().to_string();
  if (outside_seat_map(seat_id, "SeatUnit")) return out;
  const auto known = units_.find(seat_id);
  if (known != units_.end() && known->second == serial) return out;  // installed there already
  if (!take_own_write("installation", {{"seat", seat_id}, {"unit", serial}})) return out;
  register_seat(seat_id, now_ms);  // queued first: the installation's foreign key
  // The unit is at one seat only: wherever the hub had it before, it is not there any more.
  for (auto it = units_.begin(); it != units_.end();) {
    it = it->second == serial ? units_.erase(it) : std::next(it);
  }
  log(Level::kInfo, "unit_installed",
      {{"seat", seat_id},
       {"unit", serial},
       {"replaces", known != units_.end() ? json(known->second) : json(nullptr)},
       {"mat", unit.mat_name().to_string()}});
  units_[seat_id] = serial;
  writes_.push_back(InstallWrite{seat_id, serial, now_ms});
  flush(now_ms, out, false);
  if (auto waiting = answered_without_unit_.extract(seat_id)) {
    HubOutput again = on_calibration_request(waiting.mapped(), now_ms);
    for (cabin::CalibrationRestore& r : again.calibration_restores) {
      if (r.found()) out.calibration_restores.push_back(std::move(r));
    }
  }
  return out;
}

Hub::Kept Hub::apply_install(const InstallWrite& write, TimeMs now_ms) {
  storage::Result<storage::InstallChange> change =
      store_.install_unit(write.seat_id, write.unit_serial, write.at_ms);
  if (!change.ok() && detail::storage_fault(change.code())) return change.error();
  if (!change.ok()) {
    write_failed("installation of unit " + write.unit_serial + " at seat " + write.seat_id,
                 change.error());
    return std::nullopt;
  }
  if (!change->changed) return std::nullopt;
  ++counters_.units_installed;
  json ended = json::array();
  for (const storage::Installation& e : change->ended) ended.push_back(installation_json(e));
  audit(now_ms, kHubActor, storage::audit_kind::kUnitInstalled, write.seat_id,
        {{"installation", installation_json(change->installed)}, {"ended", std::move(ended)}});
  return std::nullopt;
}

storage::Result<storage::StoredCalibrationSet> Hub::set_to_restore(const std::string& seat_id) {
  const auto unit = units_.find(seat_id);
  if (unit != units_.end()) return store_.latest_unit_calibration(unit->second);
  return store_.latest_calibration(seat_id);
}

}  // namespace cabin_hub
