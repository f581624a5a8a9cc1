// fleet_sim::plan_rotation: passengers who change aircraft, and the unit that moves.
#include "fleet_sim/rotation.hpp"

#include <gtest/gtest.h>

#include <set>

namespace {

TEST(Rotation, HalfOfEachLaterLegFlewTheOtherAircraftAndNobodyIsOnTwoAtOnce) {
  const auto r = fleet_sim::plan_rotation({.aircraft = 2, .legs = 3, .seats = 6, .seed = 1});
  ASSERT_EQ(r.legs.size(), 3U);
  ASSERT_EQ(r.legs[0].size(), 2U);
  EXPECT_EQ(r.legs[0][0].aircraft_id, "C-FSAA");
  EXPECT_TRUE(r.legs[0][0].returning.empty());
  EXPECT_TRUE(r.legs[0][0].recalibrate);
  EXPECT_FALSE(r.legs[1][0].recalibrate);
  for (std::size_t leg = 1; leg < r.legs.size(); ++leg) {
    std::set<std::string> on_board;
    for (std::size_t a = 0; a < 2; ++a) {
      const auto& l = r.legs[leg][a];
      ASSERT_EQ(l.passengers.size(), 6U);
      ASSERT_EQ(l.returning.size(), 3U);
      const auto& before = r.legs[leg - 1][(a + 1) % 2];
      for (std::size_t i = 0; i < 3; ++i) {
        // The other aircraft's new passengers of the leg before: this aircraft never had them.
        const auto& was = before.passengers[before.returning.size() + i];
        EXPECT_EQ(l.returning[i], was.passenger_id);
        EXPECT_EQ(l.passengers[i].body, was.body) << "the same person";
        for (std::size_t earlier = 0; earlier < leg; ++earlier) {
          for (const auto& t : r.legs[earlier][a].passengers) {
            EXPECT_NE(t.passenger_id, was.passenger_id) << "flew " << l.aircraft_id << " before";
          }
        }
      }
      for (const auto& t : l.passengers) {
        EXPECT_TRUE(on_board.insert(t.passenger_id).second) << t.passenger_id << " twice";
      }
    }
  }
  const auto again = fleet_sim::plan_rotation({.aircraft = 2, .legs = 3, .seats = 6, .seed = 1});
  EXPECT_EQ(fleet_sim::passengers_text(again.legs[2][1]), fleet_sim::passengers_text(r.legs[2][1]));
}

TEST(Rotation, TheFirstAircraftsUnitMovesToTheSecondAndASpareTakesItsSeat) {
  const auto r = fleet_sim::plan_rotation({.aircraft = 3, .legs = 2, .seats = 4, .seed = 2});
  ASSERT_EQ(r.moves.size(), 1U);
  const auto& m = r.moves[0];
  EXPECT_EQ(m.unit_serial, "SU-C-FSAA-1A");
  EXPECT_EQ(m.from_aircraft, "C-FSAA");
  EXPECT_EQ(m.to_aircraft, "C-FSAB");
  EXPECT_EQ(r.legs[0][0].units[0].second, "SU-C-FSAA-1A");
  EXPECT_EQ(r.legs[1][0].units[0].second, "SU-SPARE-C-FSAA");
  EXPECT_EQ(r.legs[1][1].units[0].second, "SU-C-FSAA-1A");
  EXPECT_EQ(r.legs[1][2].units[0].second, "SU-C-FSAC-1A");
  EXPECT_EQ(r.legs[1][1].units[1].second, "SU-C-FSAB-1B");
}

TEST(Rotation, OptionsOutsideTheirRangesAreRefusedByName) {
  EXPECT_THROW((void)fleet_sim::plan_rotation({.aircraft = 1}), std::invalid_argument);
  EXPECT_THROW((void)fleet_sim::plan_rotation({.legs = 1}), std::invalid_argument);
  EXPECT_THROW((void)fleet_sim::plan_rotation({.seats = 61}), std::invalid_argument);
}

TEST(Rotation, TheFilesAreWhatCabinSimAndCabinCtlRead) {
  const auto r = fleet_sim::plan_rotation({.aircraft = 2, .legs = 2, .seats = 2, .seed = 1});
  const std::string manifest = fleet_sim::manifest_text(r.legs[0][0]);
  EXPECT_NE(manifest.find(r.legs[0][0].passengers[1].passenger_id + "\n"), std::string::npos);
  const std::string seated = fleet_sim::passengers_text(r.legs[0][0]);
  EXPECT_EQ(seated.rfind("# C-FSAA", 0), 0U);
  EXPECT_NE(
      seated.find(r.legs[0][0].passengers[0].passenger_id + " " + r.legs[0][0].passengers[0].body),
      std::string::npos);
}

}  // namespace
