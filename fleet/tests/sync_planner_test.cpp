#include "fleet/sync_planner.hpp"

#include <gtest/gtest.h>

#include "fleet_test_support.hpp"

namespace {

using fleet::BatchReply;
using fleet::SyncPlanner;
using fleet_test::kAircraft;
using fleet_test::record;

fleet::Batch records(int first, int count) {
  fleet::Batch b{.aircraft_id = kAircraft};
  for (int n = first; n < first + count; ++n) b.records.push_back(record(n));
  return b;
}

BatchReply reply(std::int64_t seq, std::int64_t confirmed) {
  return BatchReply{.aircraft_id = kAircraft, .batch_seq = seq, .confirmed_seq = confirmed};
}

SyncPlanner planner_with(int batches) {
  SyncPlanner p(fleet::UplinkState{.aircraft_id = kAircraft}, {.first_ms = 500, .max_ms = 4000});
  for (int i = 0; i < batches; ++i) p.add(records(i * 10, 2));
  return p;
}

TEST(CutBatches, ItemsAreCutInBatchOrderAtMostMaxItemsEach) {
  fleet::Batch all = records(0, 5);
  all.audit_rows.push_back({.cabin_audit_id = 1, .actor = "hub", .kind = "phase"});
  all.audit_rows.push_back({.cabin_audit_id = 2, .actor = "hub", .kind = "phase"});
  const auto cut = fleet::cut_batches(all, 3);
  ASSERT_EQ(cut.size(), 3u);  // 7 items: 3 + 3 + 1
  EXPECT_EQ(cut[0].records.size(), 3u);
  EXPECT_EQ(cut[1].records.size(), 2u);
  EXPECT_EQ(cut[1].audit_rows.size(), 1u);
  EXPECT_EQ(cut[2].audit_rows[0].cabin_audit_id, 2);
  EXPECT_TRUE(fleet::cut_batches(fleet::Batch{}, 3).empty());
}

TEST(SyncPlanner, BatchesAreNumberedFromNextSeqAndSentInOrder) {
  SyncPlanner p = planner_with(3);
  ASSERT_NE(p.next_to_send(0), nullptr);
  EXPECT_EQ(p.next_to_send(0)->batch_seq, 1);
  EXPECT_EQ(p.next_to_send(0)->aircraft_id, kAircraft);
  p.on_reply(reply(1, 1), 0);
  EXPECT_EQ(p.next_to_send(0)->batch_seq, 2);
  EXPECT_EQ(p.pending_batches(), 2u);
  p.on_reply(reply(2, 2), 0);
  p.on_reply(reply(3, 3), 0);
  EXPECT_EQ(p.next_to_send(0), nullptr);
  EXPECT_EQ(p.state().confirmed_seq, 3);
  EXPECT_EQ(p.state().next_seq, 4);
}

TEST(SyncPlanner, AnEmptyBatchIsNotKept) {
  SyncPlanner p = planner_with(0);
  p.add(fleet::Batch{});
  EXPECT_EQ(p.pending_batches(), 0u);
  EXPECT_EQ(p.state().next_seq, 1);
}

TEST(SyncPlanner, AFailureBacksOffDoublingThenResendsFromConfirmedPlusOne) {
  SyncPlanner p = planner_with(3);
  p.on_reply(reply(1, 1), 0);
  p.on_failure(1000);  // sending 2 failed
  EXPECT_EQ(p.next_to_send(1499), nullptr);
  ASSERT_NE(p.next_to_send(1500), nullptr);
  EXPECT_EQ(p.next_to_send(1500)->batch_seq, 2);
  p.on_failure(1500);  // 1000 ms
  EXPECT_EQ(p.retry_at_ms(), 2500);
  p.on_failure(2500);  // 2000
  p.on_failure(4500);  // 4000, the cap
  p.on_failure(8500);  // still 4000
  EXPECT_EQ(p.retry_at_ms(), 12500);
  p.on_reply(reply(2, 2), 12500);
  EXPECT_EQ(p.failures_in_a_row(), 0);
  EXPECT_EQ(p.next_to_send(12500)->batch_seq, 3);
}

TEST(SyncPlanner, AReplyLostAfterALaterBatchWasStoredResendsFromTheConfirmedOne) {
  SyncPlanner p = planner_with(3);
  p.on_reply(reply(1, 1), 0);
  // batch 2 stored on the ground but its reply lost; the planner does not know and resends it
  p.on_failure(0);
  EXPECT_EQ(p.next_to_send(500)->batch_seq, 2);
  p.on_reply(reply(2, 2), 500);  // duplicates, confirmed
  EXPECT_EQ(p.next_to_send(500)->batch_seq, 3);
}

TEST(SyncPlanner, AGroundThatLacksEarlierBatchesGetsThemAgain) {
  SyncPlanner p = planner_with(4);
  p.on_reply(reply(1, 1), 0);
  p.on_reply(reply(2, 2), 0);
  p.on_reply(reply(3, 3), 0);
  EXPECT_EQ(p.pending_batches(), 1u);
  // Batches are forgotten once confirmed, so only unconfirmed ones can be sent again:
  SyncPlanner q = planner_with(4);
  q.on_reply(reply(1, 1), 0);
  q.on_reply(reply(3, 1), 0);  // 3 stored, but the ground has no 2 (restored from a backup)
  ASSERT_NE(q.next_to_send(0), nullptr);
  EXPECT_EQ(q.next_to_send(0)->batch_seq, 2);
  q.on_reply(reply(2, 3), 0);
  EXPECT_EQ(q.next_to_send(0)->batch_seq, 4);
}

TEST(SyncPlanner, AConfirmationNeverMovesBack) {
  SyncPlanner p = planner_with(3);
  p.on_reply(reply(2, 2), 0);
  p.on_reply(reply(1, 1), 0);  // a late reply
  EXPECT_EQ(p.state().confirmed_seq, 2);
  EXPECT_EQ(p.next_to_send(0)->batch_seq, 3);
}

TEST(UplinkState, TheStateSurvivesItsFileFormat) {
  SyncPlanner p = planner_with(3);
  p.on_reply(reply(1, 1), 0);
  p.mutable_state().marks = {.record_rowid = 41, .calibration_rowid = 3, .audit_id = 977};
  auto back = fleet::state_from_json(fleet::state_to_json(p.state()));
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(back->marks, p.state().marks);
  EXPECT_EQ(back->next_seq, 4);
  EXPECT_EQ(back->confirmed_seq, 1);
  ASSERT_EQ(back->pending.size(), 2u);
  EXPECT_EQ(back->pending.at(2).records[1].record_id, p.state().pending.at(2).records[1].record_id);
  SyncPlanner resumed(std::move(*back));
  EXPECT_EQ(resumed.next_to_send(0)->batch_seq, 2);
  const auto bad = fleet::state_from_json(R"({"format": "gate-uplink-state"})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.code(), fleet::ErrorCode::kInvalidArgument);
}

}  // namespace
