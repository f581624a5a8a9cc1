// The exactly-once verdicts without a database: the plan's key order, and judge() given what the
// ledger claimed and stored.
#include "fleet/ingest_plan.hpp"

#include <gtest/gtest.h>

#include "fleet_test_support.hpp"

using fleet::ItemKey;
using fleet::ItemKind;
using fleet::ItemOutcome;
using fleet_test::record;

namespace {

fleet::Batch records_batch(const std::vector<fleet::MaintenanceRecord>& records) {
  fleet::Batch b{.aircraft_id = fleet_test::kAircraft, .batch_seq = 1};
  b.records = records;
  return b;
}

std::set<ItemKey> claim_all(const fleet::IngestPlan& plan) {
  std::set<ItemKey> claimed;
  for (std::size_t i : plan.claims) claimed.insert(plan.key_of(i));
  return claimed;
}

}  // namespace

TEST(IngestPlan, ClaimsEachKeyOnceInKeyOrderWhateverTheBatchOrder) {
  auto plan = fleet::plan_ingest(records_batch({record(3), record(1), record(2), record(1)}));
  ASSERT_TRUE(plan.ok()) << plan.to_string();
  ASSERT_EQ(plan->claims.size(), 3u);
  EXPECT_EQ(plan->items[plan->claims[0]].key, "12C-boot1-1");
  EXPECT_EQ(plan->claims[0], 1u);  // the first of the two record 1s leads its key
  EXPECT_EQ(plan->items[plan->claims[1]].key, "12C-boot1-2");
  EXPECT_EQ(plan->items[plan->claims[2]].key, "12C-boot1-3");
  EXPECT_EQ(plan->seat_ids, std::vector<std::string>{"12C"});
}

TEST(IngestPlan, ANewBatchIsInsertedWhole) {
  auto plan = fleet::plan_ingest(fleet_test::mixed_batch(1, 1));
  ASSERT_TRUE(plan.ok());
  auto v = fleet::judge(*plan, claim_all(*plan), {});
  ASSERT_TRUE(v.ok()) << v.to_string();
  EXPECT_EQ(v->counts, (fleet::IngestCounts{7, 0, 0}));
  EXPECT_EQ(v->to_store.size(), 7u);
  EXPECT_TRUE(v->conflicts.empty());
}

TEST(IngestPlan, TheSameItemTwiceInOneBatchIsOneInsertAndOneDuplicate) {
  auto plan = fleet::plan_ingest(records_batch({record(1), record(1)}));
  ASSERT_TRUE(plan.ok());
  auto v = fleet::judge(*plan, claim_all(*plan), {});
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->outcomes, (std::vector{ItemOutcome::kInserted, ItemOutcome::kDuplicate}));
  EXPECT_EQ(v->to_store, std::vector<std::size_t>{0});
}

TEST(IngestPlan, AStoredKeyWithTheSameHashIsADuplicateAndOtherHashAConflict) {
  auto changed = record(2);
  changed.summary = "sensor 29 out of limits";
  auto plan = fleet::plan_ingest(records_batch({record(1), changed}));
  ASSERT_TRUE(plan.ok());
  const std::string stored_hash_of_2 = "aa";  // whatever was stored first for record 2
  std::map<ItemKey, std::string> stored = {
      {plan->key_of(0), plan->items[0].sha256},
      {plan->key_of(1), stored_hash_of_2},
  };
  auto v = fleet::judge(*plan, {}, stored);
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->outcomes, (std::vector{ItemOutcome::kDuplicate, ItemOutcome::kConflict}));
  EXPECT_TRUE(v->to_store.empty());
  ASSERT_EQ(v->conflicts, std::vector<std::size_t>{1});
  EXPECT_EQ(v->conflict_stored_sha256, std::vector<std::string>{"aa"});
}

TEST(IngestPlan, TwoVersionsOfOneIdInOneNewBatchKeepTheFirstAndFlagTheSecond) {
  auto second = record(1);
  second.passed = false;
  auto plan = fleet::plan_ingest(records_batch({record(1), second, second}));
  ASSERT_TRUE(plan.ok());
  auto v = fleet::judge(*plan, claim_all(*plan), {});
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v->outcomes,
            (std::vector{ItemOutcome::kInserted, ItemOutcome::kConflict, ItemOutcome::kConflict}));
  EXPECT_EQ(v->conflicts.size(), 1u);  // kept once per distinct content
  EXPECT_EQ(v->conflict_stored_sha256[0], plan->items[0].sha256);
  EXPECT_EQ(v->counts, (fleet::IngestCounts{1, 0, 2}));
}

TEST(IngestPlan, AKeyNeitherClaimedNorStoredIsAnInternalError) {
  auto plan = fleet::plan_ingest(records_batch({record(1)}));
  ASSERT_TRUE(plan.ok());
  EXPECT_EQ(fleet::judge(*plan, {}, {}).code(), fleet::ErrorCode::kInternal);
}
