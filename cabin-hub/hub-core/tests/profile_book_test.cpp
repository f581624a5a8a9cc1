// Passenger profiles: validation and the merge of learned settings at deboarding.
#include "hub_core/profile_book.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace cabin_hub {
namespace {

PassengerProfile regular() {
  PassengerProfile p;
  p.passenger_id = "p-7f3a";
  p.ideal_model = IdealModel::kMergl;
  p.lumbar_preference = 0.2;
  return p;
}

TEST(ProfileBook, FirstLongFlightSetsTheLearnedValues) {
  ProfileBook book;
  ASSERT_TRUE(book.upsert(regular()).ok);
  const MergeResult r = book.merge_at_deboarding("p-7f3a", {{2.0, 1.5}, 1800}, 5000);
  ASSERT_TRUE(r.merged) << r.note;
  EXPECT_TRUE(r.profile.has_learned);
  EXPECT_DOUBLE_EQ(r.profile.learned_air_spring_kpa[0], 2.0);
  EXPECT_DOUBLE_EQ(r.profile.learned_air_spring_kpa[1], 1.5);
  EXPECT_EQ(r.profile.flights_learned, 1u);
  EXPECT_EQ(r.profile.updated_ms, 5000);
  EXPECT_EQ(book.find("p-7f3a")->flights_learned, 1u);
}

TEST(ProfileBook, LaterFlightsMoveTheValuesByTheLearnWeight) {
  ProfileBook book;
  PassengerProfile p = regular();
  p.has_learned = true;
  p.learned_air_spring_kpa = {2.0, 1.0};
  p.flights_learned = 3;
  ASSERT_TRUE(book.upsert(p).ok);
  const MergeResult r = book.merge_at_deboarding("p-7f3a", {{3.0, 0.0}, 3600}, 0);
  ASSERT_TRUE(r.merged);
  EXPECT_DOUBLE_EQ(r.profile.learned_air_spring_kpa[0], 0.7 * 2.0 + 0.3 * 3.0);  // 2.3
  EXPECT_DOUBLE_EQ(r.profile.learned_air_spring_kpa[1], 0.7 * 1.0);              // 0.7
  EXPECT_EQ(r.profile.flights_learned, 4u);
}

TEST(ProfileBook, ShortOrImpossibleFlightsLeaveTheProfileAlone) {
  ProfileBook book;
  ASSERT_TRUE(book.upsert(regular()).ok);
  MergeResult r = book.merge_at_deboarding("p-7f3a", {{2.0, 1.5}, 120}, 0);
  EXPECT_FALSE(r.merged);
  EXPECT_EQ(r.note, "only 120 s in automatic mode (needs 300 s)");
  r = book.merge_at_deboarding("p-7f3a", {{std::numeric_limits<double>::quiet_NaN(), 1.5}, 900}, 0);
  EXPECT_FALSE(r.merged);
  r = book.merge_at_deboarding("p-7f3a", {{2.0, 6.5}, 900}, 0);  // above the 6 kPa range
  EXPECT_FALSE(r.merged);
  EXPECT_FALSE(book.find("p-7f3a")->has_learned);
  r = book.merge_at_deboarding("nobody", {{2.0, 1.5}, 900}, 0);
  EXPECT_FALSE(r.merged);
  EXPECT_EQ(r.note, "no profile for passenger 'nobody'");
}

TEST(ProfileBook, InvalidProfilesAreRefused) {
  ProfileBook book;
  PassengerProfile p = regular();
  p.passenger_id.clear();
  EXPECT_EQ(validate_profile(p), "passenger_id is empty");
  p = regular();
  p.passenger_id = std::string(33, 'x');
  EXPECT_FALSE(validate_profile(p).empty());
  p = regular();
  p.lumbar_preference = 1.5;
  EXPECT_FALSE(book.upsert(p).ok);
  p = regular();
  p.learned_air_spring_kpa[1] = -0.1;
  EXPECT_NE(validate_profile(p).find("learned_air_spring_kpa[1]"), std::string::npos);
  EXPECT_EQ(book.size(), 0u);
  EXPECT_TRUE(validate_profile(regular()).empty());
}

TEST(WarmFromGround, ANewPassengerStartsFromTheGroundsLearnedValues) {
  const GroundProfile g{"p-7f3a", 3, true, {3.0, 2.0}, 1000};
  const MergeResult r = warm_from_ground(std::nullopt, g);
  ASSERT_TRUE(r.merged) << r.note;
  EXPECT_EQ(r.profile.passenger_id, "p-7f3a");
  EXPECT_EQ(r.profile.ideal_model, IdealModel::kZenk);  // the defaults for one new here
  EXPECT_TRUE(r.profile.has_learned);
  EXPECT_DOUBLE_EQ(r.profile.learned_air_spring_kpa[0], 3.0);
  EXPECT_EQ(r.profile.flights_learned, 3U);
  EXPECT_EQ(r.profile.updated_ms, 1000);
}

TEST(WarmFromGround, TheCrewsChoicesStayAndANewerHubProfileWins) {
  PassengerProfile hub = regular();  // mergl, lumbar 0.2
  hub.updated_ms = 500;
  const GroundProfile g{"p-7f3a", 4, true, {3.5, 2.5}, 1000};
  const MergeResult newer_ground = warm_from_ground(hub, g);
  ASSERT_TRUE(newer_ground.merged) << newer_ground.note;
  EXPECT_EQ(newer_ground.profile.ideal_model, IdealModel::kMergl);
  EXPECT_DOUBLE_EQ(newer_ground.profile.lumbar_preference, 0.2);
  EXPECT_DOUBLE_EQ(newer_ground.profile.learned_air_spring_kpa[1], 2.5);
  hub.updated_ms = 1000;  // the hub knows that flight already
  EXPECT_FALSE(warm_from_ground(hub, g).merged);
}

TEST(WarmFromGround, NothingLearnedOrOutOfRangeIsNotTaken) {
  EXPECT_FALSE(warm_from_ground(std::nullopt, GroundProfile{"p-1", 0, false, {0, 0}, 9}).merged);
  const MergeResult bad = warm_from_ground(std::nullopt, GroundProfile{"p-1", 1, true, {9, 1}, 9});
  EXPECT_FALSE(bad.merged);
  EXPECT_NE(bad.note.find("learned_air_spring_kpa[0]"), std::string::npos) << bad.note;
}

}  // namespace
}  // namespace cabin_hub
