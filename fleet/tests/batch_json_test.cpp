#include "fleet/batch_json.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fleet_test_support.hpp"

namespace {

using fleet_test::mixed_batch;

void expect_same(const fleet::Batch& a, const fleet::Batch& b) {
  // The canonical items carry every field, so equal lists mean equal batches.
  auto ca = fleet::canonical_items(a);
  auto cb = fleet::canonical_items(b);
  ASSERT_TRUE(ca.ok()) << ca.to_string();
  ASSERT_TRUE(cb.ok()) << cb.to_string();
  ASSERT_EQ(ca->size(), cb->size());
  for (std::size_t i = 0; i < ca->size(); ++i) {
    EXPECT_EQ((*ca)[i].content, (*cb)[i].content);
    EXPECT_EQ((*ca)[i].key, (*cb)[i].key);
  }
  EXPECT_EQ(a.aircraft_id, b.aircraft_id);
  EXPECT_EQ(a.batch_seq, b.batch_seq);
}

TEST(BatchJson, EveryKindSurvivesTheRoundTrip) {
  fleet::Batch batch = mixed_batch(7, 3);
  batch.findings.push_back({.finding_id = "hub-f9",
                            .seat_id = "14A",
                            .time_ms = 5,
                            .code = "seat_silent",
                            .detail = "no status for 60 s"});
  batch.audit_rows.push_back({.cabin_audit_id = 4,
                              .time_ms = 6,
                              .actor = "hub",
                              .kind = "phase",
                              .seat_id = std::nullopt,
                              .detail = "cruise"});
  const auto back = fleet::batch_from_json(fleet::batch_to_json(batch));
  ASSERT_TRUE(back.ok()) << back.to_string();
  expect_same(batch, *back);
  EXPECT_EQ(back->records[0].details_json, batch.records[0].details_json);  // byte for byte
  EXPECT_EQ(back->findings[1].seat_id, "14A");
  EXPECT_FALSE(back->audit_rows[1].seat_id.has_value());
  EXPECT_EQ(back->contributions[0].air_spring_kpa, batch.contributions[0].air_spring_kpa);
}

TEST(BatchJson, AnEmptyBatchAndLeftOutKindsAreEmptyLists) {
  const auto back = fleet::batch_from_json(
      R"({"format": "fleet-batch", "aircraft_id": "C-GSEA", "batch_seq": 2})");
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(back->item_count(), 0u);
  EXPECT_EQ(back->batch_seq, 2);
}

TEST(BatchJson, AMissingFieldIsNamedWithItsItem) {
  nlohmann::json doc = nlohmann::json::parse(fleet::batch_to_json(mixed_batch(1, 1)));
  doc["records"][0].erase("seat_id");
  const auto back = fleet::batch_from_json(doc.dump());
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.code(), fleet::ErrorCode::kInvalidArgument);
  EXPECT_EQ(back.error().message, "batch: records[0]: missing field 'seat_id'");
}

TEST(BatchJson, AFieldOfTheWrongTypeIsNamed) {
  nlohmann::json doc = nlohmann::json::parse(fleet::batch_to_json(mixed_batch(1, 1)));
  doc["audit_rows"][0]["cabin_audit_id"] = "seven";
  const auto back = fleet::batch_from_json(doc.dump());
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.error().message,
            "batch: audit_rows[0]: field 'cabin_audit_id' has the wrong type (string)");
}

TEST(BatchJson, NotJsonAnotherFormatOrAKindNotAListAreRefused) {
  for (const char* text : {"{\"format\": \"fleet-batch\", \"aircraft_id\": ", "[1, 2]",
                           R"({"format": "fleet-batch-reply", "aircraft_id": "A", "batch_seq": 1})",
                           R"({"format": "fleet-batch", "aircraft_id": "A", "batch_seq": 1,
                               "records": {}})"}) {
    const auto back = fleet::batch_from_json(text);
    ASSERT_FALSE(back.ok()) << text;
    EXPECT_EQ(back.code(), fleet::ErrorCode::kInvalidArgument);
    EXPECT_EQ(back.error().message.rfind("batch", 0), 0u) << back.error().message;
  }
}

TEST(BatchJson, TextThatIsNotUtf8TravelsReplacedRatherThanStoppingTheSync) {
  fleet::Batch batch = mixed_batch(1, 1);
  batch.records[0].summary = "bad \xff byte";
  const auto back = fleet::batch_from_json(fleet::batch_to_json(batch));
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(back->records[0].summary, "bad \xEF\xBF\xBD byte");
}

TEST(BatchJson, TheReplySurvivesTheRoundTrip) {
  const fleet::BatchReply reply{.aircraft_id = "C-GSEA",
                                .batch_seq = 9,
                                .counts = {.inserted = 3, .duplicates = 2, .conflicts = 1},
                                .batch_was_new = true,
                                .confirmed_seq = 8};
  const auto back = fleet::reply_from_json(fleet::reply_to_json(reply));
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(*back, reply);
  const auto bad = fleet::reply_from_json(R"({"format": "fleet-batch-reply"})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "reply: missing field 'aircraft_id'");
}

}  // namespace
