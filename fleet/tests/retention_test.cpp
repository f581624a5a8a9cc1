#include "fleet/retention.hpp"

#include <gtest/gtest.h>

namespace {

constexpr fleet::TimeMs kDay = 86'400'000;
constexpr fleet::TimeMs kNow = 1772323200000;

TEST(Retention, AProfileIsForgottenOnlyOncePastThePeriodSinceItsLatestFlight) {
  auto rule = fleet::RetentionRule::make(730 * kDay);
  ASSERT_TRUE(rule.ok()) << rule.to_string();
  EXPECT_FALSE(rule->expired(kNow - 730 * kDay, kNow));  // exactly the period: kept
  EXPECT_TRUE(rule->expired(kNow - 730 * kDay - 1, kNow));
  EXPECT_FALSE(rule->expired(kNow + kDay, kNow));  // a clock ahead: not expired
}

TEST(Retention, APassengerCountsByTheirLatestFlightAndIsListedOnce) {
  auto rule = fleet::RetentionRule::make(365 * kDay);
  ASSERT_TRUE(rule.ok());
  const std::vector<fleet::ProfileUse> uses = {
      {"p-old", kNow - 900 * kDay}, {"p-back", kNow - 900 * kDay},
      {"p-back", kNow - 10 * kDay},  // flew again: kept
      {"p-old", kNow - 800 * kDay}, {"p-edge", kNow - 365 * kDay},
      {"p-gone", kNow - 366 * kDay}};
  EXPECT_EQ(rule->expired_passengers(uses, kNow), (std::vector<std::string>{"p-gone", "p-old"}));
  EXPECT_TRUE(rule->expired_passengers({}, kNow).empty());
}

TEST(Retention, APeriodThatIsNotPositiveIsRefused) {
  auto zero = fleet::RetentionRule::make(0);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("positive"), std::string::npos);
  EXPECT_FALSE(fleet::RetentionRule::make(-kDay).ok());
}

}  // namespace
