// Seat units: which unit (the hardware, by serial number) is at each seat, from the seats' own
// SeatUnit messages; installations stored and audited; the unit's calibration sets restored.
#include <iterator>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::kHubActor;

json installation_json(const storage::Installation& i) {
  json j = {{"installation_id", i.installation_id},
            {"unit", i.unit_serial},
            {"seat", i.seat_id},
            {"from_ms", i.from_ms}};
  if (i.to_ms) j["to_ms"] = *i.to_ms;
  return j;
}

}  // namespace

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
