#include "maintenance/maintenance_options.hpp"

namespace seat_agent {

const char* to_string(MaintenanceKind kind) {
  switch (kind) {
    case MaintenanceKind::kPreconditioning:
      return "precondition";
    case MaintenanceKind::kNormalization:
      return "normalize";
    case MaintenanceKind::kRecalibration:
      return "recalibrate";
    case MaintenanceKind::kZeroCheck:
      return "zero_check";
  }
  return "?";
}

}  // namespace seat_agent
