// A seat unit's calibration set on the way down (docs/fleet.md "The way down: a unit's
// calibration set"), pure: the list the gate link carries as JSON, the key a hub keeps a set
// from another aircraft under, and the aircraft's rule for which sets to hand its hub.
//
//   GET /v1/calibrations -> {"format": "fleet-calibrations", "aircraft_id": "C-FTJP",
//                            "calibration_sets": [{"unit": "SU-1042", "installed_seat_id": "3B",
//                              "aircraft_id": "C-GSEA", "seat_id": "12C", "set_id": "...", ...}]}
//
//   auto list = fleet::unit_calibrations_from_json(body);
//   auto steps = fleet::plan_unit_calibrations(list->sets, hub_sets);
//   for (auto& s : steps.import) hub_import(s);   // stored by the hub under imported_set_id(s)
//
// A set measured on another aircraft keeps its seat-made set_id on the ground; the hub stores it
// as "<aircraft>/<set_id>" (imported_set_id): a seat makes "<seat>-<boot ms>-<n>-cal", which
// holds no '/', so the hub's own sets and imported ones never share an id.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/result.hpp"

namespace fleet {

inline constexpr std::string_view kUnitCalibrationsFormat = "fleet-calibrations";
inline constexpr std::size_t kMaxUnitCalibrationsPerRequest = 200;
// The cabin's record ids (RecordId, proto/idl/cabin.idl): an imported id must fit one.
inline constexpr std::size_t kMaxHubSetIdBytes = 48;

// The latest set the ground holds of a unit installed on the asking aircraft, measured on
// another aircraft.
struct UnitCalibration {
  std::string unit{};               // the seat unit's serial (the document's "unit")
  std::string installed_seat_id{};  // where the ground has the unit on the asking aircraft
  std::string aircraft_id{};        // where the set was measured
  std::string seat_id{};            // at which seat there
  std::string set_id{};             // the seat's id for it (the ground's key)
  int format_version = 1;
  std::string mat_name{};
  std::int64_t created_ms = 0;
  std::string calibration_json{};  // the document, with its "unit"
};

struct UnitCalibrationList {
  std::string aircraft_id{};  // the asking aircraft
  std::vector<UnitCalibration> sets{};
};

std::string unit_calibrations_to_json(const UnitCalibrationList& list);
// kInvalidArgument naming the entry and field: another format, a field missing or of another
// type, a unit serial that breaks the rule, a document that is not a JSON object naming the
// entry's unit, more than kMaxUnitCalibrationsPerRequest entries.
Result<UnitCalibrationList> unit_calibrations_from_json(std::string_view text);

// "<aircraft>/<set_id>", the hub's id for a set brought from another aircraft; kInvalidArgument
// when either part is empty, holds a '/', a space or a control character, or the whole is longer
// than kMaxHubSetIdBytes.
Result<std::string> imported_set_id(const std::string& aircraft_id, const std::string& set_id);
// True for an id imported_set_id makes (it holds a '/'): gate-sync does not send those up again.
bool is_imported_set_id(std::string_view set_id);

// What the hub's file holds that the rule looks at.
struct HubUnitSets {
  // Per unit, the created_ms of the set the hub restores to it now (its latest received).
  std::map<std::string, std::int64_t> restored_created_ms{};
  // The hub's sets by id, their documents (only the ids asked about).
  std::map<std::string, std::string> documents{};
};

enum class UnitCalibrationStep : std::uint8_t {
  kImport,    // newer than what the hub restores to the unit, and not held: hand it over
  kHeld,      // the hub holds it under its imported id, the same document
  kNotNewer,  // the hub restores a set of the unit made as late or later
  kConflict,  // the hub holds another document under that id: kept, reported, never replaced
  kUnusable,  // no imported id fits (too long): reported
};
std::string_view to_string(UnitCalibrationStep step);

struct PlannedUnitCalibration {
  UnitCalibrationStep step = UnitCalibrationStep::kImport;
  UnitCalibration set{};
  std::string hub_set_id{};  // imported_set_id(set), "" when kUnusable
  std::string note{};        // why, for the log
};

// One step per set, in the list's order. Documents are compared as JSON values (spacing and key
// order do not count: the hub keeps its canonical form, the ground jsonb's).
std::vector<PlannedUnitCalibration> plan_unit_calibrations(const std::vector<UnitCalibration>& sets,
                                                           const HubUnitSets& hub);

}  // namespace fleet
