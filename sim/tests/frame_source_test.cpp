// Pattern frame sources: the fixed back imprint, pattern files and their errors, and the
// stand-in pneumatics answering valve commands in seconds.
#include "sim/frame_source.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "firmware_bridge/electrical.hpp"
#include "test_support/child_process.hpp"

namespace fb = firmware_bridge;

namespace {

std::string write_file(const std::string& text) {
  const std::string path = test_support::unique_tmp_path("pattern") + ".csv";
  std::ofstream(path) << text;
  return path;
}

std::string row_of(double conductance_us, const std::string& extra = "") {
  std::string row;
  for (int i = 0; i < 72; ++i) row += (i ? "," : "") + std::to_string(conductance_us);
  return row + extra + "\n";
}

std::string error_of(const std::string& text) {
  const std::string path = write_file(text);
  try {
    sim::PatternSource::from_file(path);
  } catch (const std::runtime_error& error) {
    std::remove(path.c_str());
    return error.what();
  }
  std::remove(path.c_str());
  return "";
}

}  // namespace

TEST(PatternSource, FixedPatternStaysInsideTheDividersUsefulRange) {
  auto source = sim::PatternSource::fixed();
  const sim::RawSample sample = source->sample(0, {});
  for (const std::uint16_t adc : sample.fsr_adc) {
    EXPECT_GT(adc, 0);
    EXPECT_LT(adc, 1023);
  }
  EXPECT_NEAR(fb::pressure_kpa_from_adc(sample.pressure_adc[0]), 101.325, 0.15);
  EXPECT_NEAR(fb::supply_volts_from_adc(sample.supply_adc), 20.0, 0.1);
}

TEST(PatternSource, FileRowsAreCycledWithCabinAndSupplyColumns) {
  const std::string path =
      write_file("# two rows\n" + row_of(100.0, ",77.9,23.5") + row_of(10.0) + "\n");
  auto source = sim::PatternSource::from_file(path);
  std::remove(path.c_str());
  const auto first = source->sample(0, {});
  const auto second = source->sample(40, {});
  const auto third = source->sample(80, {});
  EXPECT_EQ(first.fsr_adc[0], fb::adc_from_conductance_us(100.0));
  EXPECT_EQ(second.fsr_adc[71], fb::adc_from_conductance_us(10.0));
  EXPECT_EQ(third.fsr_adc[0], first.fsr_adc[0]);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(first.pressure_adc[0]), 77.9, 0.15);
  EXPECT_NEAR(fb::supply_volts_from_adc(first.supply_adc), 23.5, 0.05);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(second.pressure_adc[0]), 101.325, 0.15);
}

TEST(PatternSource, BrokenFilesNameTheLineAndTheProblem) {
  EXPECT_NE(error_of("1,2,3\n").find(":1: expected 72 to 74 numbers"), std::string::npos);
  EXPECT_NE(error_of(row_of(1.0) + row_of(1.0, ",abc")).find(":2: field 73: not a number"),
            std::string::npos);
  EXPECT_NE(error_of(row_of(-1.0)).find("expected a finite number >= 0"), std::string::npos);
  EXPECT_NE(error_of("# only comments\n").find("no pattern rows"), std::string::npos);
  EXPECT_NE(error_of(row_of(1.0, ",nan")).find("finite"), std::string::npos);
}

TEST(PatternSource, InflatingRaisesTheOpenAirSpringOverSecondsAndVentingLowersIt) {
  auto source = sim::PatternSource::fixed();
  sim::ActuatorState inflate{.valves = fb::kValveInlet | fb::kValveFill1, .compressor_volts = 15};
  for (std::uint32_t t = 0; t <= 2000; t += 40) source->sample(t, inflate);
  // ~1 kPa/s at full volts: 2 s -> ~2 kPa in air-spring 1, none in air-spring 2 (its fill closed).
  EXPECT_NEAR(source->air_spring_gauge_kpa(0), 2.0, 0.1);
  EXPECT_EQ(source->air_spring_gauge_kpa(1), 0.0);
  sim::ActuatorState vent{.valves = fb::kValveVent1};
  for (std::uint32_t t = 2040; t <= 5000; t += 40) source->sample(t, vent);
  EXPECT_LT(source->air_spring_gauge_kpa(0), 0.2);
}
