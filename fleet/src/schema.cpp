#include "fleet/schema.hpp"

#include <array>
#include <string>

namespace fleet {

namespace {

// Every item table holds facts as the aircraft sent them: rows are never updated or deleted
// (fleet_items_are_facts), and a resend with other content goes to ingest_conflicts. Each item
// row keeps the batch it first came in and when (received_ms, the ground's clock).
constexpr std::string_view kV1 = R"sql(
CREATE FUNCTION fleet_items_are_facts() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  RAISE EXCEPTION '% is append-only: an item is never overwritten', TG_TABLE_NAME
    USING ERRCODE = 'integrity_constraint_violation';
END $$;

CREATE TABLE aircraft (
  aircraft_id   text PRIMARY KEY CHECK (aircraft_id ~ '^[A-Z0-9-]{1,16}$'),
  first_seen_ms bigint NOT NULL
);

CREATE TABLE seat_positions (
  aircraft_id text NOT NULL REFERENCES aircraft,
  seat_id     text NOT NULL CHECK (seat_id ~ '^[1-9][0-9]{0,2}[A-K]$'),
  PRIMARY KEY (aircraft_id, seat_id)
);

CREATE TABLE seat_units (
  unit_serial   text PRIMARY KEY CHECK (length(unit_serial) BETWEEN 1 AND 128),
  first_seen_ms bigint NOT NULL
);

CREATE TABLE installations (
  installation_id text PRIMARY KEY CHECK (length(installation_id) BETWEEN 1 AND 128),
  unit_serial     text NOT NULL REFERENCES seat_units,
  aircraft_id     text NOT NULL,
  seat_id         text NOT NULL,
  from_ms         bigint NOT NULL,
  batch_seq       bigint NOT NULL,
  received_ms     bigint NOT NULL,
  FOREIGN KEY (aircraft_id, seat_id) REFERENCES seat_positions
);
CREATE INDEX installations_by_position ON installations (aircraft_id, seat_id, from_ms);
CREATE INDEX installations_by_unit ON installations (unit_serial, from_ms);

-- No foreign key to installations: a removal may arrive in a batch before its installation's.
CREATE TABLE removals (
  installation_id text PRIMARY KEY CHECK (length(installation_id) BETWEEN 1 AND 128),
  aircraft_id     text NOT NULL REFERENCES aircraft,
  to_ms           bigint NOT NULL,
  batch_seq       bigint NOT NULL,
  received_ms     bigint NOT NULL
);

CREATE VIEW installation_periods AS
  SELECT i.installation_id, i.unit_serial, i.aircraft_id, i.seat_id, i.from_ms, r.to_ms
  FROM installations AS i LEFT JOIN removals AS r USING (installation_id);

CREATE TABLE passengers (
  passenger_id  text PRIMARY KEY CHECK (length(passenger_id) BETWEEN 1 AND 128),
  first_seen_ms bigint NOT NULL
);

CREATE TABLE profile_contributions (
  passenger_id    text NOT NULL REFERENCES passengers,
  flight_id       text NOT NULL CHECK (length(flight_id) BETWEEN 1 AND 128),
  aircraft_id     text NOT NULL,
  seat_id         text NOT NULL,
  lower_kpa       double precision NOT NULL CHECK (lower_kpa BETWEEN 0 AND 200),
  upper_kpa       double precision NOT NULL CHECK (upper_kpa BETWEEN 0 AND 200),
  time_in_auto_ms bigint NOT NULL CHECK (time_in_auto_ms >= 0),
  recorded_ms     bigint NOT NULL,
  batch_seq       bigint NOT NULL,
  received_ms     bigint NOT NULL,
  PRIMARY KEY (passenger_id, flight_id),
  FOREIGN KEY (aircraft_id, seat_id) REFERENCES seat_positions
);

CREATE TABLE maintenance_records (
  record_id   text PRIMARY KEY CHECK (length(record_id) BETWEEN 1 AND 128),
  aircraft_id text NOT NULL,
  seat_id     text NOT NULL,
  kind        text NOT NULL CHECK (kind IN ('precondition', 'normalize', 'recalibrate',
                                            'zero_check', 'fault', 'finding')),
  started_ms  bigint NOT NULL,
  finished_ms bigint NOT NULL CHECK (finished_ms >= started_ms),
  passed      boolean NOT NULL,
  summary     text NOT NULL,
  details     jsonb NOT NULL,
  duration_ms bigint NOT NULL CHECK (duration_ms >= 0),
  batch_seq   bigint NOT NULL,
  received_ms bigint NOT NULL,
  FOREIGN KEY (aircraft_id, seat_id) REFERENCES seat_positions
);
CREATE INDEX maintenance_by_position ON maintenance_records (aircraft_id, seat_id, kind, finished_ms);

CREATE TABLE calibration_sets (
  set_id         text PRIMARY KEY CHECK (length(set_id) BETWEEN 1 AND 128),
  aircraft_id    text NOT NULL,
  seat_id        text NOT NULL,
  cabin_version  integer NOT NULL CHECK (cabin_version >= 1),
  format_version integer NOT NULL CHECK (format_version >= 1),
  mat_name       text NOT NULL,
  created_ms     bigint NOT NULL,
  calibration    jsonb NOT NULL,
  batch_seq      bigint NOT NULL,
  received_ms    bigint NOT NULL,
  FOREIGN KEY (aircraft_id, seat_id) REFERENCES seat_positions
);
CREATE INDEX calibration_by_position ON calibration_sets (aircraft_id, seat_id, created_ms);

-- The seat is optional and need not be a known position: a finding records what was said.
CREATE TABLE findings (
  finding_id  text PRIMARY KEY CHECK (length(finding_id) BETWEEN 1 AND 128),
  aircraft_id text NOT NULL REFERENCES aircraft,
  seat_id     text CHECK (seat_id ~ '^[1-9][0-9]{0,2}[A-K]$'),
  time_ms     bigint NOT NULL,
  code        text NOT NULL CHECK (code ~ '^[a-z_]{1,32}$'),
  detail      text NOT NULL,
  batch_seq   bigint NOT NULL,
  received_ms bigint NOT NULL
);
CREATE INDEX findings_by_time ON findings (aircraft_id, time_ms);

CREATE TABLE cabin_audit (
  aircraft_id    text NOT NULL REFERENCES aircraft,
  cabin_audit_id bigint NOT NULL CHECK (cabin_audit_id >= 1),
  time_ms        bigint NOT NULL,
  actor          text NOT NULL CHECK (length(actor) BETWEEN 1 AND 128),
  kind           text NOT NULL CHECK (kind ~ '^[a-z_]{1,32}$'),
  seat_id        text CHECK (seat_id ~ '^[1-9][0-9]{0,2}[A-K]$'),
  detail         text NOT NULL,
  batch_seq      bigint NOT NULL,
  received_ms    bigint NOT NULL,
  PRIMARY KEY (aircraft_id, cabin_audit_id)
);
CREATE INDEX cabin_audit_by_time ON cabin_audit (aircraft_id, time_ms);

-- Exactly once: one row per item ever accepted, keyed by its kind and its maker's id, with the
-- SHA-256 of its canonical content (fleet/content.hpp). aircraft_id has no foreign key: the
-- ingest registers the aircraft in the same transaction just before, and a per-row check would
-- cost a trigger call per item (9 ms per 1000 items measured, a quarter of the claim).
CREATE TABLE ingest_ledger (
  item_kind      text NOT NULL CHECK (item_kind IN ('record', 'calibration_set', 'finding',
                                                    'audit_row', 'contribution', 'installation',
                                                    'removal')),
  item_key       text NOT NULL CHECK (length(item_key) BETWEEN 1 AND 300),
  content_sha256 bytea NOT NULL CHECK (length(content_sha256) = 32),
  aircraft_id    text NOT NULL,
  batch_seq      bigint NOT NULL,
  received_ms    bigint NOT NULL,
  PRIMARY KEY (item_kind, item_key)
);

-- A resend with other content than the ledger's, kept for review once per distinct content.
CREATE TABLE ingest_conflicts (
  conflict_id      bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  item_kind        text NOT NULL,
  item_key         text NOT NULL,
  stored_sha256    bytea NOT NULL,
  received_sha256  bytea NOT NULL,
  received_content jsonb NOT NULL,
  aircraft_id      text NOT NULL REFERENCES aircraft,
  batch_seq        bigint NOT NULL,
  received_ms      bigint NOT NULL,
  UNIQUE (item_kind, item_key, received_sha256),
  FOREIGN KEY (item_kind, item_key) REFERENCES ingest_ledger
);

-- Each batch as first stored, and per aircraft the last confirmed one (fleet/sync.hpp).
CREATE TABLE ingest_batches (
  aircraft_id text NOT NULL REFERENCES aircraft,
  batch_seq   bigint NOT NULL CHECK (batch_seq >= 1),
  items       integer NOT NULL,
  inserted    integer NOT NULL,
  duplicates  integer NOT NULL,
  conflicts   integer NOT NULL,
  received_ms bigint NOT NULL,
  PRIMARY KEY (aircraft_id, batch_seq)
);

CREATE TABLE sync_state (
  aircraft_id   text PRIMARY KEY REFERENCES aircraft,
  confirmed_seq bigint NOT NULL CHECK (confirmed_seq >= 0),
  highest_seq   bigint NOT NULL CHECK (highest_seq >= confirmed_seq),
  updated_ms    bigint NOT NULL
);

CREATE TRIGGER installations_are_facts BEFORE UPDATE OR DELETE ON installations
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER removals_are_facts BEFORE UPDATE OR DELETE ON removals
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER contributions_are_facts BEFORE UPDATE OR DELETE ON profile_contributions
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER records_are_facts BEFORE UPDATE OR DELETE ON maintenance_records
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER calibration_sets_are_facts BEFORE UPDATE OR DELETE ON calibration_sets
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER findings_are_facts BEFORE UPDATE OR DELETE ON findings
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER cabin_audit_is_facts BEFORE UPDATE OR DELETE ON cabin_audit
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
CREATE TRIGGER ingest_ledger_is_facts BEFORE UPDATE OR DELETE ON ingest_ledger
  FOR EACH ROW EXECUTE FUNCTION fleet_items_are_facts();
)sql";

// A passenger's erasure (fleet-ctl forget): their contributions may now be deleted, the request
// is kept (the pseudonymous id only) with the aircraft that may still hold their profile. The
// ledger keeps the contributions' keys and hashes, so an aircraft's resend of one is a duplicate
// and is not stored again.
constexpr std::string_view kV2 = R"sql(
CREATE TABLE erasures (
  passenger_id text PRIMARY KEY REFERENCES passengers,
  requested_ms bigint NOT NULL
);
CREATE TABLE erasure_pending (
  passenger_id text NOT NULL REFERENCES erasures,
  aircraft_id  text NOT NULL REFERENCES aircraft,
  PRIMARY KEY (passenger_id, aircraft_id)
);
CREATE FUNCTION fleet_contributions_erasable() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  IF TG_OP = 'DELETE' AND EXISTS (SELECT 1 FROM erasures WHERE passenger_id = OLD.passenger_id)
  THEN
    RETURN OLD;
  END IF;
  RAISE EXCEPTION '% is append-only: an item is never overwritten', TG_TABLE_NAME
    USING ERRCODE = 'integrity_constraint_violation';
END $$;
DROP TRIGGER contributions_are_facts ON profile_contributions;
CREATE TRIGGER contributions_are_facts BEFORE UPDATE OR DELETE ON profile_contributions
  FOR EACH ROW EXECUTE FUNCTION fleet_contributions_erasable();
)sql";

// Erasures on board: an aircraft that erased a passenger's profile from its hub says so, and the
// pending row moves here, so the ground shows where it is done and where it is still to do.
constexpr std::string_view kV3 = R"sql(
CREATE TABLE erasure_done (
  passenger_id text NOT NULL REFERENCES erasures,
  aircraft_id  text NOT NULL REFERENCES aircraft,
  done_ms      bigint NOT NULL,
  PRIMARY KEY (passenger_id, aircraft_id)
);
)sql";

// Which aircraft a passenger's profile was brought down to (GET /v1/profiles, a manifest): that
// aircraft's hub may hold it too, so an erasure is pending there as well.
constexpr std::string_view kV4 = R"sql(
CREATE TABLE profile_deliveries (
  passenger_id text NOT NULL REFERENCES passengers,
  aircraft_id  text NOT NULL REFERENCES aircraft,
  first_ms     bigint NOT NULL,
  PRIMARY KEY (passenger_id, aircraft_id)
);
)sql";

// A unit's sets, found by the unit its document names (unit_calibrations_for: each sync of an
// aircraft with units from elsewhere), latest first, without reading every set of the fleet.
constexpr std::string_view kV5 = R"sql(
CREATE INDEX calibration_by_unit ON calibration_sets ((calibration ->> 'unit'), created_ms DESC);
)sql";

constexpr std::array kMigrations = {
    Migration{1, "aircraft, positions, units, items, ledger, conflicts, sync", kV1},
    Migration{2, "erasures: a passenger's contributions deleted on request", kV2},
    Migration{3, "erasures done on board, per aircraft", kV3},
    Migration{4, "profiles brought down, per aircraft", kV4},
    Migration{5, "calibration sets by the unit they name", kV5},
};

// pg_advisory_xact_lock's key: any constant that no other code on the database uses.
// client_min_messages: the second server's "already exists, skipping" is no news.
constexpr std::string_view kLockAndTable = R"sql(
SELECT pg_advisory_xact_lock(7215640012);
SET LOCAL client_min_messages = warning;
CREATE TABLE IF NOT EXISTS fleet_schema (
  version     integer PRIMARY KEY,
  description text NOT NULL,
  applied_at  timestamptz NOT NULL DEFAULT now()
);)sql";

constexpr std::string_view kSelectVersion = "SELECT coalesce(max(version), 0) FROM fleet_schema";
constexpr std::string_view kInsertVersion =
    "INSERT INTO fleet_schema (version, description) VALUES ($1, $2)";
constexpr std::string_view kTableExists = "SELECT to_regclass('fleet_schema') IS NOT NULL";

Error too_new(const pg::Connection& db, int found) {
  return Error{ErrorCode::kSchemaTooNew,
               db.where() + ": schema version " + std::to_string(found) +
                   " is newer than this build knows (" + std::to_string(latest_schema_version()) +
                   "); a newer fleet server migrated it, so this one leaves it untouched"};
}

}  // namespace

std::span<const Migration> migrations() { return kMigrations; }

int latest_schema_version() { return kMigrations.back().version; }

Result<int> schema_version(pg::Connection& db) {
  Result<pg::QueryResult> exists = db.run(kTableExists);
  if (!exists.ok()) return exists.error();
  if (!exists->boolean(0, 0)) return 0;
  Result<pg::QueryResult> found = db.run(kSelectVersion);
  if (!found.ok()) return found.error();
  return static_cast<int>(found->int64(0, 0));
}

Status migrate(pg::Connection& db, int target_version) {
  const int latest = latest_schema_version();
  if (target_version < 0) target_version = latest;
  if (target_version > latest) {
    return Error{ErrorCode::kInvalidArgument,
                 "migrate " + db.where() + ": target version " + std::to_string(target_version) +
                     " is beyond the latest, " + std::to_string(latest)};
  }
  for (const Migration& step : kMigrations) {
    if (step.version > target_version) break;
    Result<pg::Transaction> txn = pg::Transaction::begin(db);
    if (!txn.ok()) return txn.status();
    // Under the lock: another server may have migrated while this one waited for it.
    if (auto locked = db.exec(kLockAndTable, "migrate: lock"); !locked.ok()) {
      return locked.status();
    }
    Result<int> now = schema_version(db);
    if (!now.ok()) return now.status();
    if (*now > latest) return too_new(db, *now);
    if (*now >= step.version) continue;  // the destructor ends the read-only transaction
    const std::string operation = "migrate to schema v" + std::to_string(step.version) + " (" +
                                  std::string(step.description) + ")";
    if (auto done = db.exec(step.sql, operation); !done.ok()) return done.status();
    Result<pg::QueryResult> noted =
        db.run(kInsertVersion, {pg::param(step.version), std::string(step.description)});
    if (!noted.ok()) return noted.status();
    if (Status s = txn->commit(); !s.ok()) return s;
  }
  // A database newer than this build, already at or past every step above.
  Result<int> now = schema_version(db);
  if (!now.ok()) return now.status();
  if (*now > latest) return too_new(db, *now);
  return {};
}

}  // namespace fleet
