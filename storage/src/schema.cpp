#include "storage/schema.hpp"

#include <array>
#include <string>

namespace storage {

namespace {

// A seat id as the cabin prints it: row 1..999 without a leading zero, then a letter A..K. The
// C++ side (validate_seat_id) says what is wrong; these CHECKs are the last line of defence.
constexpr std::string_view kV1 = R"sql(
CREATE TABLE seats (
  seat_id       TEXT PRIMARY KEY
    CHECK (length(seat_id) BETWEEN 2 AND 4 AND seat_id GLOB '[1-9]*[A-K]' AND
           substr(seat_id, 1, length(seat_id) - 1) NOT GLOB '*[^0-9]*'),
  mat_name      TEXT NOT NULL,
  first_seen_ms INTEGER NOT NULL,
  last_seen_ms  INTEGER NOT NULL,
  CHECK (last_seen_ms >= first_seen_ms)
) STRICT;

CREATE TABLE profiles (
  passenger_id          TEXT PRIMARY KEY CHECK (length(passenger_id) BETWEEN 1 AND 128),
  ideal_model           TEXT NOT NULL CHECK (ideal_model IN ('zenk', 'mergl')),
  lumbar_preference     REAL NOT NULL CHECK (lumbar_preference BETWEEN -1.0 AND 1.0),
  learned_settings_json TEXT NOT NULL CHECK (json_valid(learned_settings_json)),
  updated_ms            INTEGER NOT NULL
) STRICT;

CREATE TABLE maintenance_records (
  record_id    TEXT PRIMARY KEY CHECK (length(record_id) BETWEEN 1 AND 128),
  seat_id      TEXT NOT NULL REFERENCES seats (seat_id),
  kind         TEXT NOT NULL CHECK (kind IN ('precondition', 'normalize', 'recalibrate',
                                             'zero_check', 'fault', 'finding')),
  started_ms   INTEGER NOT NULL,
  finished_ms  INTEGER NOT NULL CHECK (finished_ms >= started_ms),
  passed       INTEGER NOT NULL CHECK (passed IN (0, 1)),
  summary      TEXT NOT NULL,
  details_json TEXT NOT NULL CHECK (json_valid(details_json)),
  duration_ms  INTEGER NOT NULL CHECK (duration_ms >= 0),
  received_ms  INTEGER NOT NULL
) STRICT;
CREATE INDEX maintenance_by_seat_kind ON maintenance_records (seat_id, kind, finished_ms);
CREATE INDEX maintenance_by_start ON maintenance_records (started_ms);

CREATE TABLE audit_log (
  audit_id INTEGER PRIMARY KEY,
  time_ms  INTEGER NOT NULL,
  actor    TEXT NOT NULL CHECK (length(actor) BETWEEN 1 AND 128),
  kind     TEXT NOT NULL CHECK (length(kind) BETWEEN 1 AND 32 AND
                                kind NOT GLOB '*[^a-z_]*'),
  seat_id  TEXT
    CHECK (length(seat_id) BETWEEN 2 AND 4 AND seat_id GLOB '[1-9]*[A-K]' AND
           substr(seat_id, 1, length(seat_id) - 1) NOT GLOB '*[^0-9]*'),
  detail   TEXT NOT NULL
) STRICT;
CREATE INDEX audit_by_time ON audit_log (time_ms);
CREATE TRIGGER audit_log_no_update BEFORE UPDATE ON audit_log
  BEGIN SELECT RAISE(ABORT, 'audit_log is append-only'); END;
CREATE TRIGGER audit_log_no_delete BEFORE DELETE ON audit_log
  BEGIN SELECT RAISE(ABORT, 'audit_log is append-only'); END;
)sql";

constexpr std::string_view kV2 = R"sql(
CREATE TABLE calibration_sets (
  set_id           TEXT NOT NULL UNIQUE CHECK (length(set_id) BETWEEN 1 AND 128),
  seat_id          TEXT NOT NULL REFERENCES seats (seat_id),
  version          INTEGER NOT NULL CHECK (version >= 1),
  format_version   INTEGER NOT NULL CHECK (format_version >= 1),
  mat_name         TEXT NOT NULL,
  created_ms       INTEGER NOT NULL,
  received_ms      INTEGER NOT NULL,
  calibration_json TEXT NOT NULL CHECK (json_valid(calibration_json)),
  PRIMARY KEY (seat_id, version)
) STRICT;
CREATE INDEX audit_by_seat ON audit_log (seat_id, time_ms) WHERE seat_id IS NOT NULL;
)sql";

// Seat units (common/unit_serial.hpp's rule): where each is installed, from when to when, at most
// one open installation per seat and per unit; and the unit a calibration set was measured on
// (its document's "unit"; '' for a set that names none, as every set stored before v3).
constexpr std::string_view kV3 = R"sql(
CREATE TABLE seat_installations (
  installation_id INTEGER PRIMARY KEY,
  unit_serial     TEXT NOT NULL
    CHECK (length(unit_serial) BETWEEN 1 AND 32 AND unit_serial NOT GLOB '*[^A-Z0-9-]*' AND
           unit_serial NOT GLOB '-*'),
  seat_id         TEXT NOT NULL REFERENCES seats (seat_id),
  from_ms         INTEGER NOT NULL,
  to_ms           INTEGER CHECK (to_ms IS NULL OR to_ms >= from_ms)
) STRICT;
CREATE UNIQUE INDEX installed_at_seat ON seat_installations (seat_id) WHERE to_ms IS NULL;
CREATE UNIQUE INDEX installed_unit ON seat_installations (unit_serial) WHERE to_ms IS NULL;
CREATE INDEX installations_by_unit ON seat_installations (unit_serial, from_ms);
ALTER TABLE calibration_sets ADD COLUMN unit_serial TEXT NOT NULL DEFAULT '';
CREATE INDEX calibration_by_unit ON calibration_sets (unit_serial, received_ms)
  WHERE unit_serial <> '';
)sql";

constexpr std::array kMigrations = {
    Migration{1, "seats, profiles, maintenance records, audit log", kV1},
    Migration{2, "calibration sets per seat; audit log index by seat", kV2},
    Migration{3, "seat units: installations, the unit of each calibration set", kV3},
};

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int latest_schema_version() { return kMigrations.back().version; }

namespace {

Error too_new(const Database& db, int found) {
  return Error{ErrorCode::kSchemaTooNew,
               db.path() + ": schema version " + std::to_string(found) +
                   " is newer than this build knows (" + std::to_string(latest_schema_version()) +
                   "); a newer hub wrote it, so this one leaves it untouched"};
}

}  // namespace

Status migrate(Database& db, int target_version) {
  const int latest = latest_schema_version();
  if (target_version < 0) target_version = latest;
  if (target_version > latest) {
    return Error{ErrorCode::kInvalidArgument,
                 "migrate " + db.path() + ": target version " + std::to_string(target_version) +
                     " is beyond the latest, " + std::to_string(latest)};
  }
  if (db.read_only()) {
    return Error{ErrorCode::kInvalidArgument,
                 "migrate " + db.path() + ": the connection is read-only"};
  }
  Result<int> found = db.user_version();
  if (!found.ok()) return found.status();
  if (*found > latest) return too_new(db, *found);

  for (const Migration& step : kMigrations) {
    if (step.version <= *found) continue;
    if (step.version > target_version) break;
    Result<Transaction> txn = Transaction::begin(db);
    if (!txn.ok()) return txn.status();
    // Another process may have migrated while this one waited for the write lock.
    Result<int> now = db.user_version();
    if (!now.ok()) return now.status();
    if (*now > latest) return too_new(db, *now);
    if (*now >= step.version) continue;
    const std::string operation = "migrate to schema v" + std::to_string(step.version) + " (" +
                                  std::string(step.description) + ")";
    if (Status s = db.exec_script(step.sql, operation); !s.ok()) return s;
    if (Status s = db.set_user_version(step.version); !s.ok()) return s;
    if (Status s = txn->commit(); !s.ok()) return s;
  }
  return {};
}

Status check_schema_version(Database& db) {
  Result<int> found = db.user_version();
  if (!found.ok()) return found.status();
  const int latest = latest_schema_version();
  if (*found > latest) return too_new(db, *found);
  if (*found < latest) {
    return Error{ErrorCode::kSchemaTooOld,
                 db.path() + ": schema version " + std::to_string(*found) + ", this build needs " +
                     std::to_string(latest) + "; the hub migrates it when it opens the file"};
  }
  return {};
}

}  // namespace storage
