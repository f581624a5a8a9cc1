#include "fleet/erasure_plan.hpp"

#include <gtest/gtest.h>

namespace {

using Strings = std::vector<std::string>;

TEST(ErasurePlan, APassengerTheHubHoldsIsAskedForAndOneItDoesNotIsConfirmed) {
  const auto steps = fleet::plan_erasures({"p-2", "p-1", "p-3", "p-1"}, {"p-1", "p-9"});
  EXPECT_EQ(steps.ask_hub, Strings{"p-1"});           // once, though asked twice
  EXPECT_EQ(steps.confirm, (Strings{"p-2", "p-3"}));  // sorted
}

TEST(ErasurePlan, NothingRequestedIsNothingToDo) {
  const auto steps = fleet::plan_erasures({}, {"p-1"});
  EXPECT_TRUE(steps.ask_hub.empty());
  EXPECT_TRUE(steps.confirm.empty());
}

TEST(ErasureJson, AListSurvivesTheRoundTripInEachFormat) {
  const fleet::ErasureList list{.aircraft_id = "C-GSEA", .passengers = {"p-7f3a", "p-91c2"}};
  for (auto format :
       {fleet::kErasuresFormat, fleet::kErasuresDoneFormat, fleet::kErasuresConfirmedFormat}) {
    const auto back = fleet::erasures_from_json(fleet::erasures_to_json(list, format), format);
    ASSERT_TRUE(back.ok()) << back.to_string();
    EXPECT_EQ(back->aircraft_id, "C-GSEA");
    EXPECT_EQ(back->passengers, list.passengers);
  }
}

TEST(ErasureJson, BadInputIsRefusedNamingWhatAndWhere) {
  const auto other = fleet::erasures_from_json(
      fleet::erasures_to_json({.aircraft_id = "C-GSEA"}, fleet::kErasuresFormat),
      fleet::kErasuresDoneFormat);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("fleet-erasures-done"), std::string::npos);
  const auto bad_id = fleet::erasures_from_json(
      R"({"format": "fleet-erasures", "aircraft_id": "C-GSEA", "passengers": ["p-1", "p 2"]})",
      fleet::kErasuresFormat);
  ASSERT_FALSE(bad_id.ok());
  EXPECT_NE(bad_id.error().message.find("passengers[1]"), std::string::npos)
      << bad_id.error().message;
  const auto no_list = fleet::erasures_from_json(
      R"({"format": "fleet-erasures", "aircraft_id": "C-GSEA"})", fleet::kErasuresFormat);
  ASSERT_FALSE(no_list.ok());
  EXPECT_NE(no_list.error().message.find("\"passengers\""), std::string::npos);
  EXPECT_FALSE(fleet::erasures_from_json("not json", fleet::kErasuresFormat).ok());
}

}  // namespace
