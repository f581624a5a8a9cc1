// The analogue front ends: divider, supply monitor and MPXHZ6130A conversions and inverses.
#include "firmware_bridge/electrical.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fb = firmware_bridge;

TEST(Divider, ZeroCountsIsAnOpenSensorAndFullScaleIsShorted) {
  EXPECT_EQ(fb::conductance_us_from_adc(0), 0.0);
  EXPECT_TRUE(std::isinf(fb::conductance_us_from_adc(1023)));
}

TEST(Divider, MidScaleIsAnFsrEqualToTheTenKiloOhmResistor) {
  // V = Vs/2 when R_fsr = R_M = 10 kOhm, G = 100 uS; 511.5 counts is exactly half of 1023.
  EXPECT_NEAR(fb::conductance_us_from_adc(512), 100.0, 0.5);
}

TEST(Divider, InverseRoundTripsEveryCount) {
  for (std::uint16_t adc = 0; adc <= 1023; ++adc) {
    EXPECT_EQ(fb::adc_from_conductance_us(fb::conductance_us_from_adc(adc)), adc) << adc;
  }
}

TEST(Divider, NegativeOrNanConductanceReadsZero) {
  EXPECT_EQ(fb::adc_from_conductance_us(-5.0), 0);
  EXPECT_EQ(fb::adc_from_conductance_us(std::nan("")), 0);
}

TEST(PressureSensor, SeaLevelAndCruiseCabinReadWhereTheTransferFunctionPutsThem) {
  // Vout/Vs = 0.007826 * 101.325 - 0.07739 = 0.7156 -> 732 counts.
  EXPECT_EQ(fb::adc_from_pressure_kpa(101.325), 732);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(fb::adc_from_pressure_kpa(77.9)), 77.9, 0.07);
  // One count is about 0.125 kPa.
  EXPECT_NEAR(fb::pressure_kpa_from_adc(733) - fb::pressure_kpa_from_adc(732), 0.1249, 0.001);
}

TEST(SupplyMonitor, TwentyFourVoltsReadsInsideTheRangeAndRoundTrips) {
  EXPECT_NEAR(fb::supply_volts_from_adc(fb::adc_from_supply_volts(24.0)), 24.0, 0.03);
  EXPECT_EQ(fb::adc_from_supply_volts(40.0), 1023);  // beyond 30 V clamps at full scale
}
