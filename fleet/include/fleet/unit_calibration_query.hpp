// The ground's side of a unit's calibration set on the way down (docs/fleet.md "The way down: a
// unit's calibration set"): for each seat unit the ground has installed on this aircraft now, the
// unit's latest calibration set (by created_ms), when it was measured on another aircraft.
//
//   auto sets = fleet::unit_calibrations_for(store.connection(), "C-FTJP", 200);
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "fleet/pg.hpp"
#include "fleet/result.hpp"
#include "fleet/unit_calibrations.hpp"

namespace fleet {

// A unit is on this aircraft when its latest installation (by from_ms, across the fleet) is here
// and has no removal. Its set is the one its document names it in ("unit"), latest created_ms,
// then smallest set_id. Sorted by unit, at most `limit`.
Result<std::vector<UnitCalibration>> unit_calibrations_for(pg::Connection& db,
                                                           const std::string& aircraft_id,
                                                           std::size_t limit);

}  // namespace fleet
