// Shared pieces of the fleet tests: item builders with plausible values, and (for the tests
// labelled fleet) a fixture that starts a PostgreSQL server of its own for each test, makes a
// database in it and stops it by PID afterwards (fleet/local_postgres.hpp).
#pragma once

#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "fleet/items.hpp"

// Fails the test with the error's code and message unless `expr` (a Status or Result) is OK.
#define FLEET_ASSERT_OK(expr)                             \
  do {                                                    \
    const auto& fleet_ok_ = (expr);                       \
    ASSERT_TRUE(fleet_ok_.ok()) << fleet_ok_.to_string(); \
  } while (0)

namespace fleet_test {

// 2026-03-01T00:00:00Z, the "now" of most tests.
inline constexpr fleet::TimeMs kNowMs = 1772323200000;
inline constexpr const char* kAircraft = "C-GSEA";

inline fleet::MaintenanceRecord record(int n, const std::string& seat = "12C") {
  fleet::MaintenanceRecord r;
  r.record_id = seat + "-boot1-" + std::to_string(n);
  r.seat_id = seat;
  r.kind = "zero_check";
  r.finished_ms = kNowMs - 1000 * n;
  r.started_ms = r.finished_ms - 90'000;
  r.passed = true;
  r.summary = "all 72 sensors within limits";
  r.details_json = R"({"sensors": [{"id": 29, "gain": 1.04}], "mat": "thesis"})";
  r.duration_ms = 90'000;
  return r;
}

inline fleet::ProfileContribution contribution(const std::string& passenger,
                                               const std::string& flight, double lower_kpa,
                                               double upper_kpa, std::int64_t auto_ms,
                                               fleet::TimeMs recorded_ms = kNowMs) {
  return fleet::ProfileContribution{passenger, flight,     "12C", {lower_kpa, upper_kpa},
                                    auto_ms,   recorded_ms};
}

// A batch with one item of every kind, numbered n (ids differ between n).
inline fleet::Batch mixed_batch(std::int64_t seq, int n) {
  fleet::Batch b{.aircraft_id = kAircraft, .batch_seq = seq};
  b.records.push_back(record(n));
  b.calibration_sets.push_back({.set_id = "12C-boot1-cal" + std::to_string(n),
                                .seat_id = "12C",
                                .cabin_version = n,
                                .format_version = 1,
                                .mat_name = "thesis",
                                .created_ms = kNowMs,
                                .calibration_json = R"({"gains":[1.0,0.98]})"});
  b.findings.push_back({.finding_id = "hub-f" + std::to_string(n),
                        .seat_id = std::nullopt,
                        .time_ms = kNowMs,
                        .code = "pressure_drift",
                        .detail = "cabin pressure sensor 2 reads 0.4 kPa above the others"});
  b.audit_rows.push_back({.cabin_audit_id = n,
                          .time_ms = kNowMs,
                          .actor = "crew:FA1",
                          .kind = "lockout",
                          .seat_id = "12C",
                          .detail = "locked for taxi"});
  b.contributions.push_back(
      contribution("p-" + std::to_string(n), "AC871-2026-03-01", 3.1, 2.4, 3'600'000));
  b.installations.push_back({.installation_id = "inst-" + std::to_string(n),
                             .unit_serial = "SU-" + std::to_string(1000 + n),
                             .seat_id = "12C",
                             .from_ms = kNowMs - 86'400'000});
  b.removals.push_back({.installation_id = "inst-" + std::to_string(n), .to_ms = kNowMs});
  return b;
}

}  // namespace fleet_test
