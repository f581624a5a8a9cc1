// The merged profile is a function of the set of contributions: every order of a small set, and
// every repetition, gives the same profile bit for bit.
#include "fleet/profile_merge.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "fleet_test_support.hpp"

using fleet::MergedProfile;
using fleet::ProfileContribution;
using fleet_test::contribution;

namespace {

// Pressures chosen so that floating-point sums differ by order (0.1 + 0.2 + 0.3 and friends).
std::vector<ProfileContribution> five_flights() {
  return {contribution("p-7f3a", "F1", 0.1, 3.3, 1'000, 100),
          contribution("p-7f3a", "F2", 0.2, 2.7, 7'000, 300),
          contribution("p-7f3a", "F3", 0.3, 4.1, 3'000, 200),
          contribution("p-7f3a", "F4", 1e-9, 3.9, 11'000, 500),
          contribution("p-7f3a", "F5", 5.5, 0.7, 0, 400)};
}

MergedProfile merge(const std::vector<ProfileContribution>& contributions) {
  fleet::ProfileMerge m("p-7f3a");
  for (const auto& c : contributions) m.add(c);
  return m.result();
}

}  // namespace

TEST(ProfileMerge, IsTheAutoTimeWeightedMean) {
  // lower = (0.1*1000 + 0.2*7000 + 0.3*3000 + 1e-9*11000 + 5.5*0) / 22000
  const MergedProfile p = merge(five_flights());
  EXPECT_EQ(p.flights, 5u);
  EXPECT_EQ(p.time_in_auto_ms, 22'000);
  ASSERT_TRUE(p.has_learned);
  EXPECT_NEAR(p.air_spring_kpa[0], (100 + 1400 + 900 + 1.1e-5) / 22000.0, 1e-12);
  EXPECT_NEAR(p.air_spring_kpa[1], (3300 + 18900 + 12300 + 42900) / 22000.0, 1e-12);
  EXPECT_EQ(p.last_recorded_ms, 500);
  EXPECT_EQ(p.ignored, 0u);
}

TEST(ProfileMerge, EveryOrderOfFiveFlightsGivesTheSameProfileBitForBit) {
  auto flights = five_flights();
  std::sort(flights.begin(), flights.end(),
            [](const auto& a, const auto& b) { return a.flight_id < b.flight_id; });
  const MergedProfile expected = merge(flights);
  int orders = 0;
  do {
    ASSERT_EQ(merge(flights), expected) << "order " << orders;
    ++orders;
  } while (std::next_permutation(flights.begin(), flights.end(), [](const auto& a, const auto& b) {
    return a.flight_id < b.flight_id;
  }));
  EXPECT_EQ(orders, 120);
}

TEST(ProfileMerge, AContributionAddedTwiceOrThriceCountsOnce) {
  const MergedProfile once = merge(five_flights());
  auto repeated = five_flights();
  for (const auto& c : five_flights()) repeated.push_back(c);
  repeated.push_back(five_flights()[2]);
  std::reverse(repeated.begin(), repeated.end());
  EXPECT_EQ(merge(repeated), once);
}

TEST(ProfileMerge, TwoContentsForOneFlightKeepTheSmallerInAnyOrder) {
  auto a = contribution("p-7f3a", "F1", 3.0, 2.0, 1'000, 100);
  auto b = contribution("p-7f3a", "F1", 9.0, 9.0, 1'000, 100);
  EXPECT_EQ(merge({a, b}), merge({b, a}));
  EXPECT_EQ(merge({a, b}).air_spring_kpa[0], 3.0);
}

TEST(ProfileMerge, NoTimeInAutoMeansNothingLearned) {
  const MergedProfile p = merge({contribution("p-7f3a", "F1", 3.0, 2.0, 0)});
  EXPECT_EQ(p.flights, 1u);
  EXPECT_FALSE(p.has_learned);
  EXPECT_EQ(p.air_spring_kpa, (std::array<double, 2>{0.0, 0.0}));
}

TEST(ProfileMerge, AnotherPassengersContributionIsIgnoredAndCounted) {
  auto flights = five_flights();
  flights.push_back(contribution("p-other", "F9", 30.0, 30.0, 1'000'000));
  const MergedProfile p = merge(flights);
  EXPECT_EQ(p.flights, 5u);
  EXPECT_EQ(p.ignored, 1u);
}
