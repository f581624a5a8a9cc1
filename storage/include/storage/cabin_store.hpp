// The cabin hub's database: seats, passenger profiles, maintenance history, calibration sets per
// seat and the audit trail, in one SQLite file (schema and rules: docs/storage.md). The hub owns
// one read-write CabinStore; cabin-ctl opens its own, read-only, on the same file while the hub
// writes.
//
//   auto store = storage::CabinStore::open("/var/lib/cabin/hub.db");   // creates + migrates
//   if (!store.ok()) { log(store.error().message); return; }
//   (void)store->upsert_seat("12C", "thesis", now_ms);
//   auto r = store->record_maintenance(record);   // kInserted, or kDuplicate when resent
//   auto cal = store->latest_calibration("12C");  // a replaced seat computer gets it back
//   auto due = store->due(now_ms, *storage::parse_age_ms("90d"));
//
// Exactly once: maintenance records and calibration sets carry an id made by the seat. Storing
// one whose id is already stored with the same content is a no-op reported as kDuplicate (an
// outcome, not an error), so a seat resends until the hub acknowledges; the same id with other
// content is an error, kConflict, and the stored row stays as it was.
//
// Every method returns Result / Status (storage/result.hpp); argument checks give
// kInvalidArgument before any SQL runs, and the schema's CHECKs and foreign keys back them up.
// JSON columns are validated and stored in canonical form (keys sorted, no whitespace), so a
// resend with different spacing still counts as the same content.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storage/database.hpp"
#include "storage/result.hpp"

namespace storage {

// "12C": a row 1..999 without a leading zero, then one upper-case letter A..K.
Status validate_seat_id(std::string_view seat_id);

enum class MaintenanceKind : std::uint8_t {
  kPrecondition,  // preconditioning cycles of the mat
  kNormalize,     // normalization load (per-sensor gains)
  kRecalibrate,   // new calibration curves
  kZeroCheck,     // unloaded readings
  kFault,         // a fault the seat raised
  kFinding,       // found by the hub, e.g. a drifting cabin-pressure sensor
};
std::string_view to_string(MaintenanceKind kind);  // "precondition", ..., "zero_check", ...
Result<MaintenanceKind> parse_maintenance_kind(std::string_view text);
// The routine procedures `cabin-ctl due` looks at, in the order a technician runs them.
inline constexpr std::array kRoutineMaintenance = {
    MaintenanceKind::kPrecondition, MaintenanceKind::kNormalize, MaintenanceKind::kRecalibrate,
    MaintenanceKind::kZeroCheck};

enum class IdealModel : std::uint8_t { kZenk, kMergl };
std::string_view to_string(IdealModel model);  // "zenk", "mergl"
Result<IdealModel> parse_ideal_model(std::string_view text);

// Result of an exactly-once insert.
enum class InsertOutcome : std::uint8_t { kInserted, kDuplicate };
std::string_view to_string(InsertOutcome outcome);  // "inserted", "duplicate"

// Every member of the value types below has an initializer, so designated initializers may leave
// any out (GCC 12 warns under -Wextra for a member without one).
struct Seat {
  std::string seat_id{};
  std::string mat_name{};
  std::int64_t first_seen_ms = 0;  // UTC ms since the epoch
  std::int64_t last_seen_ms = 0;
};

struct Profile {
  std::string passenger_id{};  // pseudonymous, 1..128 bytes; never a name
  IdealModel ideal_model = IdealModel::kZenk;
  double lumbar_preference = 0;  // -1 softest .. 0 the ideal model's set-point .. +1 firmest
  std::string learned_settings_json = "{}";  // what the seat learned last flight (a JSON value)
  std::int64_t updated_ms = 0;               // when the seat learned it (UTC ms)
};

// put_profile: an update older than the stored one (a late resend) is kept out.
enum class ProfileWrite : std::uint8_t { kInserted, kUpdated, kKeptNewer };
std::string_view to_string(ProfileWrite write);

// A maintenance record as the hub stores it: one row per record. The seat makes it as a
// seat_agent::MaintenanceRecord (the procedure's per-sensor results) and sends it as
// cabin::MaintenanceRecord (proto/idl/cabin.idl); here it is flat, with the details as JSON text.
struct StoredRecord {
  std::string record_id{};  // made by the seat, globally unique: "<seat>-<boot id>-<counter>"
  std::string seat_id{};
  MaintenanceKind kind = MaintenanceKind::kZeroCheck;
  std::int64_t started_ms = 0;   // UTC ms since the epoch
  std::int64_t finished_ms = 0;  // >= started_ms
  bool passed = false;
  std::string summary{};
  std::string details_json = "{}";  // per-sensor results (a JSON value)
  std::int64_t duration_ms = 0;     // >= 0: time the procedure itself took
  // Set by the store when the row is first stored; ignored on insert and when comparing a
  // resend with the stored row.
  std::int64_t received_ms = 0;

  bool same_content(const StoredRecord& other) const;
};

// A calibration set as the hub stores it: seat_agent::CalibrationSet (the values a seat measures
// with) as JSON text, with the version the store gave it.
struct StoredCalibrationSet {
  std::string set_id{};  // made by the seat, globally unique (the exactly-once key)
  std::string seat_id{};
  int format_version = 1;       // of calibration_json (seat_agent::StoredCalibrationSet's format)
  std::string mat_name{};       // the mat it was measured on
  std::int64_t created_ms = 0;  // when the seat made it (UTC ms)
  std::string calibration_json{};
  // Set by the store: 1, 2, 3, ... per seat in arrival order, and the arrival time.
  int version = 0;
  std::int64_t received_ms = 0;
  // Set by the store: the seat unit the document names ("unit"), '' when it names none.
  std::string unit_serial{};
};

// A calibration set without its JSON, for listing versions.
struct CalibrationVersion {
  int version = 0;
  std::string set_id{};
  int format_version = 0;
  std::string mat_name{};
  std::int64_t created_ms = 0;
  std::int64_t received_ms = 0;
  std::string unit_serial{};  // '' when the set names no unit
};

struct CalibrationSaved {
  InsertOutcome outcome = InsertOutcome::kInserted;
  int version = 0;  // the new version, or the stored one for a duplicate
};

// A seat unit installed at a seat position: from when it was first heard there to when another
// unit was heard there or it was heard at another seat.
struct Installation {
  std::int64_t installation_id = 0;  // set by the store, increasing
  std::string unit_serial{};
  std::string seat_id{};
  std::int64_t from_ms = 0;             // UTC ms
  std::optional<std::int64_t> to_ms{};  // none while installed
};

// What install_unit changed: nothing when the unit was installed there already; else the new
// installation and those it ended (the seat's previous unit, the unit's previous seat).
struct InstallChange {
  bool changed = false;
  Installation installed{};
  std::vector<Installation> ended{};
};

// A seat and a routine procedure it has not passed since the cut-off (or never).
struct DueItem {
  std::string seat_id{};
  MaintenanceKind kind = MaintenanceKind::kRecalibrate;
  std::optional<std::int64_t> last_passed_ms{};  // finished_ms of the last passed one; none: never
};

// All set fields must match; times are half-open [since, until) on started_ms.
struct HistoryFilter {
  std::optional<std::string> seat_id{};
  std::optional<MaintenanceKind> kind{};
  std::optional<std::int64_t> since_ms{};
  std::optional<std::int64_t> until_ms{};
  int limit = 10000;
};

// Audit kinds the hub writes; any lower-case identifier [a-z_]{1,32} is accepted.
namespace audit_kind {
inline constexpr std::string_view kPhase = "phase";      // flight phase changed
inline constexpr std::string_view kLockout = "lockout";  // crew or safety locked seats
inline constexpr std::string_view kAck = "ack";          // crew acknowledged an alert
inline constexpr std::string_view kAssign = "assign";    // profile sent to a seat
inline constexpr std::string_view kDeboard = "deboard";  // profile updated at deboarding
inline constexpr std::string_view kCommand = "command";  // a command sent to a seat
inline constexpr std::string_view kFinding = "finding";  // the hub found something
// A seat's calibration set stored (its version and the record of the procedure that made it).
inline constexpr std::string_view kCalibration = "calibration";
// A seat unit installed at a seat (the installation, and the ones it ended).
inline constexpr std::string_view kUnitInstalled = "unit_installed";
// A passenger's profile erased on request (the erasure the ground sent down).
inline constexpr std::string_view kErasure = "erasure";
// The next flight's passengers, from the crew (their ids in the detail: gate-sync reads them).
inline constexpr std::string_view kManifest = "manifest";
// Their profiles from the ground taken into the hub's (which, and which were kept as they were).
inline constexpr std::string_view kProfilesLoaded = "profiles_loaded";
}  // namespace audit_kind

struct AuditEntry {
  std::int64_t audit_id = 0;  // set by the store, increasing in append order
  std::int64_t time_ms = 0;   // UTC ms since the epoch
  std::string actor{};        // "hub", "crew:FA2", "seat:12C", ...
  std::string kind{};         // see audit_kind
  std::optional<std::string> seat_id{};
  std::string detail{};
};

// All set fields must match; times are half-open [since, until) on time_ms.
struct AuditFilter {
  std::optional<std::string> seat_id{};
  std::optional<std::string> kind{};
  std::optional<std::int64_t> since_ms{};
  std::optional<std::int64_t> until_ms{};
  int limit = 10000;
};

struct StoreOptions {
  OpenOptions database{};
  // The hub's clock (UTC ms), used for received_ms; tests pass a fixed one.
  std::function<std::int64_t()> now_ms{};  // empty: the system clock
};

class CabinStore {
 public:
  // Read-write: creates the file if missing and migrates it to the latest schema. Read-only
  // (options.database.read_only): needs a file at the latest schema (kSchemaTooOld otherwise).
  static Result<CabinStore> open(const std::string& path, const StoreOptions& options = {});

  // Seats. upsert_seat widens first/last seen and keeps the mat name of the latest sighting.
  Status upsert_seat(std::string_view seat_id, std::string_view mat_name, std::int64_t seen_ms);
  Result<Seat> seat(std::string_view seat_id);
  Result<std::vector<Seat>> seats();  // in cabin order: 1A, 1B, ..., 2A, ..., 12C

  // Profiles.
  Result<ProfileWrite> put_profile(const Profile& profile);
  Result<Profile> profile(std::string_view passenger_id);
  // Deletes the passenger's profile (an erasure asked for on the ground, docs/fleet.md); true
  // when there was one, false when there was none (already erased, or never here).
  Result<bool> erase_profile(std::string_view passenger_id);

  // Maintenance history. The record's seat must be registered (upsert_seat) first.
  Result<InsertOutcome> record_maintenance(const StoredRecord& record);
  Result<StoredRecord> maintenance_record(std::string_view record_id);
  Result<std::vector<StoredRecord>> history(const HistoryFilter& filter);  // by started_ms
  // Seats x routine procedures whose last passed run finished more than max_age_ms before
  // now_ms, or that never passed; in cabin order, then procedure order.
  Result<std::vector<DueItem>> due(std::int64_t now_ms, std::int64_t max_age_ms);

  // Calibration sets, versioned per seat.
  Result<CalibrationSaved> save_calibration(const StoredCalibrationSet& set);
  Result<StoredCalibrationSet> latest_calibration(std::string_view seat_id);
  Result<StoredCalibrationSet> calibration(std::string_view seat_id, int version);
  Result<std::vector<CalibrationVersion>> calibration_versions(std::string_view seat_id);
  // The unit's most recently received set, whichever seat it was measured at (kNotFound: none).
  Result<StoredCalibrationSet> latest_unit_calibration(std::string_view unit_serial);

  // Seat units. install_unit records that `unit_serial` is at `seat_id` from at_ms, ending the
  // seat's and the unit's open installations, in one transaction; the seat must be registered.
  Result<InstallChange> install_unit(std::string_view seat_id, std::string_view unit_serial,
                                     std::int64_t at_ms);
  Result<std::vector<Installation>> current_installations();  // in cabin order
  // A unit's installations, oldest first (empty: never installed here).
  Result<std::vector<Installation>> unit_history(std::string_view unit_serial);

  // Audit trail, append-only (the schema refuses UPDATE and DELETE). Returns the audit_id.
  Result<std::int64_t> append_audit(const AuditEntry& entry);
  Result<std::vector<AuditEntry>> audit(const AuditFilter& filter);  // by time, then audit_id

  // Groups several of the calls above into one transaction (theirs become savepoints in it):
  //   auto txn = store.begin();  ...  (void)txn->commit();
  Result<Transaction> begin() { return Transaction::begin(db_); }

  Database& database() { return db_; }
  const std::string& path() const { return db_.path(); }

 private:
  CabinStore(Database db, std::function<std::int64_t()> now_ms)
      : db_(std::move(db)), now_ms_(std::move(now_ms)) {}

  Database db_;
  std::function<std::int64_t()> now_ms_;
};

}  // namespace storage
