// The maintenance organisation's questions to the fleet database, each answered as a
// fleet::ReportTable (fleet-ctl prints them; docs/fleet.md "fleet-ctl"). Read only.
//
//   fleet::FleetQueries q(store.connection());
//   auto due = q.due(now_ms, older_than_ms, std::nullopt);     // recalibration due
//   auto history = q.unit_history("SU-1042");                   // kNotFound: no such unit
//
// Unknown names are kNotFound, naming them ("no aircraft C-XXXX in the fleet database"); the
// database's errors are fleet_pg's (kUnreachable, ...).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "fleet/items.hpp"
#include "fleet/pg.hpp"
#include "fleet/report_table.hpp"
#include "fleet/result.hpp"

namespace fleet {

// Which findings and faults: every set field must match; times half open [since, until).
struct EventFilter {
  std::optional<std::string> aircraft_id{};
  std::optional<std::string> seat_id{};
  std::optional<std::string> unit_serial{};  // the positions it sat at, while it sat there
  std::optional<TimeMs> since_ms{};
  std::optional<TimeMs> until_ms{};
};

class FleetQueries {
 public:
  explicit FleetQueries(pg::Connection& db) : db_(db) {}

  // Positions whose last passed recalibration finished before now_ms - older_than_ms, or that
  // never passed one; the unit installed there now when known. Oldest first.
  Result<ReportTable> due(TimeMs now_ms, std::int64_t older_than_ms,
                          const std::optional<std::string>& aircraft_id);
  // Findings and fault records, by time.
  Result<ReportTable> events(const EventFilter& filter);
  // A unit's installations across aircraft, and every record of the positions it sat at while
  // it sat there, by time.
  Result<ReportTable> unit_history(const std::string& unit_serial);
  // Each aircraft's last sync: confirmed and highest batch (a gap between them: batches the
  // ground waits for), when, and the items of its last batch.
  Result<ReportTable> sync_status(const std::optional<std::string>& aircraft_id);
  // The fleet's sensor-drift findings per position, most first.
  Result<ReportTable> drift_ranking(int limit);

 private:
  Status require_aircraft(const std::optional<std::string>& aircraft_id);
  Status require_unit(const std::string& unit_serial);
  pg::Connection& db_;
};

}  // namespace fleet
