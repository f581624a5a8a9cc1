// Exactly once on a real PostgreSQL: a new batch is stored whole, a resent or reordered batch
// changes nothing, the same id with other content is kept as a conflict and never overwrites,
// and the aircraft's last confirmed batch follows the batches stored without a gap.
#include <gtest/gtest.h>

#include <algorithm>

#include "fleet/unit_calibration_query.hpp"
#include "fleet_db_fixture.hpp"

using fleet::ItemKind;
using fleet::ItemOutcome;
using fleet_test::FleetDb;
using fleet_test::mixed_batch;
using fleet_test::record;

namespace {

fleet::Batch records_batch(std::int64_t seq, int first, int count) {
  fleet::Batch b{.aircraft_id = fleet_test::kAircraft, .batch_seq = seq};
  for (int n = first; n < first + count; ++n) b.records.push_back(record(n));
  return b;
}

}  // namespace

TEST_F(FleetDb, ANewBatchStoresEveryKindOnceAndIsConfirmed) {
  auto report = store().ingest(mixed_batch(1, 1));
  ASSERT_TRUE(report.ok()) << report.to_string();
  EXPECT_EQ(report->counts, (fleet::IngestCounts{7, 0, 0}));
  EXPECT_TRUE(report->batch_was_new);
  EXPECT_EQ(report->confirmed_seq, 1);
  for (int k = 0; k < fleet::kItemKindCount; ++k) {
    EXPECT_EQ(count(static_cast<ItemKind>(k)), 1) << to_string(static_cast<ItemKind>(k));
  }
  auto stored = store().maintenance_record("12C-boot1-1");
  ASSERT_TRUE(stored.ok()) << stored.to_string();
  EXPECT_EQ(stored->summary, "all 72 sensors within limits");
  EXPECT_EQ(stored->started_ms, record(1).started_ms);
  auto profile = store().profile("p-1");
  ASSERT_TRUE(profile.ok()) << profile.to_string();
  EXPECT_EQ(profile->flights, 1u);
  EXPECT_DOUBLE_EQ(profile->air_spring_kpa[0], 3.1);
}

TEST_F(FleetDb, AResentBatchIsAllDuplicatesAndChangesNothing) {
  ASSERT_TRUE(store().ingest(mixed_batch(1, 1)).ok());
  auto again = store().ingest(mixed_batch(1, 1));
  ASSERT_TRUE(again.ok()) << again.to_string();
  EXPECT_EQ(again->counts, (fleet::IngestCounts{0, 7, 0}));
  EXPECT_FALSE(again->batch_was_new);
  EXPECT_EQ(again->confirmed_seq, 1);
  for (int k = 0; k < fleet::kItemKindCount; ++k) EXPECT_EQ(count(static_cast<ItemKind>(k)), 1);
  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok());
  EXPECT_TRUE(conflicts->empty());
}

TEST_F(FleetDb, ReorderedAndOverlappingBatchesStoreEachItemOnce) {
  // Batches 1..4 of 20 records each, overlapping by 10, sent 3, 1, 4, 2, then 2 and 3 again with
  // their records reversed.
  std::vector<fleet::Batch> batches;
  for (int seq = 1; seq <= 4; ++seq) batches.push_back(records_batch(seq, 1 + 10 * (seq - 1), 20));
  std::size_t inserted = 0;
  std::size_t duplicates = 0;
  for (int i : {2, 0, 3, 1}) {
    auto r = store().ingest(batches[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(r.ok()) << r.to_string();
    inserted += r->counts.inserted;
    duplicates += r->counts.duplicates;
  }
  for (int i : {1, 2}) {
    fleet::Batch reversed = batches[static_cast<std::size_t>(i)];
    std::reverse(reversed.records.begin(), reversed.records.end());
    auto r = store().ingest(reversed);
    ASSERT_TRUE(r.ok()) << r.to_string();
    EXPECT_EQ(r->counts, (fleet::IngestCounts{0, 20, 0}));
    duplicates += r->counts.duplicates;
  }
  EXPECT_EQ(inserted, 50u);  // records 1..50
  EXPECT_EQ(duplicates, 30u + 40u);
  EXPECT_EQ(count(ItemKind::kRecord), 50);
  auto sync = store().sync_state(fleet_test::kAircraft);
  ASSERT_TRUE(sync.ok()) << sync.to_string();
  EXPECT_EQ(sync->confirmed_seq, 4);
  EXPECT_EQ(sync->highest_seq, 4);
}

TEST_F(FleetDb, ABatchAfterAGapIsStoredButConfirmedOnlyWhenTheGapFills) {
  auto third = store().ingest(records_batch(3, 30, 2));
  ASSERT_TRUE(third.ok()) << third.to_string();
  EXPECT_EQ(third->counts.inserted, 2u);
  EXPECT_EQ(third->confirmed_seq, 0);
  ASSERT_EQ(store().ingest(records_batch(1, 10, 2))->confirmed_seq, 1);
  ASSERT_EQ(store().ingest(records_batch(2, 20, 2))->confirmed_seq, 3);
  EXPECT_EQ(store().sync_state(fleet_test::kAircraft)->highest_seq, 3);
}

TEST_F(FleetDb, TheSameIdWithOtherContentIsKeptAsAConflictNeverAnOverwrite) {
  ASSERT_TRUE(store().ingest(records_batch(1, 1, 2)).ok());
  const std::string first_hash = *store().ledger_sha256(ItemKind::kRecord, "12C-boot1-2");

  fleet::Batch edited = records_batch(2, 2, 2);  // record 2 changed, record 3 new
  edited.records[0].summary = "sensor 29 out of limits";
  edited.records[0].passed = false;
  auto report = store().ingest(edited);
  ASSERT_TRUE(report.ok()) << report.to_string();
  EXPECT_EQ(report->outcomes, (std::vector{ItemOutcome::kConflict, ItemOutcome::kInserted}));
  EXPECT_EQ(report->confirmed_seq, 2);  // a conflict is stored too: resending cannot help

  auto stored = store().maintenance_record("12C-boot1-2");
  ASSERT_TRUE(stored.ok());
  EXPECT_EQ(stored->summary, "all 72 sensors within limits");
  EXPECT_TRUE(stored->passed);
  EXPECT_EQ(*store().ledger_sha256(ItemKind::kRecord, "12C-boot1-2"), first_hash);

  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok()) << conflicts.to_string();
  ASSERT_EQ(conflicts->size(), 1u);
  const fleet::Conflict& c = conflicts->front();
  EXPECT_EQ(c.kind, ItemKind::kRecord);
  EXPECT_EQ(c.key, "12C-boot1-2");
  EXPECT_EQ(c.stored_sha256, first_hash);
  EXPECT_NE(c.received_sha256, first_hash);
  EXPECT_NE(c.received_content.find("sensor 29 out of limits"), std::string::npos);
  EXPECT_EQ(c.batch_seq, 2);

  // The same conflicting content again is counted but kept once.
  auto again = store().ingest(edited);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->counts, (fleet::IngestCounts{0, 1, 1}));
  EXPECT_EQ(store().conflicts()->size(), 1u);
}

TEST_F(FleetDb, ItemRowsRefuseUpdateAndDelete) {
  ASSERT_TRUE(store().ingest(records_batch(1, 1, 1)).ok());
  auto update = store().connection().run(
      "UPDATE maintenance_records SET summary = 'edited' WHERE record_id = $1",
      {std::string("12C-boot1-1")});
  ASSERT_FALSE(update.ok());
  EXPECT_EQ(update.code(), fleet::ErrorCode::kConstraint) << update.to_string();
  EXPECT_NE(update.error().message.find("append-only"), std::string::npos);
  auto erase = store().connection().run("DELETE FROM ingest_ledger");
  EXPECT_EQ(erase.code(), fleet::ErrorCode::kConstraint) << erase.to_string();
}

TEST_F(FleetDb, AnInvalidItemRefusesTheWholeBatchBeforeAnySql) {
  fleet::Batch b = records_batch(1, 1, 3);
  b.records[2].seat_id = "0A";
  auto report = store().ingest(b);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.code(), fleet::ErrorCode::kInvalidArgument);
  EXPECT_EQ(count(ItemKind::kRecord), 0);
  EXPECT_EQ(store().sync_state(fleet_test::kAircraft).code(), fleet::ErrorCode::kNotFound);
}

TEST_F(FleetDb, ProfilesMergeEveryFlightsContributionWhateverTheirArrival) {
  // Three flights' contributions for one passenger, in three batches sent out of order, one
  // resent.
  const auto c1 = fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 1'000'000);
  const auto c2 = fleet_test::contribution("p-7f3a", "AC872-2026-03-02", 4.0, 1.0, 3'000'000);
  const auto c3 = fleet_test::contribution("p-7f3a", "AC873-2026-03-03", 9.0, 9.0, 0);
  std::int64_t seq = 0;
  for (const auto* c : {&c2, &c3, &c1, &c2}) {
    fleet::Batch b{.aircraft_id = fleet_test::kAircraft, .batch_seq = ++seq};
    b.contributions.push_back(*c);
    ASSERT_TRUE(store().ingest(b).ok());
  }
  auto profile = store().profile("p-7f3a");
  ASSERT_TRUE(profile.ok()) << profile.to_string();
  fleet::ProfileMerge expected("p-7f3a");
  for (const auto* c : {&c1, &c2, &c3}) expected.add(*c);
  EXPECT_EQ(*profile, expected.result());
  EXPECT_EQ(profile->flights, 3u);
  EXPECT_DOUBLE_EQ(profile->air_spring_kpa[0], (3.0 * 1 + 4.0 * 3) / 4);
  EXPECT_EQ(store().profile("p-nobody").code(), fleet::ErrorCode::kNotFound);
}

namespace {

fleet::CalibrationSet unit_set(const std::string& set_id, const std::string& seat,
                               const std::string& unit, fleet::TimeMs created_ms) {
  return {.set_id = set_id,
          .seat_id = seat,
          .mat_name = "thesis",
          .created_ms = created_ms,
          .calibration_json = R"({"gains": [1.0], "unit": ")" + unit + R"("})"};
}

TEST_F(FleetDb, AnAircraftGetsTheLatestSetOfEachUnitInstalledThereMadeElsewhere) {
  const fleet::TimeMs t = fleet_test::kNowMs;
  fleet::Batch a{.aircraft_id = "C-GSEA", .batch_seq = 1};
  for (const auto& [unit, seat] :
       {std::pair{"SU-1", "12C"}, std::pair{"SU-2", "14A"}, std::pair{"SU-3", "1A"}}) {
    a.installations.push_back({.installation_id = std::string("a-") + unit,
                               .unit_serial = unit,
                               .seat_id = seat,
                               .from_ms = t});
  }
  a.calibration_sets = {
      unit_set("12C-1-1-cal", "12C", "SU-1", t + 1), unit_set("12C-1-2-cal", "12C", "SU-1", t + 5),
      unit_set("14A-1-1-cal", "14A", "SU-2", t + 2), unit_set("1A-1-1-cal", "1A", "SU-3", t + 3)};
  FLEET_ASSERT_OK(store().ingest(a));
  // All three move to C-FTJP; SU-3 leaves it again, SU-2 is recalibrated there, SU-4 has no set.
  fleet::Batch b{.aircraft_id = "C-FTJP", .batch_seq = 1};
  for (const auto& [unit, seat] : {std::pair{"SU-1", "3B"}, std::pair{"SU-2", "5D"},
                                   std::pair{"SU-3", "6E"}, std::pair{"SU-4", "7F"}}) {
    b.installations.push_back({.installation_id = std::string("b-") + unit,
                               .unit_serial = unit,
                               .seat_id = seat,
                               .from_ms = t + 100});
  }
  b.removals.push_back({.installation_id = "b-SU-3", .to_ms = t + 150});
  b.calibration_sets = {unit_set("5D-1-1-cal", "5D", "SU-2", t + 200)};
  FLEET_ASSERT_OK(store().ingest(b));

  auto here = fleet::unit_calibrations_for(store().connection(), "C-FTJP", 200);
  ASSERT_TRUE(here.ok()) << here.to_string();
  ASSERT_EQ(here->size(), 1u);
  const fleet::UnitCalibration& s = here->front();
  EXPECT_EQ(s.unit, "SU-1");
  EXPECT_EQ(s.installed_seat_id, "3B");
  EXPECT_EQ(s.aircraft_id, "C-GSEA");
  EXPECT_EQ(s.seat_id, "12C");
  EXPECT_EQ(s.set_id, "12C-1-2-cal");  // the latest of SU-1's
  EXPECT_EQ(s.created_ms, t + 5);
  EXPECT_NE(s.calibration_json.find(R"("unit": "SU-1")"), std::string::npos) << s.calibration_json;
  // C-GSEA has none of them any more; the limit is kept.
  auto there = fleet::unit_calibrations_for(store().connection(), "C-GSEA", 200);
  ASSERT_TRUE(there.ok()) << there.to_string();
  EXPECT_TRUE(there->empty());
  EXPECT_TRUE(fleet::unit_calibrations_for(store().connection(), "C-FTJP", 0)->empty());
}

}  // namespace
