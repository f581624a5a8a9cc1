// Seat scenario files: parsing with FILE:LINE errors, and events applied at their times.
#include "sim/seat_scenario.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "sim/seat_model.hpp"
#include "sim/seat_source.hpp"

namespace {

std::string error_of(const std::string& text) {
  try {
    sim::SeatScenario::parse(text, "s.scn");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SeatScenario, parses_events_in_time_order) {
  const auto s = sim::SeatScenario::parse(
      "# a flight\n20 recline deg=115 rate_deg_s=2\n0 sit_down passenger=f05 posture=slouched\n"
      "30 sensor_dead id=12   # comment\n",
      "s.scn");
  ASSERT_EQ(s.events.size(), 3u);
  EXPECT_EQ(s.events[0].name, "sit_down");
  EXPECT_EQ(s.events[0].text("passenger", ""), "f05");
  EXPECT_EQ(s.events[1].number("deg", 0), 115.0);
  EXPECT_EQ(s.events[2].line, 4);
}

TEST(SeatScenario, errors_name_the_file_and_line) {
  EXPECT_NE(error_of("0 sit_down\nx leave\n").find("s.scn:2:"), std::string::npos);
  EXPECT_NE(error_of("1 explode\n").find("unknown event 'explode'"), std::string::npos);
  EXPECT_NE(error_of("1 recline deg=150\n").find("s.scn:1:"), std::string::npos);
  EXPECT_NE(error_of("1 recline\n").find("needs deg"), std::string::npos);
  EXPECT_NE(error_of("1 sensor_dead id=80\n").find("1..72"), std::string::npos);
  EXPECT_NE(error_of("1 sit_down passenger=q50\n").find("unknown passenger"), std::string::npos);
  EXPECT_NE(error_of("1 shift across=0.1\n").find("takes no key 'across'"), std::string::npos);
  EXPECT_NE(error_of("1 supply_volts volts=high\n").find("must be a number"), std::string::npos);
  EXPECT_THROW(sim::SeatScenario::load("/nonexistent.scn"), std::runtime_error);
}

TEST(SeatScenario, events_apply_when_the_model_reaches_them) {
  sim::SeatConfig config;
  config.passenger.reset();
  sim::SeatModel seat(config, 1);
  seat.schedule(
      sim::SeatScenario::parse("1 sit_down passenger=m95\n3 recline deg=120\n5 leave\n", "s.scn"));
  for (int i = 0; i < 20; ++i) seat.step(0.04, {});  // 0.8 s
  EXPECT_FALSE(seat.truth().seated);
  for (int i = 0; i < 50; ++i) seat.step(0.04, {});  // 2.8 s
  EXPECT_TRUE(seat.truth().seated);
  EXPECT_EQ(seat.truth().recline_deg, 100.0);
  for (int i = 0; i < 50; ++i) seat.step(0.04, {});  // 4.8 s
  EXPECT_EQ(seat.truth().recline_deg, 120.0);
  for (int i = 0; i < 50; ++i) seat.step(0.04, {});  // 6.8 s
  EXPECT_FALSE(seat.truth().seated);
}

TEST(SeatSource, steps_the_model_to_the_board_clock) {
  sim::SeatSource source(sim::SeatConfig{}, 1);
  source.sample(1000, {});
  source.sample(3500, {.valves = 0x07, .compressor_volts = 15});
  EXPECT_NEAR(source.model().time_s(), 2.5, 1e-9);
  EXPECT_GT(source.model().truth().air_springs[0].gauge_kpa, 0.5);
}

}  // namespace
