#include "fleet/unit_calibrations.hpp"

#include <nlohmann/json.hpp>

#include "common/unit_serial.hpp"

namespace fleet {

namespace {

using nlohmann::json;

Error invalid(std::string message) {
  return Error{ErrorCode::kInvalidArgument, std::move(message)};
}

bool is_token(std::string_view text) {
  if (text.empty()) return false;
  for (unsigned char c : text) {
    if (c <= ' ' || c >= 127) return false;
  }
  return true;
}

// "12C": a row 1..999 without a leading zero, then one letter A..K (the cabin's seat ids).
bool is_seat_id(std::string_view s) {
  if (s.size() < 2 || s.size() > 4 || s.front() < '1' || s.front() > '9') return false;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return s.back() >= 'A' && s.back() <= 'K';
}

// The field `key` of entry `e` as T, or the error naming it.
template <typename T>
std::optional<Error> field(const json& e, const char* key, const std::string& where, T& out) {
  const auto it = e.find(key);
  if (it == e.end()) return invalid(where + ": missing field '" + key + "'");
  try {
    out = it->get<T>();
  } catch (const json::exception&) {
    return invalid(where + ": field '" + key + "' has the wrong type");
  }
  return std::nullopt;
}

std::optional<Error> check_entry(const UnitCalibration& c, const std::string& where) {
  if (std::string why = common::unit_serial_problem(c.unit); !why.empty()) {
    return invalid(where + ": unit '" + c.unit + "' " + why);
  }
  if (!is_seat_id(c.installed_seat_id)) {
    return invalid(where + ": installed_seat_id '" + c.installed_seat_id + "' is not a seat id");
  }
  if (!is_seat_id(c.seat_id))
    return invalid(where + ": seat_id '" + c.seat_id + "' is not a seat id");
  if (!is_token(c.aircraft_id) || c.aircraft_id.size() > 128) {
    return invalid(where + ": aircraft_id is not 1..128 printable characters without spaces");
  }
  if (!is_token(c.set_id) || c.set_id.size() > 128) {
    return invalid(where + ": set_id is not 1..128 printable characters without spaces");
  }
  if (c.format_version < 1) return invalid(where + ": format_version must be 1 or more");
  if (c.mat_name.empty()) return invalid(where + ": mat_name is empty");
  if (c.created_ms < 0) return invalid(where + ": created_ms is negative");
  const json doc = json::parse(c.calibration_json, nullptr, false);
  if (!doc.is_object()) return invalid(where + ": calibration_json is not a JSON object");
  if (doc.value("unit", std::string()) != c.unit) {
    return invalid(where + ": calibration_json does not name unit '" + c.unit + "'");
  }
  return std::nullopt;
}

}  // namespace

std::string unit_calibrations_to_json(const UnitCalibrationList& list) {
  json sets = json::array();
  for (const UnitCalibration& c : list.sets) {
    sets.push_back({{"unit", c.unit},
                    {"installed_seat_id", c.installed_seat_id},
                    {"aircraft_id", c.aircraft_id},
                    {"seat_id", c.seat_id},
                    {"set_id", c.set_id},
                    {"format_version", c.format_version},
                    {"mat_name", c.mat_name},
                    {"created_ms", c.created_ms},
                    {"calibration_json", c.calibration_json}});
  }
  return json{{"format", kUnitCalibrationsFormat},
              {"aircraft_id", list.aircraft_id},
              {"calibration_sets", std::move(sets)}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

Result<UnitCalibrationList> unit_calibrations_from_json(std::string_view text) {
  const std::string what(kUnitCalibrationsFormat);
  const json root = json::parse(text, nullptr, false);
  if (!root.is_object() || root.value("format", "") != kUnitCalibrationsFormat) {
    return invalid(what + ": not a JSON object with \"format\": \"" + what + "\"");
  }
  UnitCalibrationList out;
  if (auto bad = field(root, "aircraft_id", what, out.aircraft_id)) return *bad;
  const auto sets = root.find("calibration_sets");
  if (sets == root.end() || !sets->is_array()) {
    return invalid(what + ": \"calibration_sets\" must be an array");
  }
  if (sets->size() > kMaxUnitCalibrationsPerRequest) {
    return invalid(what + ": " + std::to_string(sets->size()) + " calibration sets, at most " +
                   std::to_string(kMaxUnitCalibrationsPerRequest));
  }
  for (std::size_t i = 0; i < sets->size(); ++i) {
    const json& e = (*sets)[i];
    const std::string where = what + ": calibration_sets[" + std::to_string(i) + "]";
    if (!e.is_object()) return invalid(where + ": not an object");
    UnitCalibration c;
    if (auto bad = field(e, "unit", where, c.unit)) return *bad;
    if (auto bad = field(e, "installed_seat_id", where, c.installed_seat_id)) return *bad;
    if (auto bad = field(e, "aircraft_id", where, c.aircraft_id)) return *bad;
    if (auto bad = field(e, "seat_id", where, c.seat_id)) return *bad;
    if (auto bad = field(e, "set_id", where, c.set_id)) return *bad;
    if (auto bad = field(e, "format_version", where, c.format_version)) return *bad;
    if (auto bad = field(e, "mat_name", where, c.mat_name)) return *bad;
    if (auto bad = field(e, "created_ms", where, c.created_ms)) return *bad;
    if (auto bad = field(e, "calibration_json", where, c.calibration_json)) return *bad;
    if (auto bad = check_entry(c, where)) return *bad;
    out.sets.push_back(std::move(c));
  }
  return out;
}

Result<std::string> imported_set_id(const std::string& aircraft_id, const std::string& set_id) {
  const auto part_ok = [](const std::string& p) {
    return is_token(p) && p.find('/') == std::string::npos;
  };
  if (!part_ok(aircraft_id) || !part_ok(set_id)) {
    return invalid("imported set id of '" + aircraft_id + "' and '" + set_id +
                   "': each part must be printable characters without spaces or '/'");
  }
  std::string id = aircraft_id + "/" + set_id;
  if (id.size() > kMaxHubSetIdBytes) {
    return invalid("imported set id '" + id + "' has " + std::to_string(id.size()) +
                   " bytes, more than the cabin's " + std::to_string(kMaxHubSetIdBytes));
  }
  return id;
}

bool is_imported_set_id(std::string_view set_id) { return set_id.find('/') != std::string::npos; }

std::string_view to_string(UnitCalibrationStep step) {
  switch (step) {
    case UnitCalibrationStep::kImport:
      return "import";
    case UnitCalibrationStep::kHeld:
      return "held";
    case UnitCalibrationStep::kNotNewer:
      return "not_newer";
    case UnitCalibrationStep::kConflict:
      return "conflict";
    case UnitCalibrationStep::kUnusable:
      return "unusable";
  }
  return "?";
}

std::vector<PlannedUnitCalibration> plan_unit_calibrations(const std::vector<UnitCalibration>& sets,
                                                           const HubUnitSets& hub) {
  std::vector<PlannedUnitCalibration> out;
  for (const UnitCalibration& s : sets) {
    PlannedUnitCalibration p{.set = s};
    auto id = imported_set_id(s.aircraft_id, s.set_id);
    if (!id.ok()) {
      p.step = UnitCalibrationStep::kUnusable;
      p.note = id.error().message;
      out.push_back(std::move(p));
      continue;
    }
    p.hub_set_id = *id;
    const auto held = hub.documents.find(*id);
    const auto restored = hub.restored_created_ms.find(s.unit);
    if (held != hub.documents.end()) {
      const json mine = json::parse(held->second, nullptr, false);
      const json theirs = json::parse(s.calibration_json, nullptr, false);
      const bool same = !mine.is_discarded() && mine == theirs;
      p.step = same ? UnitCalibrationStep::kHeld : UnitCalibrationStep::kConflict;
      p.note = same ? "held as " + *id
                    : "the hub holds another document under " + *id + ": kept, not replaced";
    } else if (restored != hub.restored_created_ms.end() && restored->second >= s.created_ms) {
      p.step = UnitCalibrationStep::kNotNewer;
      p.note = "the hub restores a set of " + s.unit + " made at " +
               std::to_string(restored->second) + ", not older than " +
               std::to_string(s.created_ms);
    } else {
      p.step = UnitCalibrationStep::kImport;
      p.note = "newer than what the hub has of " + s.unit;
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace fleet
