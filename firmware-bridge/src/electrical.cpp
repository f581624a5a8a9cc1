#include "firmware_bridge/electrical.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "firmware_bridge/board_frame.hpp"

namespace firmware_bridge {
namespace {

constexpr double kFullScale = kAdcFullScale;
// MPXHZ6130A: Vout = Vs (0.007826 P - 0.07739), P in kPa.
constexpr double kMpxSlopePerKpa = 0.007826;
constexpr double kMpxOffset = 0.07739;

std::uint16_t to_counts(double counts) {
  if (!(counts > 0.0)) return 0;  // also catches NaN
  return static_cast<std::uint16_t>(std::min(kFullScale, std::round(counts)));
}

}  // namespace

double conductance_us_from_adc(std::uint16_t adc) {
  if (adc == 0) return 0.0;
  if (adc >= kAdcFullScale) return std::numeric_limits<double>::infinity();
  const double volts = adc * kAdcReferenceVolts / kFullScale;
  const double fsr_ohm = kDividerResistanceOhm * (kAdcReferenceVolts - volts) / volts;
  return 1e6 / fsr_ohm;
}

std::uint16_t adc_from_conductance_us(double conductance_us) {
  if (!(conductance_us > 0.0)) return 0;
  if (std::isinf(conductance_us)) return kAdcFullScale;
  // V / Vs = R_M / (R_M + R_fsr) = R_M G / (R_M G + 1)
  const double rm_g = kDividerResistanceOhm * conductance_us * 1e-6;
  return to_counts(kFullScale * rm_g / (rm_g + 1.0));
}

double supply_volts_from_adc(std::uint16_t adc) {
  return adc * kAdcReferenceVolts / kFullScale * kSupplyDividerRatio;
}

std::uint16_t adc_from_supply_volts(double volts) {
  return to_counts(volts / kSupplyDividerRatio / kAdcReferenceVolts * kFullScale);
}

double pressure_kpa_from_adc(std::uint16_t adc) {
  const double ratio = adc / kFullScale;  // Vout / Vs
  return (ratio + kMpxOffset) / kMpxSlopePerKpa;
}

std::uint16_t adc_from_pressure_kpa(double pressure_kpa) {
  return to_counts((kMpxSlopePerKpa * pressure_kpa - kMpxOffset) * kFullScale);
}

}  // namespace firmware_bridge
