#include "hub_core/isa.hpp"

#include <cmath>

namespace cabin_hub {
namespace {

constexpr double kScaleHeightFt = kIsaSeaLevelTemperatureK / kIsaLapseRateKPerM * kFeetPerMetre;

}  // namespace

double pressure_altitude_ft(double pressure_kpa) {
  return kScaleHeightFt * (1.0 - std::pow(pressure_kpa / kIsaSeaLevelPressureKpa, kIsaExponent));
}

double pressure_at_altitude_kpa(double altitude_ft) {
  return kIsaSeaLevelPressureKpa * std::pow(1.0 - altitude_ft / kScaleHeightFt, 1.0 / kIsaExponent);
}

}  // namespace cabin_hub
