// The boards' analogue front ends as equations: the FSR voltage divider (thesis §4.2.3,
// R_M = 10 kOhm to 5 V, 10-bit ADC), the supply monitor and the MPXHZ6130A pressure sensors.
//
// Pure functions shared by the decoders, the board simulator and the sensing pipeline, so the
// same conversion is never written twice.
#pragma once

#include <cstdint>

namespace firmware_bridge {

inline constexpr double kDividerResistanceOhm = 10'000.0;  // R_M
inline constexpr double kAdcReferenceVolts = 5.0;
// Supply monitor divider: 100 kOhm over 20 kOhm, so 30 V reads full scale (project choice).
inline constexpr double kSupplyDividerRatio = 6.0;

// FSR conductance in microsiemens from a 10-bit divider reading, as the thesis sketch computes it
// but in double precision: V = adc * 5 V / 1023, R_fsr = R_M (5 V - V) / V, G = 1 / R_fsr.
// 0 counts -> 0 uS (open sensor); full scale -> +infinity (shorted).
double conductance_us_from_adc(std::uint16_t adc);

// The 10-bit reading a divider would give for a sensor of the given conductance (inverse of the
// above, rounded to the nearest count and clamped to 0..1023).
std::uint16_t adc_from_conductance_us(double conductance_us);

// Supply volts from the supply monitor's 10-bit reading, and back.
double supply_volts_from_adc(std::uint16_t adc);
std::uint16_t adc_from_supply_volts(double volts);

// MPXHZ6130A absolute pressure sensor on a 5 V supply:
// Vout = Vs (0.007826 P[kPa] - 0.07739) (datasheet transfer function), 15 to 130 kPa.
double pressure_kpa_from_adc(std::uint16_t adc);
std::uint16_t adc_from_pressure_kpa(double pressure_kpa);

}  // namespace firmware_bridge
