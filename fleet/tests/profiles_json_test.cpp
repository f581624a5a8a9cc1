#include "fleet/profiles_json.hpp"

#include <gtest/gtest.h>

namespace {

TEST(ProfilesJson, ProfilesAndUnknownPassengersSurviveTheRoundTrip) {
  fleet::ManifestProfiles m;
  m.profiles.push_back({.passenger_id = "p-7f3a",
                        .flights = 3,
                        .time_in_auto_ms = 5'400'000,
                        .has_learned = true,
                        .air_spring_kpa = {3.25, 2.5},
                        .last_recorded_ms = 1772323200000,
                        .last_seat_id = "12C"});
  m.unknown = {"p-new"};
  const auto back = fleet::profiles_from_json(fleet::profiles_to_json(m));
  ASSERT_TRUE(back.ok()) << back.to_string();
  ASSERT_EQ(back->profiles.size(), 1u);
  EXPECT_EQ(back->profiles[0], m.profiles[0]);
  EXPECT_EQ(back->unknown, m.unknown);
  EXPECT_FALSE(fleet::profiles_from_json(R"({"format": "fleet-profiles"})").ok());
  EXPECT_FALSE(fleet::profiles_from_json("[]").ok());
}

TEST(ProfilesJson, PassengerIdsTravelPercentEncodedInTheTarget) {
  const std::vector<std::string> ids = {"p-1", "a&b=c", "50%,", "ü"};
  const std::string target = fleet::profiles_target(ids);
  EXPECT_EQ(target, "/v1/profiles?passengers=p-1,a%26b%3Dc,50%25%2C,%C3%BC");
  const auto back = fleet::passengers_from_target(target);
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(*back, ids);
  EXPECT_FALSE(fleet::passengers_from_target("/v1/profiles?passengers=p%2").ok());
  EXPECT_FALSE(fleet::passengers_from_target("/v1/profiles?passengers=p%zz").ok());
  EXPECT_FALSE(fleet::passengers_from_target("/v1/profiles?xpassengers=p").ok());
  EXPECT_FALSE(fleet::passengers_from_target("/v1/profiles").ok());
}

TEST(ProfilesJson, AManifestIsOneIdALineWithCommentsAndBlankLines) {
  const auto ids =
      fleet::parse_manifest("# AC871 2026-03-02\np-1\n\n  p-2  # late check-in\r\np-3");
  ASSERT_TRUE(ids.ok()) << ids.to_string();
  EXPECT_EQ(*ids, (std::vector<std::string>{"p-1", "p-2", "p-3"}));
  const auto bad = fleet::parse_manifest("p-1\np 2\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.code(), fleet::ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("manifest line 2"), std::string::npos) << bad.error().message;
}

}  // namespace
