// What an aircraft's cabin sends to the ground, as values: the items of one ingest batch. Each
// item carries the id its maker gave it (the exactly-once key, docs/fleet.md "Exactly once");
// everything else in it is its content, hashed to tell a resend from a different item.
//
//   fleet::Batch batch{.aircraft_id = "C-GSEA", .batch_seq = 7};
//   batch.records.push_back({.record_id = "12C-boot3-41", .seat_id = "12C", ...});
//   auto report = store->ingest(batch);  // fleet/fleet_store.hpp
//
// Times are int64 milliseconds since the Unix epoch, UTC, as in the cabin's storage.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace fleet {

using TimeMs = std::int64_t;

// A maintenance record as the cabin hub stored it (storage::StoredRecord), keyed by the id the
// seat made: "<seat>-<boot id>-<counter>", unique across the fleet.
struct MaintenanceRecord {
  std::string record_id{};
  std::string seat_id{};
  std::string kind{};  // precondition, normalize, recalibrate, zero_check, fault, finding
  TimeMs started_ms = 0;
  TimeMs finished_ms = 0;  // >= started_ms
  bool passed = false;
  std::string summary{};
  std::string details_json = "{}";  // a JSON value; compared in canonical form
  std::int64_t duration_ms = 0;     // >= 0
};

// A seat's calibration set (storage::StoredCalibrationSet), keyed by the seat's set id.
struct CalibrationSet {
  std::string set_id{};
  std::string seat_id{};
  int cabin_version = 1;  // the hub's version of it for that seat (1, 2, ...)
  int format_version = 1;
  std::string mat_name{};
  TimeMs created_ms = 0;
  std::string calibration_json = "{}";
};

// Something the hub found (a drifting sensor, a seat that stopped answering), keyed by the
// hub's id for it.
struct Finding {
  std::string finding_id{};
  std::optional<std::string> seat_id{};  // none: about the cabin as a whole
  TimeMs time_ms = 0;
  std::string code{};  // lower-case identifier, e.g. "pressure_drift"
  std::string detail{};
};

// One row of the hub's audit trail (storage::AuditEntry). The hub numbers its rows, so the
// key is the aircraft and that number.
struct AuditRow {
  std::int64_t cabin_audit_id = 0;  // >= 1
  TimeMs time_ms = 0;
  std::string actor{};
  std::string kind{};
  std::optional<std::string> seat_id{};
  std::string detail{};
};

// What one flight taught the seat about one passenger: the air-spring pressures ALAS settled
// on and how long it ran in automatic mode. Keyed by passenger and flight: a passenger
// contributes once per flight.
struct ProfileContribution {
  std::string passenger_id{};  // pseudonymous, 1..128 bytes; never a name
  std::string flight_id{};     // e.g. "AC871-2026-03-01"
  std::string seat_id{};
  std::array<double, 2> air_spring_kpa{};  // lower, upper, as the hub keeps them
  std::int64_t time_in_auto_ms = 0;        // >= 0
  TimeMs recorded_ms = 0;                  // deboarding, when the hub stored it
};

// A seat unit (by serial number) put in at a position of this batch's aircraft.
struct Installation {
  std::string installation_id{};  // made by whoever installed it; unique across the fleet
  std::string unit_serial{};
  std::string seat_id{};
  TimeMs from_ms = 0;
};

// The end of an installation: its own fact, so an installation item never changes.
struct Removal {
  std::string installation_id{};
  TimeMs to_ms = 0;
};

// One batch from one aircraft. batch_seq counts the aircraft's batches from 1; the items are
// stored in one transaction, and the batch is then confirmed (docs/fleet.md "Sync").
struct Batch {
  std::string aircraft_id{};  // the registration, e.g. "C-GSEA"
  std::int64_t batch_seq = 0;
  std::vector<MaintenanceRecord> records{};
  std::vector<CalibrationSet> calibration_sets{};
  std::vector<Finding> findings{};
  std::vector<AuditRow> audit_rows{};
  std::vector<ProfileContribution> contributions{};
  std::vector<Installation> installations{};
  std::vector<Removal> removals{};

  std::size_t item_count() const {
    return records.size() + calibration_sets.size() + findings.size() + audit_rows.size() +
           contributions.size() + installations.size() + removals.size();
  }
};

}  // namespace fleet
