// The seats' latest maps and comfort figures, fed by values and a clock.
#include "cabin_panel/live_seats.hpp"

#include <gtest/gtest.h>

namespace cabin_panel {
namespace {

MapReading map_of(const std::string& seat, std::uint64_t seq, float level, std::int64_t at_ms) {
  MapReading m{.seat = seat,
               .seq = seq,
               .rows = 12,
               .cols = 6,
               .kpa = {},
               .agent_time_ms = at_ms,
               .received_ms = at_ms};
  for (int i = 0; i < 72; ++i) m.kpa.push_back(level * static_cast<float>(i % 6));
  return m;
}

TEST(LiveSeats, TheLatestMapOfASeatIsItsDetailWithItsAgeAndTheMatsRegions) {
  LiveSeats live(4, thesis_regions());
  EXPECT_EQ(live.put(map_of("14C", 1, 1.0F, 1000)), PutResult::kKept);
  EXPECT_EQ(live.put(map_of("14C", 2, 2.0F, 2000)), PutResult::kKept);
  const nlohmann::json j = live.seat_json("14C", 2500);
  const nlohmann::json& m = j.at("pressure_map");
  EXPECT_EQ(m["rows"], 12);
  EXPECT_EQ(m["cols"], 6);
  EXPECT_EQ(m["sample_seq"], 2);
  EXPECT_EQ(m["age_ms"], 500);
  ASSERT_EQ(m["kpa"].size(), 72U);
  EXPECT_DOUBLE_EQ(m["kpa"][5].get<double>(), 10.0);  // 2 kPa x column 5
  EXPECT_DOUBLE_EQ(m["max_kpa"].get<double>(), 10.0);
  ASSERT_EQ(m["regions"].size(), 72U);
  EXPECT_EQ(m["regions"][0], "A2");          // bottom row, passenger's left
  EXPECT_EQ(m["regions"][1], "A5");          // lumbar
  EXPECT_EQ(m["regions"][6 * 6 + 2], "A4");  // mid back
  EXPECT_EQ(m["regions"][71], "A1");         // top row
  EXPECT_FALSE(j.contains("comfort"));       // no status yet
  EXPECT_EQ(live.changes("14C"), 2U);
}

TEST(LiveSeats, AMapOfAnotherShapeHasNoRegions) {
  LiveSeats live(4, thesis_regions());
  MapReading m{.seat = "1A", .seq = 1, .rows = 2, .cols = 2, .kpa = {1, 2, 3, 4}};
  ASSERT_EQ(live.put(m), PutResult::kKept);
  EXPECT_FALSE(live.seat_json("1A", 0)["pressure_map"].contains("regions"));
}

TEST(LiveSeats, AMapWhoseCellsDoNotMatchItsShapeIsRefused) {
  LiveSeats live(4);
  MapReading m{.seat = "1A", .seq = 1, .rows = 3, .cols = 2, .kpa = {1, 2, 3, 4}};
  EXPECT_EQ(live.put(m), PutResult::kBadShape);
  m.rows = 64;
  m.cols = 32;  // 2048 cells: beyond the IDL's bound
  m.kpa.assign(2048, 1.0F);
  EXPECT_EQ(live.put(m), PutResult::kBadShape);
  EXPECT_EQ(live.refused(), 2U);
  EXPECT_TRUE(live.seat_json("1A", 0).empty());
}

TEST(LiveSeats, SeatsBeyondTheBoundAreRefusedAndTheKnownOnesStillMove) {
  LiveSeats live(2);
  EXPECT_EQ(live.put(map_of("1A", 1, 1, 0)), PutResult::kKept);
  EXPECT_EQ(live.put(map_of("1B", 1, 1, 0)), PutResult::kKept);
  EXPECT_EQ(live.put(map_of("1C", 1, 1, 0)), PutResult::kFull);
  EXPECT_EQ(live.put(ComfortReading{.seat = "1C"}), PutResult::kFull);
  EXPECT_EQ(live.put(map_of("1A", 2, 1, 0)), PutResult::kKept);
  EXPECT_EQ(live.seats(), 2U);
  EXPECT_EQ(live.refused(), 2U);
  EXPECT_EQ(live.changes("1C"), 0U);
}

TEST(LiveSeats, TheComfortFiguresNameTheRegionsAndTheAirSprings) {
  LiveSeats live(4);
  ComfortReading c{.seat = "2B",
                   .seq = 9,
                   .occupied = true,
                   .brd_pct = 31.234F,
                   .peak_kpa = 12.5F,
                   .contact_area_m2 = 0.0812F,
                   .region_share = {0.1F, 0.15F, 0.15F, 0.3F, 0.3F},
                   .air_spring_kpa = {2.0F, 1.5F},
                   .learned_air_spring_kpa = {1.8F, 1.2F},
                   .agent_time_ms = 100,
                   .received_ms = 100};
  ASSERT_EQ(live.put(c), PutResult::kKept);
  const nlohmann::json j = live.seat_json("2B", 1100).at("comfort");
  EXPECT_DOUBLE_EQ(j["brd_pct"].get<double>(), 31.23);
  EXPECT_DOUBLE_EQ(j["region_share"]["A4"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(j["air_spring_kpa"]["lower"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["air_spring_kpa"]["upper"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["learned_air_spring_kpa"]["upper"].get<double>(), 1.2);
  EXPECT_EQ(j["occupied"], true);
  EXPECT_EQ(j["age_ms"], 1000);
  EXPECT_EQ(j["sample_seq"], 9);
}

TEST(LiveSeats, AnAgeNeverGoesNegativeWhenTheClockIsBehindTheReading) {
  LiveSeats live(4);
  ASSERT_EQ(live.put(map_of("1A", 1, 1, 5000)), PutResult::kKept);
  EXPECT_EQ(live.seat_json("1A", 4000)["pressure_map"]["age_ms"], 0);
}

}  // namespace
}  // namespace cabin_panel
