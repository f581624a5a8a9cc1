#include "storage/cabin_store.hpp"

#include <algorithm>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

#include "common/unit_serial.hpp"
#include "storage/schema.hpp"
#include "storage/time_text.hpp"

namespace storage {

namespace {

constexpr std::size_t kMaxIdBytes = 128;
constexpr std::size_t kMaxAuditKindBytes = 32;

Error with_context(const Error& error, const std::string& what) {
  return Error{error.code, what + ": " + error.message};
}

Error invalid(const std::string& what, const std::string& why) {
  return Error{ErrorCode::kInvalidArgument, what + ": " + why};
}

std::string in_quotes(std::string_view text) { return "\"" + std::string(text) + "\""; }

Status validate_id(std::string_view id, std::string_view name, const std::string& what) {
  if (id.empty() || id.size() > kMaxIdBytes) {
    return invalid(what, std::string(name) + " must be 1.." + std::to_string(kMaxIdBytes) +
                             " bytes, got " + std::to_string(id.size()));
  }
  return {};
}

Status validate_limit(int limit, const std::string& what) {
  if (limit <= 0) return invalid(what, "limit " + std::to_string(limit) + " must be positive");
  return {};
}

// The JSON value in canonical form (object keys sorted, no whitespace); kInvalidArgument with
// the parser's byte position otherwise.
Result<std::string> canonical_json(std::string_view text, std::string_view field,
                                   const std::string& what) {
  try {
    return nlohmann::json::parse(text).dump();
  } catch (const nlohmann::json::exception& error) {
    return invalid(what, std::string(field) + " is not JSON: " + error.what());
  }
}

Status validate_unit_serial(std::string_view unit_serial, const std::string& what) {
  if (std::string why = common::unit_serial_problem(unit_serial); !why.empty()) {
    return invalid(what, "unit serial " + in_quotes(unit_serial) + " " + why);
  }
  return {};
}

// The unit a calibration document names in its "unit" key: '' when it has none.
Result<std::string> document_unit(std::string_view canonical, const std::string& what) {
  const nlohmann::json doc = nlohmann::json::parse(canonical);
  if (!doc.is_object() || !doc.contains("unit")) return std::string();
  if (!doc["unit"].is_string()) return invalid(what, "calibration_json: \"unit\" is not a string");
  const std::string unit = doc["unit"].get<std::string>();
  if (Status s = validate_unit_serial(unit, what); !s.ok()) return s.error();
  return unit;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Value types

Status validate_seat_id(std::string_view seat_id) {
  const auto bad = [&](std::string_view why) {
    return Error{ErrorCode::kInvalidArgument,
                 "seat id " + in_quotes(seat_id) + ": " + std::string(why) +
                     " (expected a row 1..999 and a letter A..K, e.g. 12C)"};
  };
  if (seat_id.size() < 2 || seat_id.size() > 4) return bad("wrong length");
  const char letter = seat_id.back();
  if (letter < 'A' || letter > 'K') {
    if (letter >= 'a' && letter <= 'k') return bad("the letter must be upper case");
    return bad("the last character must be a letter A..K");
  }
  const std::string_view row = seat_id.substr(0, seat_id.size() - 1);
  for (char c : row) {
    if (c < '0' || c > '9') return bad("the row must be digits");
  }
  if (row.front() == '0') return bad("the row must not start with 0");
  return {};
}

std::string_view to_string(MaintenanceKind kind) {
  switch (kind) {
    case MaintenanceKind::kPrecondition:
      return "precondition";
    case MaintenanceKind::kNormalize:
      return "normalize";
    case MaintenanceKind::kRecalibrate:
      return "recalibrate";
    case MaintenanceKind::kZeroCheck:
      return "zero_check";
    case MaintenanceKind::kFault:
      return "fault";
    case MaintenanceKind::kFinding:
      return "finding";
  }
  return "unknown";
}

Result<MaintenanceKind> parse_maintenance_kind(std::string_view text) {
  for (MaintenanceKind kind :
       {MaintenanceKind::kPrecondition, MaintenanceKind::kNormalize, MaintenanceKind::kRecalibrate,
        MaintenanceKind::kZeroCheck, MaintenanceKind::kFault, MaintenanceKind::kFinding}) {
    if (text == to_string(kind)) return kind;
  }
  return Error{ErrorCode::kInvalidArgument,
               "maintenance kind " + in_quotes(text) +
                   ": expected precondition, normalize, recalibrate, zero_check, fault or finding"};
}

std::string_view to_string(IdealModel model) {
  return model == IdealModel::kZenk ? "zenk" : "mergl";
}

Result<IdealModel> parse_ideal_model(std::string_view text) {
  if (text == "zenk") return IdealModel::kZenk;
  if (text == "mergl") return IdealModel::kMergl;
  return Error{ErrorCode::kInvalidArgument,
               "ideal model " + in_quotes(text) + ": expected zenk or mergl"};
}

std::string_view to_string(InsertOutcome outcome) {
  return outcome == InsertOutcome::kInserted ? "inserted" : "duplicate";
}

std::string_view to_string(ProfileWrite write) {
  switch (write) {
    case ProfileWrite::kInserted:
      return "inserted";
    case ProfileWrite::kUpdated:
      return "updated";
    case ProfileWrite::kKeptNewer:
      return "kept_newer";
  }
  return "unknown";
}

bool StoredRecord::same_content(const StoredRecord& other) const {
  return record_id == other.record_id && seat_id == other.seat_id && kind == other.kind &&
         started_ms == other.started_ms && finished_ms == other.finished_ms &&
         passed == other.passed && summary == other.summary && details_json == other.details_json &&
         duration_ms == other.duration_ms;
}

namespace {

// The first field in which a resend differs from the stored row, for the kConflict message.
std::string first_difference(const StoredRecord& stored, const StoredRecord& fresh) {
  const auto num = [](std::string_view field, std::int64_t a, std::int64_t b) {
    return std::string(field) + " " + std::to_string(a) + " stored, " + std::to_string(b) +
           " resent";
  };
  const auto text = [](std::string_view field, std::string_view a, std::string_view b) {
    return std::string(field) + " " + in_quotes(a) + " stored, " + in_quotes(b) + " resent";
  };
  if (stored.seat_id != fresh.seat_id) return text("seat_id", stored.seat_id, fresh.seat_id);
  if (stored.kind != fresh.kind) return text("kind", to_string(stored.kind), to_string(fresh.kind));
  if (stored.started_ms != fresh.started_ms) {
    return num("started_ms", stored.started_ms, fresh.started_ms);
  }
  if (stored.finished_ms != fresh.finished_ms) {
    return num("finished_ms", stored.finished_ms, fresh.finished_ms);
  }
  if (stored.passed != fresh.passed) return num("passed", stored.passed, fresh.passed);
  if (stored.summary != fresh.summary) return text("summary", stored.summary, fresh.summary);
  if (stored.duration_ms != fresh.duration_ms) {
    return num("duration_ms", stored.duration_ms, fresh.duration_ms);
  }
  return "details_json differs";
}

// ---------------------------------------------------------------------------------------------
// SQL. Every text here is fixed; values only travel as bound parameters.

constexpr std::string_view kUpsertSeat = R"sql(
INSERT INTO seats (seat_id, mat_name, first_seen_ms, last_seen_ms) VALUES (?1, ?2, ?3, ?3)
ON CONFLICT (seat_id) DO UPDATE SET
  mat_name = CASE WHEN excluded.last_seen_ms >= seats.last_seen_ms
                  THEN excluded.mat_name ELSE seats.mat_name END,
  first_seen_ms = min(seats.first_seen_ms, excluded.first_seen_ms),
  last_seen_ms = max(seats.last_seen_ms, excluded.last_seen_ms))sql";

constexpr std::string_view kSelectSeat =
    "SELECT seat_id, mat_name, first_seen_ms, last_seen_ms FROM seats WHERE seat_id = ?1";

constexpr std::string_view kSelectSeats = R"sql(
SELECT seat_id, mat_name, first_seen_ms, last_seen_ms FROM seats
ORDER BY CAST(substr(seat_id, 1, length(seat_id) - 1) AS INTEGER), substr(seat_id, -1))sql";

constexpr std::string_view kDeleteProfile = "DELETE FROM profiles WHERE passenger_id = ?1";

constexpr std::string_view kSelectProfile = R"sql(
SELECT passenger_id, ideal_model, lumbar_preference, learned_settings_json, updated_ms
FROM profiles WHERE passenger_id = ?1)sql";

constexpr std::string_view kInsertProfile = R"sql(
INSERT INTO profiles (passenger_id, ideal_model, lumbar_preference, learned_settings_json,
                      updated_ms)
VALUES (?1, ?2, ?3, ?4, ?5))sql";

constexpr std::string_view kUpdateProfile = R"sql(
UPDATE profiles SET ideal_model = ?2, lumbar_preference = ?3, learned_settings_json = ?4,
                    updated_ms = ?5
WHERE passenger_id = ?1)sql";

constexpr std::string_view kInsertRecord = R"sql(
INSERT INTO maintenance_records (record_id, seat_id, kind, started_ms, finished_ms, passed,
                                 summary, details_json, duration_ms, received_ms)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)
ON CONFLICT (record_id) DO NOTHING)sql";

constexpr std::string_view kSelectRecord = R"sql(
SELECT record_id, seat_id, kind, started_ms, finished_ms, passed, summary, details_json,
       duration_ms, received_ms
FROM maintenance_records WHERE record_id = ?1)sql";

// One statement for every combination of filters: an unset filter is bound as NULL.
constexpr std::string_view kSelectHistory = R"sql(
SELECT record_id, seat_id, kind, started_ms, finished_ms, passed, summary, details_json,
       duration_ms, received_ms
FROM maintenance_records
WHERE (?1 IS NULL OR seat_id = ?1) AND (?2 IS NULL OR kind = ?2)
  AND (?3 IS NULL OR started_ms >= ?3) AND (?4 IS NULL OR started_ms < ?4)
ORDER BY started_ms, record_id
LIMIT ?5)sql";

constexpr std::string_view kSelectDue = R"sql(
WITH routine (position, kind) AS (
  VALUES (1, 'precondition'), (2, 'normalize'), (3, 'recalibrate'), (4, 'zero_check')),
last AS (
  SELECT s.seat_id AS seat_id, r.position AS position, r.kind AS kind,
         (SELECT max(m.finished_ms) FROM maintenance_records AS m
          WHERE m.seat_id = s.seat_id AND m.kind = r.kind AND m.passed = 1) AS last_ms
  FROM seats AS s CROSS JOIN routine AS r)
SELECT seat_id, kind, last_ms FROM last
WHERE last_ms IS NULL OR last_ms < ?1
ORDER BY CAST(substr(seat_id, 1, length(seat_id) - 1) AS INTEGER), substr(seat_id, -1),
         position)sql";

constexpr std::string_view kSelectCalibrationBySetId = R"sql(
SELECT set_id, seat_id, format_version, mat_name, created_ms, calibration_json, version,
       received_ms, unit_serial
FROM calibration_sets WHERE set_id = ?1)sql";

constexpr std::string_view kNextCalibrationVersion =
    "SELECT coalesce(max(version), 0) + 1 FROM calibration_sets WHERE seat_id = ?1";

constexpr std::string_view kInsertCalibration = R"sql(
INSERT INTO calibration_sets (set_id, seat_id, version, format_version, mat_name, created_ms,
                              received_ms, calibration_json, unit_serial)
VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9))sql";

constexpr std::string_view kSelectLatestUnitCalibration = R"sql(
SELECT set_id, seat_id, format_version, mat_name, created_ms, calibration_json, version,
       received_ms, unit_serial
FROM calibration_sets WHERE unit_serial = ?1 ORDER BY received_ms DESC, rowid DESC LIMIT 1)sql";

constexpr std::string_view kSelectOpenInstallations = R"sql(
SELECT installation_id, unit_serial, seat_id, from_ms, to_ms FROM seat_installations
WHERE to_ms IS NULL AND (seat_id = ?1 OR unit_serial = ?2))sql";

constexpr std::string_view kEndInstallation =
    "UPDATE seat_installations SET to_ms = max(?2, from_ms) WHERE installation_id = ?1";

constexpr std::string_view kInsertInstallation = R"sql(
INSERT INTO seat_installations (unit_serial, seat_id, from_ms) VALUES (?1, ?2, ?3))sql";

constexpr std::string_view kSelectCurrentInstallations = R"sql(
SELECT installation_id, unit_serial, seat_id, from_ms, to_ms FROM seat_installations
WHERE to_ms IS NULL
ORDER BY CAST(substr(seat_id, 1, length(seat_id) - 1) AS INTEGER), substr(seat_id, -1))sql";

constexpr std::string_view kSelectUnitHistory = R"sql(
SELECT installation_id, unit_serial, seat_id, from_ms, to_ms FROM seat_installations
WHERE unit_serial = ?1 ORDER BY from_ms, installation_id)sql";

constexpr std::string_view kSelectLatestCalibration = R"sql(
SELECT set_id, seat_id, format_version, mat_name, created_ms, calibration_json, version,
       received_ms, unit_serial
FROM calibration_sets WHERE seat_id = ?1 ORDER BY version DESC LIMIT 1)sql";

constexpr std::string_view kSelectCalibration = R"sql(
SELECT set_id, seat_id, format_version, mat_name, created_ms, calibration_json, version,
       received_ms, unit_serial
FROM calibration_sets WHERE seat_id = ?1 AND version = ?2)sql";

constexpr std::string_view kSelectCalibrationVersions = R"sql(
SELECT version, set_id, format_version, mat_name, created_ms, received_ms, unit_serial
FROM calibration_sets WHERE seat_id = ?1 ORDER BY version)sql";

constexpr std::string_view kInsertAudit = R"sql(
INSERT INTO audit_log (time_ms, actor, kind, seat_id, detail) VALUES (?1, ?2, ?3, ?4, ?5))sql";

constexpr std::string_view kSelectAudit = R"sql(
SELECT audit_id, time_ms, actor, kind, seat_id, detail FROM audit_log
WHERE (?1 IS NULL OR seat_id = ?1) AND (?2 IS NULL OR kind = ?2)
  AND (?3 IS NULL OR time_ms >= ?3) AND (?4 IS NULL OR time_ms < ?4)
ORDER BY time_ms, audit_id
LIMIT ?5)sql";

Seat read_seat(const Statement& row) {
  return Seat{row.column_text(0), row.column_text(1), row.column_int64(2), row.column_int64(3)};
}

Result<StoredRecord> read_record(const Statement& row, const std::string& path) {
  StoredRecord record;
  record.record_id = row.column_text(0);
  record.seat_id = row.column_text(1);
  Result<MaintenanceKind> kind = parse_maintenance_kind(row.column_text(2));
  if (!kind.ok()) {
    return Error{ErrorCode::kCorrupt, "record " + in_quotes(record.record_id) + " in " + path +
                                          ": " + kind.error().message};
  }
  record.kind = *kind;
  record.started_ms = row.column_int64(3);
  record.finished_ms = row.column_int64(4);
  record.passed = row.column_bool(5);
  record.summary = row.column_text(6);
  record.details_json = row.column_text(7);
  record.duration_ms = row.column_int64(8);
  record.received_ms = row.column_int64(9);
  return record;
}

StoredCalibrationSet read_calibration(const Statement& row) {
  StoredCalibrationSet set;
  set.set_id = row.column_text(0);
  set.seat_id = row.column_text(1);
  set.format_version = static_cast<int>(row.column_int64(2));
  set.mat_name = row.column_text(3);
  set.created_ms = row.column_int64(4);
  set.calibration_json = row.column_text(5);
  set.version = static_cast<int>(row.column_int64(6));
  set.received_ms = row.column_int64(7);
  set.unit_serial = row.column_text(8);
  return set;
}

Installation read_installation(const Statement& row) {
  return Installation{row.column_int64(0), row.column_text(1), row.column_text(2),
                      row.column_int64(3), row.column_optional_int64(4)};
}

bool same_calibration_content(const StoredCalibrationSet& a, const StoredCalibrationSet& b) {
  return a.set_id == b.set_id && a.seat_id == b.seat_id && a.format_version == b.format_version &&
         a.mat_name == b.mat_name && a.created_ms == b.created_ms &&
         a.calibration_json == b.calibration_json;
}

// Steps a single-row query: the row, or kNotFound with `what`.
template <typename T, typename Read>
Result<T> one_row(Statement& stmt, const std::string& what, const std::string& path, Read read) {
  Result<bool> row = stmt.step();
  if (!row.ok()) return with_context(row.error(), what);
  if (!*row) return Error{ErrorCode::kNotFound, what + ": not found in " + path};
  return read(stmt);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CabinStore

Result<CabinStore> CabinStore::open(const std::string& path, const StoreOptions& options) {
  Result<Database> db = Database::open(path, options.database);
  if (!db.ok()) return db.error();
  if (options.database.read_only) {
    if (Status s = check_schema_version(*db); !s.ok()) return s.error();
  } else {
    if (Status s = migrate(*db); !s.ok()) return s.error();
  }
  std::function<std::int64_t()> clock = options.now_ms ? options.now_ms : system_now_ms;
  return CabinStore(std::move(*db), std::move(clock));
}

// Seats ------------------------------------------------------------------------------------------

Status CabinStore::upsert_seat(std::string_view seat_id, std::string_view mat_name,
                               std::int64_t seen_ms) {
  if (Status s = validate_seat_id(seat_id); !s.ok()) return s;
  const std::string what = "upsert seat " + std::string(seat_id);
  Result<CachedStatement> stmt = db_.cached(kUpsertSeat);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, seat_id).bind(2, mat_name).bind(3, seen_ms);
  if (Status s = (*stmt)->run(); !s.ok()) return with_context(s.error(), what);
  return {};
}

Result<Seat> CabinStore::seat(std::string_view seat_id) {
  if (Status s = validate_seat_id(seat_id); !s.ok()) return s;
  const std::string what = "seat " + std::string(seat_id);
  Result<CachedStatement> stmt = db_.cached(kSelectSeat);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, seat_id);
  return one_row<Seat>(**stmt, what, path(), read_seat);
}

Result<std::vector<Seat>> CabinStore::seats() {
  Result<CachedStatement> stmt = db_.cached(kSelectSeats);
  if (!stmt.ok()) return with_context(stmt.error(), "list seats");
  std::vector<Seat> out;
  while (true) {
    Result<bool> row = (*stmt)->step();
    if (!row.ok()) return with_context(row.error(), "list seats");
    if (!*row) return out;
    out.push_back(read_seat(**stmt));
  }
}

// Profiles ---------------------------------------------------------------------------------------

Result<ProfileWrite> CabinStore::put_profile(const Profile& profile) {
  const std::string what = "put profile " + in_quotes(profile.passenger_id);
  if (Status s = validate_id(profile.passenger_id, "passenger_id", what); !s.ok()) return s;
  if (!(profile.lumbar_preference >= -1.0 && profile.lumbar_preference <= 1.0)) {
    return invalid(
        what, "lumbar_preference " + std::to_string(profile.lumbar_preference) + " is not -1..1");
  }
  Result<std::string> learned =
      canonical_json(profile.learned_settings_json, "learned_settings_json", what);
  if (!learned.ok()) return learned.error();

  Result<Transaction> txn = Transaction::begin(db_);
  if (!txn.ok()) return with_context(txn.error(), what);
  ProfileWrite write = ProfileWrite::kInserted;
  {
    Result<CachedStatement> stored = db_.cached(kSelectProfile);
    if (!stored.ok()) return with_context(stored.error(), what);
    (*stored)->bind(1, profile.passenger_id);
    Result<bool> row = (*stored)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (*row) {
      if (profile.updated_ms < (*stored)->column_int64(4)) return ProfileWrite::kKeptNewer;
      write = ProfileWrite::kUpdated;
    }
  }
  Result<CachedStatement> stmt =
      db_.cached(write == ProfileWrite::kInserted ? kInsertProfile : kUpdateProfile);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)
      ->bind(1, profile.passenger_id)
      .bind(2, to_string(profile.ideal_model))
      .bind(3, profile.lumbar_preference)
      .bind(4, *learned)
      .bind(5, profile.updated_ms);
  if (Status s = (*stmt)->run(); !s.ok()) return with_context(s.error(), what);
  if (Status s = txn->commit(); !s.ok()) return with_context(s.error(), what);
  return write;
}

Result<Profile> CabinStore::profile(std::string_view passenger_id) {
  const std::string what = "profile " + in_quotes(passenger_id);
  if (Status s = validate_id(passenger_id, "passenger_id", what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kSelectProfile);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, passenger_id);
  Result<bool> row = (*stmt)->step();
  if (!row.ok()) return with_context(row.error(), what);
  if (!*row) return Error{ErrorCode::kNotFound, what + ": not found in " + path()};
  Result<IdealModel> model = parse_ideal_model((*stmt)->column_text(1));
  if (!model.ok()) return Error{ErrorCode::kCorrupt, what + ": " + model.error().message};
  return Profile{(*stmt)->column_text(0), *model, (*stmt)->column_double(2),
                 (*stmt)->column_text(3), (*stmt)->column_int64(4)};
}

Result<bool> CabinStore::erase_profile(std::string_view passenger_id) {
  const std::string what = "erase profile " + in_quotes(passenger_id);
  if (Status s = validate_id(passenger_id, "passenger_id", what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kDeleteProfile);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, passenger_id);
  if (Status s = (*stmt)->run(); !s.ok()) return with_context(s.error(), what);
  return db_.changes() == 1;
}

// Maintenance ------------------------------------------------------------------------------------

Result<InsertOutcome> CabinStore::record_maintenance(const StoredRecord& record) {
  const std::string what = "record maintenance " + in_quotes(record.record_id);
  if (Status s = validate_id(record.record_id, "record_id", what); !s.ok()) return s;
  if (Status s = validate_seat_id(record.seat_id); !s.ok()) return with_context(s.error(), what);
  if (record.finished_ms < record.started_ms) {
    return invalid(what, "finished_ms " + std::to_string(record.finished_ms) +
                             " is before started_ms " + std::to_string(record.started_ms));
  }
  if (record.duration_ms < 0) {
    return invalid(what, "duration_ms " + std::to_string(record.duration_ms) + " is negative");
  }
  Result<std::string> details = canonical_json(record.details_json, "details_json", what);
  if (!details.ok()) return details.error();
  StoredRecord fresh = record;
  fresh.details_json = *details;

  Result<Transaction> txn = Transaction::begin(db_);
  if (!txn.ok()) return with_context(txn.error(), what);
  {
    Result<CachedStatement> insert = db_.cached(kInsertRecord);
    if (!insert.ok()) return with_context(insert.error(), what);
    (*insert)
        ->bind(1, fresh.record_id)
        .bind(2, fresh.seat_id)
        .bind(3, to_string(fresh.kind))
        .bind(4, fresh.started_ms)
        .bind(5, fresh.finished_ms)
        .bind(6, fresh.passed)
        .bind(7, fresh.summary)
        .bind(8, fresh.details_json)
        .bind(9, fresh.duration_ms)
        .bind(10, now_ms_());
    if (Status s = (*insert)->run(); !s.ok()) {
      if (s.code() == ErrorCode::kConstraint) {
        Result<Seat> known = seat(fresh.seat_id);
        if (!known.ok() && known.code() == ErrorCode::kNotFound) {
          return with_context(s.error(), what + ": seat " + fresh.seat_id +
                                             " is not registered (upsert_seat first)");
        }
      }
      return with_context(s.error(), what);
    }
  }
  if (db_.changes() == 1) {
    if (Status s = txn->commit(); !s.ok()) return with_context(s.error(), what);
    return InsertOutcome::kInserted;
  }
  // The id is already stored: a resend (duplicate) or a different record (conflict).
  Result<StoredRecord> stored = maintenance_record(fresh.record_id);
  if (!stored.ok()) return with_context(stored.error(), what);
  if (stored->same_content(fresh)) return InsertOutcome::kDuplicate;
  return Error{ErrorCode::kConflict,
               what + " in " + path() + ": the id is stored with different content (" +
                   first_difference(*stored, fresh) + "); the stored record is kept"};
}

Result<StoredRecord> CabinStore::maintenance_record(std::string_view record_id) {
  const std::string what = "maintenance record " + in_quotes(record_id);
  Result<CachedStatement> stmt = db_.cached(kSelectRecord);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, record_id);
  Result<bool> row = (*stmt)->step();
  if (!row.ok()) return with_context(row.error(), what);
  if (!*row) return Error{ErrorCode::kNotFound, what + ": not found in " + path()};
  return read_record(**stmt, path());
}

Result<std::vector<StoredRecord>> CabinStore::history(const HistoryFilter& filter) {
  const std::string what = "maintenance history";
  if (filter.seat_id) {
    if (Status s = validate_seat_id(*filter.seat_id); !s.ok()) return with_context(s.error(), what);
  }
  if (Status s = validate_limit(filter.limit, what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kSelectHistory);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  std::optional<std::string_view> kind;
  if (filter.kind) kind = to_string(*filter.kind);
  (*stmt)
      ->bind(1, filter.seat_id)
      .bind(2, kind)
      .bind(3, filter.since_ms)
      .bind(4, filter.until_ms)
      .bind(5, filter.limit);
  std::vector<StoredRecord> out;
  while (true) {
    Result<bool> row = (*stmt)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (!*row) return out;
    Result<StoredRecord> record = read_record(**stmt, path());
    if (!record.ok()) return record.error();
    out.push_back(std::move(*record));
  }
}

Result<std::vector<DueItem>> CabinStore::due(std::int64_t now_ms, std::int64_t max_age_ms) {
  const std::string what = "due maintenance";
  if (max_age_ms < 0) {
    return invalid(what, "max_age_ms " + std::to_string(max_age_ms) + " is negative");
  }
  const std::int64_t cutoff = now_ms >= std::numeric_limits<std::int64_t>::min() + max_age_ms
                                  ? now_ms - max_age_ms
                                  : std::numeric_limits<std::int64_t>::min();
  Result<CachedStatement> stmt = db_.cached(kSelectDue);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, cutoff);
  std::vector<DueItem> out;
  while (true) {
    Result<bool> row = (*stmt)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (!*row) return out;
    Result<MaintenanceKind> kind = parse_maintenance_kind((*stmt)->column_text(1));
    if (!kind.ok()) return Error{ErrorCode::kInternal, what + ": " + kind.error().message};
    out.push_back(DueItem{(*stmt)->column_text(0), *kind, (*stmt)->column_optional_int64(2)});
  }
}

// Calibration sets -------------------------------------------------------------------------------

Result<CalibrationSaved> CabinStore::save_calibration(const StoredCalibrationSet& set) {
  const std::string what = "save calibration set " + in_quotes(set.set_id);
  if (Status s = validate_id(set.set_id, "set_id", what); !s.ok()) return s;
  if (Status s = validate_seat_id(set.seat_id); !s.ok()) return with_context(s.error(), what);
  if (set.format_version < 1) {
    return invalid(what,
                   "format_version " + std::to_string(set.format_version) + " must be 1 or more");
  }
  Result<std::string> blob = canonical_json(set.calibration_json, "calibration_json", what);
  if (!blob.ok()) return blob.error();
  StoredCalibrationSet fresh = set;
  fresh.calibration_json = *blob;
  Result<std::string> unit = document_unit(fresh.calibration_json, what);
  if (!unit.ok()) return unit.error();
  fresh.unit_serial = *unit;

  Result<Transaction> txn = Transaction::begin(db_);
  if (!txn.ok()) return with_context(txn.error(), what);
  {
    Result<CachedStatement> stored = db_.cached(kSelectCalibrationBySetId);
    if (!stored.ok()) return with_context(stored.error(), what);
    (*stored)->bind(1, fresh.set_id);
    Result<bool> row = (*stored)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (*row) {
      const StoredCalibrationSet existing = read_calibration(**stored);
      if (same_calibration_content(existing, fresh)) {
        return CalibrationSaved{InsertOutcome::kDuplicate, existing.version};
      }
      return Error{ErrorCode::kConflict, what + " in " + path() + ": the id is stored (seat " +
                                             existing.seat_id + " version " +
                                             std::to_string(existing.version) +
                                             ") with different content; the stored set is kept"};
    }
  }
  int version = 0;
  {
    Result<CachedStatement> next = db_.cached(kNextCalibrationVersion);
    if (!next.ok()) return with_context(next.error(), what);
    (*next)->bind(1, fresh.seat_id);
    Result<bool> row = (*next)->step();
    if (!row.ok()) return with_context(row.error(), what);
    version = static_cast<int>((*next)->column_int64(0));
  }
  Result<CachedStatement> insert = db_.cached(kInsertCalibration);
  if (!insert.ok()) return with_context(insert.error(), what);
  (*insert)
      ->bind(1, fresh.set_id)
      .bind(2, fresh.seat_id)
      .bind(3, version)
      .bind(4, fresh.format_version)
      .bind(5, fresh.mat_name)
      .bind(6, fresh.created_ms)
      .bind(7, now_ms_())
      .bind(8, fresh.calibration_json)
      .bind(9, fresh.unit_serial);
  if (Status s = (*insert)->run(); !s.ok()) {
    if (s.code() == ErrorCode::kConstraint) {
      Result<Seat> known = seat(fresh.seat_id);
      if (!known.ok() && known.code() == ErrorCode::kNotFound) {
        return with_context(
            s.error(), what + ": seat " + fresh.seat_id + " is not registered (upsert_seat first)");
      }
    }
    return with_context(s.error(), what);
  }
  if (Status s = txn->commit(); !s.ok()) return with_context(s.error(), what);
  return CalibrationSaved{InsertOutcome::kInserted, version};
}

Result<StoredCalibrationSet> CabinStore::latest_calibration(std::string_view seat_id) {
  if (Status s = validate_seat_id(seat_id); !s.ok()) return s;
  const std::string what = "latest calibration set of seat " + std::string(seat_id);
  Result<CachedStatement> stmt = db_.cached(kSelectLatestCalibration);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, seat_id);
  return one_row<StoredCalibrationSet>(**stmt, what, path(), read_calibration);
}

Result<StoredCalibrationSet> CabinStore::calibration(std::string_view seat_id, int version) {
  if (Status s = validate_seat_id(seat_id); !s.ok()) return s;
  const std::string what =
      "calibration set version " + std::to_string(version) + " of seat " + std::string(seat_id);
  Result<CachedStatement> stmt = db_.cached(kSelectCalibration);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, seat_id).bind(2, version);
  return one_row<StoredCalibrationSet>(**stmt, what, path(), read_calibration);
}

Result<std::vector<CalibrationVersion>> CabinStore::calibration_versions(std::string_view seat_id) {
  if (Status s = validate_seat_id(seat_id); !s.ok()) return s;
  const std::string what = "calibration versions of seat " + std::string(seat_id);
  Result<CachedStatement> stmt = db_.cached(kSelectCalibrationVersions);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, seat_id);
  std::vector<CalibrationVersion> out;
  while (true) {
    Result<bool> row = (*stmt)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (!*row) return out;
    const Statement& r = **stmt;
    out.push_back(CalibrationVersion{static_cast<int>(r.column_int64(0)), r.column_text(1),
                                     static_cast<int>(r.column_int64(2)), r.column_text(3),
                                     r.column_int64(4), r.column_int64(5), r.column_text(6)});
  }
}

Result<StoredCalibrationSet> CabinStore::latest_unit_calibration(std::string_view unit_serial) {
  const std::string what = "latest calibration set of unit " + std::string(unit_serial);
  if (Status s = validate_unit_serial(unit_serial, what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kSelectLatestUnitCalibration);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, unit_serial);
  return one_row<StoredCalibrationSet>(**stmt, what, path(), read_calibration);
}

// Seat units ------------------------------------------------------------------------------------

namespace {

// Every row of an installations query.
Result<std::vector<Installation>> installation_rows(Statement& stmt, const std::string& what) {
  std::vector<Installation> out;
  while (true) {
    Result<bool> row = stmt.step();
    if (!row.ok()) return with_context(row.error(), what);
    if (!*row) return out;
    out.push_back(read_installation(stmt));
  }
}

}  // namespace

Result<InstallChange> CabinStore::install_unit(std::string_view seat_id,
                                               std::string_view unit_serial, std::int64_t at_ms) {
  const std::string what =
      "install unit " + std::string(unit_serial) + " at seat " + std::string(seat_id);
  if (Status s = validate_seat_id(seat_id); !s.ok()) return with_context(s.error(), what);
  if (Status s = validate_unit_serial(unit_serial, what); !s.ok()) return s;
  Result<Transaction> txn = Transaction::begin(db_);
  if (!txn.ok()) return with_context(txn.error(), what);
  InstallChange change;
  {
    Result<CachedStatement> open = db_.cached(kSelectOpenInstallations);
    if (!open.ok()) return with_context(open.error(), what);
    (*open)->bind(1, seat_id).bind(2, unit_serial);
    Result<std::vector<Installation>> rows = installation_rows(**open, what);
    if (!rows.ok()) return rows.error();
    for (Installation& row : *rows) {
      if (row.seat_id == seat_id && row.unit_serial == unit_serial) {
        change.installed = row;
        return change;  // already there: nothing to write
      }
      change.ended.push_back(std::move(row));
    }
  }
  for (Installation& ended : change.ended) {
    Result<CachedStatement> end = db_.cached(kEndInstallation);
    if (!end.ok()) return with_context(end.error(), what);
    (*end)->bind(1, ended.installation_id).bind(2, at_ms);
    if (Status s = (*end)->run(); !s.ok()) return with_context(s.error(), what);
    ended.to_ms = std::max(at_ms, ended.from_ms);
  }
  Result<CachedStatement> insert = db_.cached(kInsertInstallation);
  if (!insert.ok()) return with_context(insert.error(), what);
  (*insert)->bind(1, unit_serial).bind(2, seat_id).bind(3, at_ms);
  if (Status s = (*insert)->run(); !s.ok()) {
    if (s.code() == ErrorCode::kConstraint) {
      Result<Seat> known = seat(seat_id);
      if (!known.ok() && known.code() == ErrorCode::kNotFound) {
        return with_context(s.error(), what + ": seat " + std::string(seat_id) +
                                           " is not registered (upsert_seat first)");
      }
    }
    return with_context(s.error(), what);
  }
  change.changed = true;
  change.installed = Installation{db_.last_insert_rowid(), std::string(unit_serial),
                                  std::string(seat_id), at_ms, std::nullopt};
  if (Status s = txn->commit(); !s.ok()) return with_context(s.error(), what);
  return change;
}

Result<std::vector<Installation>> CabinStore::current_installations() {
  const std::string what = "current seat-unit installations";
  Result<CachedStatement> stmt = db_.cached(kSelectCurrentInstallations);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  return installation_rows(**stmt, what);
}

Result<std::vector<Installation>> CabinStore::unit_history(std::string_view unit_serial) {
  const std::string what = "installations of unit " + std::string(unit_serial);
  if (Status s = validate_unit_serial(unit_serial, what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kSelectUnitHistory);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)->bind(1, unit_serial);
  return installation_rows(**stmt, what);
}

// Audit ------------------------------------------------------------------------------------------

namespace {

Status validate_audit_kind(std::string_view kind, const std::string& what) {
  bool ok = !kind.empty() && kind.size() <= kMaxAuditKindBytes;
  for (char c : kind) ok = ok && ((c >= 'a' && c <= 'z') || c == '_');
  if (!ok) {
    return invalid(what, "kind " + in_quotes(kind) + " must be 1.." +
                             std::to_string(kMaxAuditKindBytes) + " of a..z and _");
  }
  return {};
}

}  // namespace

Result<std::int64_t> CabinStore::append_audit(const AuditEntry& entry) {
  const std::string what = "append audit entry";
  if (Status s = validate_id(entry.actor, "actor", what); !s.ok()) return s;
  if (Status s = validate_audit_kind(entry.kind, what); !s.ok()) return s;
  if (entry.seat_id) {
    if (Status s = validate_seat_id(*entry.seat_id); !s.ok()) return with_context(s.error(), what);
  }
  Result<CachedStatement> stmt = db_.cached(kInsertAudit);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)
      ->bind(1, entry.time_ms)
      .bind(2, entry.actor)
      .bind(3, entry.kind)
      .bind(4, entry.seat_id)
      .bind(5, entry.detail);
  if (Status s = (*stmt)->run(); !s.ok()) return with_context(s.error(), what);
  return db_.last_insert_rowid();
}

Result<std::vector<AuditEntry>> CabinStore::audit(const AuditFilter& filter) {
  const std::string what = "audit log";
  if (filter.seat_id) {
    if (Status s = validate_seat_id(*filter.seat_id); !s.ok()) return with_context(s.error(), what);
  }
  if (filter.kind) {
    if (Status s = validate_audit_kind(*filter.kind, what); !s.ok()) return s;
  }
  if (Status s = validate_limit(filter.limit, what); !s.ok()) return s;
  Result<CachedStatement> stmt = db_.cached(kSelectAudit);
  if (!stmt.ok()) return with_context(stmt.error(), what);
  (*stmt)
      ->bind(1, filter.seat_id)
      .bind(2, filter.kind)
      .bind(3, filter.since_ms)
      .bind(4, filter.until_ms)
      .bind(5, filter.limit);
  std::vector<AuditEntry> out;
  while (true) {
    Result<bool> row = (*stmt)->step();
    if (!row.ok()) return with_context(row.error(), what);
    if (!*row) return out;
    const Statement& r = **stmt;
    out.push_back(AuditEntry{r.column_int64(0), r.column_int64(1), r.column_text(2),
                             r.column_text(3), r.column_optional_text(4), r.column_text(5)});
  }
}

}  // namespace storage
