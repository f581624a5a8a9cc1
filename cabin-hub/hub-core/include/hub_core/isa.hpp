// Pressure altitude in the ICAO standard atmosphere (troposphere), the relation cabin altitude
// displays and the 10,000 ft depressurization limit use:
//   h = T0 / L * (1 - (p / p0)^(R L / (g M)))
// with p0 = 101.325 kPa, T0 = 288.15 K, L = 0.0065 K/m and R L / (g M) = 0.190263.
// 101.325 kPa is 0 ft, the thesis's 77.9 kPa cruise cabin is about 7,000 ft and 69.7 kPa is
// about 10,000 ft.
//
//   double ft = cabin_hub::pressure_altitude_ft(77.9);    // ~7,000
//   double kpa = cabin_hub::pressure_at_altitude_kpa(10000.0);  // ~69.68
#pragma once

namespace cabin_hub {

inline constexpr double kIsaSeaLevelPressureKpa = 101.325;
inline constexpr double kIsaSeaLevelTemperatureK = 288.15;
inline constexpr double kIsaLapseRateKPerM = 0.0065;
inline constexpr double kIsaExponent = 0.190263;  // R L / (g M), dimensionless
inline constexpr double kFeetPerMetre = 1.0 / 0.3048;

// Pressure altitude [ft] of an absolute pressure [kPa]; valid for the troposphere (p > 22.6 kPa).
double pressure_altitude_ft(double pressure_kpa);
// Absolute pressure [kPa] at a pressure altitude [ft]; the inverse of pressure_altitude_ft.
double pressure_at_altitude_kpa(double altitude_ft);

}  // namespace cabin_hub
