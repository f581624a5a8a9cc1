// The enum-name tables: the IDL's enums as the hub's JSON names them.
#include <array>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/names.hpp"

namespace cabin_hub {

// cabin_hub's enums share the IDL's ordinals (types.hpp); these keep the casts honest.
static_assert(static_cast<int>(FlightPhase::kDeboarding) == cabin::PHASE_DEBOARDING);
static_assert(static_cast<int>(LockoutReason::kCrew) == cabin::LOCKOUT_CREW);
static_assert(static_cast<int>(IdealModel::kMergl) == cabin::IDEAL_MERGL);

namespace detail {
namespace {

constexpr std::array<std::pair<std::uint32_t, std::string_view>, 10> kFaultNames = {{
    {cabin::FAULT_DEPRESSURIZATION, "depressurization"},
    {cabin::FAULT_SUPPLY_OVERVOLTAGE, "supply_overvoltage"},
    {cabin::FAULT_EMERGENCY_STOP, "emergency_stop"},
    {cabin::FAULT_BOARD_LINK, "board_link"},
    {cabin::FAULT_BOARD_WATCHDOG, "board_watchdog"},
    {cabin::FAULT_AIR_SPRING_OVERPRESSURE, "air_spring_overpressure"},
    {cabin::FAULT_PNEUMATIC_SENSOR, "pneumatic_sensor"},
    {cabin::FAULT_MAT_SENSOR, "mat_sensor"},
    {cabin::FAULT_LEAK, "leak"},
    {cabin::FAULT_CALIBRATION, "calibration"},
}};

}  // namespace

nlohmann::json fault_names(std::uint32_t bits) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [bit, name] : kFaultNames) {
    if ((bits & bit) != 0) out.push_back(name);
  }
  return out;
}

std::string_view mode_name(cabin::SeatMode mode) {
  switch (mode) {
    case cabin::MODE_OFF:
      return "off";
    case cabin::MODE_AUTO:
      return "auto";
    case cabin::MODE_MANUAL:
      return "manual";
    case cabin::MODE_LOCKED:
      return "locked";
    case cabin::MODE_SAFE:
      return "safe";
    case cabin::MODE_MAINTENANCE:
      return "maintenance";
  }
  return "unknown";
}

std::string_view command_name(cabin::CommandKind kind) {
  switch (kind) {
    case cabin::CMD_ASSIGN_PASSENGER:
      return "assign_passenger";
    case cabin::CMD_CLEAR_PASSENGER:
      return "clear_passenger";
    case cabin::CMD_SET_MODE:
      return "set_mode";
    case cabin::CMD_START_MAINTENANCE:
      return "start_maintenance";
    case cabin::CMD_RESET_FAULT:
      return "reset_fault";
  }
  return "unknown";
}

storage::MaintenanceKind to_storage(cabin::MaintenanceKind kind) {
  switch (kind) {
    case cabin::MAINT_PRECONDITION:
      return storage::MaintenanceKind::kPrecondition;
    case cabin::MAINT_NORMALIZE:
      return storage::MaintenanceKind::kNormalize;
    case cabin::MAINT_RECALIBRATE:
      return storage::MaintenanceKind::kRecalibrate;
    case cabin::MAINT_ZERO_CHECK:
      return storage::MaintenanceKind::kZeroCheck;
    case cabin::MAINT_FAULT:
      return storage::MaintenanceKind::kFault;
    case cabin::MAINT_FINDING:
      return storage::MaintenanceKind::kFinding;
  }
  return storage::MaintenanceKind::kFinding;  // unreachable: validate() checked the value
}

std::optional<cabin::MaintenanceKind> parse_procedure(std::string_view text) {
  if (text == "precondition") return cabin::MAINT_PRECONDITION;
  if (text == "normalize") return cabin::MAINT_NORMALIZE;
  if (text == "recalibrate") return cabin::MAINT_RECALIBRATE;
  if (text == "zero_check") return cabin::MAINT_ZERO_CHECK;
  return std::nullopt;
}

}  // namespace detail
}  // namespace cabin_hub
