// Canonical content and its hash: what makes a resend the same item and an edit a different one.
#include "fleet/content.hpp"

#include <gtest/gtest.h>

#include "fleet_test_support.hpp"

using fleet::ErrorCode;
using fleet::ItemKind;
using fleet_test::mixed_batch;
using fleet_test::record;

namespace {

fleet::ContentItem only_item(const fleet::Batch& batch) {
  auto items = fleet::canonical_items(batch);
  EXPECT_TRUE(items.ok()) << items.to_string();
  EXPECT_EQ(items->size(), 1u);
  return items->front();
}

fleet::Batch with_record(const fleet::MaintenanceRecord& r) {
  fleet::Batch b{.aircraft_id = fleet_test::kAircraft, .batch_seq = 1};
  b.records.push_back(r);
  return b;
}

}  // namespace

TEST(Content, Sha256OfTheEmptyStringIsTheKnownOne) {
  EXPECT_EQ(fleet::sha256_hex(""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(fleet::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Content, EveryKindInBatchOrderWithItsKey) {
  auto items = fleet::canonical_items(mixed_batch(1, 7));
  ASSERT_TRUE(items.ok()) << items.to_string();
  ASSERT_EQ(items->size(), 7u);
  const ItemKind order[] = {ItemKind::kRecord,   ItemKind::kCalibrationSet, ItemKind::kFinding,
                            ItemKind::kAuditRow, ItemKind::kContribution,   ItemKind::kInstallation,
                            ItemKind::kRemoval};
  for (std::size_t i = 0; i < items->size(); ++i) EXPECT_EQ((*items)[i].kind, order[i]);
  EXPECT_EQ((*items)[0].key, "12C-boot1-7");
  EXPECT_EQ((*items)[3].key, R"(["C-GSEA",7])");
  EXPECT_EQ((*items)[4].key, R"(["p-7","AC871-2026-03-01"])");
  for (const auto& item : *items) EXPECT_EQ(item.sha256.size(), 64u);
}

TEST(Content, JsonSpacingAndKeyOrderDoNotChangeTheHash) {
  auto a = record(1);
  auto b = record(1);
  b.details_json = R"({ "mat":"thesis" ,"sensors":[ {"gain":1.04,"id":29} ] })";
  EXPECT_EQ(only_item(with_record(a)).sha256, only_item(with_record(b)).sha256);
  EXPECT_EQ(only_item(with_record(a)).content, only_item(with_record(b)).content);
}

TEST(Content, AnyChangedFieldChangesTheHash) {
  const std::string base = only_item(with_record(record(1))).sha256;
  auto summary = record(1);
  summary.summary += ".";
  auto passed = record(1);
  passed.passed = false;
  auto details = record(1);
  details.details_json = R"({"sensors":[{"id":29,"gain":1.05}],"mat":"thesis"})";
  for (const auto& changed : {summary, passed, details}) {
    EXPECT_NE(only_item(with_record(changed)).sha256, base);
  }
  fleet::Batch other_aircraft = with_record(record(1));
  other_aircraft.aircraft_id = "C-FXYZ";
  EXPECT_NE(only_item(other_aircraft).sha256, base);
}

TEST(Content, CompositeKeysCannotBeForgedWithASeparator) {
  fleet::Batch a{.aircraft_id = "C-GSEA", .batch_seq = 1};
  a.contributions.push_back(fleet_test::contribution("p/1", "F", 3, 2, 1));
  fleet::Batch b{.aircraft_id = "C-GSEA", .batch_seq = 1};
  b.contributions.push_back(fleet_test::contribution("p", "1/F", 3, 2, 1));
  EXPECT_NE(only_item(a).key, only_item(b).key);
}

TEST(Content, RefusesBadValuesNamingTheItemAndField) {
  auto bad_seat = record(1);
  bad_seat.seat_id = "12Z";
  auto r = fleet::canonical_items(with_record(bad_seat));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("12C-boot1-1"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("12Z"), std::string::npos) << r.error().message;

  auto bad_json = record(1);
  bad_json.details_json = "{not json";
  EXPECT_EQ(fleet::canonical_items(with_record(bad_json)).code(), ErrorCode::kInvalidArgument);
  auto backwards = record(1);
  backwards.finished_ms = backwards.started_ms - 1;
  EXPECT_EQ(fleet::canonical_items(with_record(backwards)).code(), ErrorCode::kInvalidArgument);
  auto kind = record(1);
  kind.kind = "repaint";
  EXPECT_EQ(fleet::canonical_items(with_record(kind)).code(), ErrorCode::kInvalidArgument);

  fleet::Batch no_seq = with_record(record(1));
  no_seq.batch_seq = 0;
  EXPECT_EQ(fleet::canonical_items(no_seq).code(), ErrorCode::kInvalidArgument);
  fleet::Batch lower = with_record(record(1));
  lower.aircraft_id = "c-gsea";
  EXPECT_EQ(fleet::canonical_items(lower).code(), ErrorCode::kInvalidArgument);

  fleet::Batch pressure{.aircraft_id = "C-GSEA", .batch_seq = 1};
  pressure.contributions.push_back(fleet_test::contribution("p", "F", -0.5, 2, 1));
  EXPECT_EQ(fleet::canonical_items(pressure).code(), ErrorCode::kInvalidArgument);
}
