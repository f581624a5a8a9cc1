// fleet::flight_contribution: a deboarding's audit row as the passenger's contribution.
#include "fleet/flight_contribution.hpp"

#include <gtest/gtest.h>

#include "fleet/content.hpp"

namespace {

// What the ground's checks make of it (content.hpp), as a batch of one.
fleet::Status checked(const fleet::ProfileContribution& c) {
  fleet::Batch batch{.aircraft_id = "C-GSEA", .batch_seq = 1};
  batch.contributions.push_back(c);
  auto items = fleet::canonical_items(batch);
  if (!items.ok()) return items.error();
  return {};
}

fleet::AuditRow deboard(std::string detail) {
  return {.cabin_audit_id = 41,
          .time_ms = 1772323200000,
          .actor = "crew",
          .kind = "deboard",
          .seat_id = "12C",
          .detail = std::move(detail)};
}

constexpr const char* kCounted =
    R"({"passenger":"p-7f3a","merged":true,"learned_air_spring_kpa":[2.3,1.8],)"
    R"("flights_learned":3,"flight":{"air_spring_kpa":[3.0,2.5],"auto_mode_s":1800}})";

TEST(FlightContribution, ACountedDeboardingIsThatFlightsOwnValuesNotTheHubsAverage) {
  const auto c = fleet::flight_contribution("C-GSEA", deboard(kCounted));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->passenger_id, "p-7f3a");
  EXPECT_EQ(c->flight_id, "C-GSEA/1772323200000");
  EXPECT_EQ(c->seat_id, "12C");
  EXPECT_DOUBLE_EQ(c->air_spring_kpa[0], 3.0);
  EXPECT_DOUBLE_EQ(c->air_spring_kpa[1], 2.5);
  EXPECT_EQ(c->time_in_auto_ms, 1'800'000);
  EXPECT_EQ(c->recorded_ms, 1772323200000);
  // The ground's checks take it as it is.
  EXPECT_TRUE(checked(*c).ok());
}

TEST(FlightContribution, NothingForAFlightThatDidNotCountOrAnotherKindOfRow) {
  EXPECT_FALSE(fleet::flight_contribution(
      "C-GSEA", deboard(R"({"passenger":"p-1","merged":false,"note":"erased"})")));
  EXPECT_FALSE(fleet::flight_contribution(
      "C-GSEA", deboard(R"({"passenger":"p-1","merged":true,"flights_learned":1})")));
  EXPECT_FALSE(fleet::flight_contribution("C-GSEA", deboard("not json")));
  EXPECT_FALSE(fleet::flight_contribution(
      "C-GSEA", deboard(R"({"passenger":"p-1","merged":true,)"
                        R"("flight":{"air_spring_kpa":[3.0],"auto_mode_s":1800}})")));
  EXPECT_FALSE(fleet::flight_contribution(
      "C-GSEA", deboard(R"({"passenger":"p-1","merged":true,)"
                        R"("flight":{"air_spring_kpa":[3.0,2.0],"auto_mode_s":-5}})")));
  fleet::AuditRow assign = deboard(kCounted);
  assign.kind = "assign";
  EXPECT_FALSE(fleet::flight_contribution("C-GSEA", assign));
  fleet::AuditRow no_seat = deboard(kCounted);
  no_seat.seat_id.reset();
  EXPECT_FALSE(fleet::flight_contribution("C-GSEA", no_seat));
}

TEST(FlightContribution, ABadValueIsPassedOnForTheGroundToRefuseByName) {
  const auto c = fleet::flight_contribution(
      "C-GSEA", deboard(R"({"passenger":"p-1","merged":true,)"
                        R"("flight":{"air_spring_kpa":[250.5,2.0],"auto_mode_s":60}})"));
  ASSERT_TRUE(c.has_value());
  const fleet::Status s = checked(*c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("250.5"), std::string::npos) << s.error().message;
}

}  // namespace
