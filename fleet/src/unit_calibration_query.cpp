#include "fleet/unit_calibration_query.hpp"

namespace fleet {

namespace {

constexpr std::string_view kUnitCalibrations = R"sql(
WITH placed AS (
  SELECT DISTINCT ON (unit_serial) unit_serial, aircraft_id, seat_id, to_ms
  FROM installation_periods ORDER BY unit_serial, from_ms DESC, installation_id DESC
), here AS (
  SELECT unit_serial, seat_id FROM placed WHERE aircraft_id = $1 AND to_ms IS NULL
), latest AS (
  SELECT DISTINCT ON (h.unit_serial) h.unit_serial, h.seat_id AS installed_seat_id, c.aircraft_id,
         c.seat_id, c.set_id, c.format_version, c.mat_name, c.created_ms,
         c.calibration::text AS calibration_json
  FROM here AS h JOIN calibration_sets AS c ON c.calibration ->> 'unit' = h.unit_serial
  ORDER BY h.unit_serial, c.created_ms DESC, c.set_id
)
SELECT unit_serial, installed_seat_id, aircraft_id, seat_id, set_id, format_version, mat_name,
       created_ms, calibration_json
FROM latest WHERE aircraft_id <> $1 ORDER BY unit_serial LIMIT $2)sql";

}  // namespace

Result<std::vector<UnitCalibration>> unit_calibrations_for(pg::Connection& db,
                                                           const std::string& aircraft_id,
                                                           std::size_t limit) {
  auto rows = db.run(kUnitCalibrations, {aircraft_id, pg::param(static_cast<std::int64_t>(limit))});
  if (!rows.ok()) {
    return Error{rows.code(),
                 "unit calibration sets for " + aircraft_id + ": " + rows.error().message};
  }
  std::vector<UnitCalibration> out;
  for (int r = 0; r < rows->rows(); ++r) {
    out.push_back(UnitCalibration{.unit = rows->text(r, 0),
                                  .installed_seat_id = rows->text(r, 1),
                                  .aircraft_id = rows->text(r, 2),
                                  .seat_id = rows->text(r, 3),
                                  .set_id = rows->text(r, 4),
                                  .format_version = static_cast<int>(rows->int64(r, 5)),
                                  .mat_name = rows->text(r, 6),
                                  .created_ms = rows->int64(r, 7),
                                  .calibration_json = rows->text(r, 8)});
  }
  return out;
}

}  // namespace fleet
