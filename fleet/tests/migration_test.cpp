// The schema from an empty database, an idempotent re-open, two servers migrating at once, and a
// database a newer build migrated left untouched.
#include <gtest/gtest.h>

#include <thread>

#include "fleet/schema.hpp"
#include "fleet_db_fixture.hpp"

using fleet_test::FleetDb;

namespace {

std::int64_t table_count(fleet::pg::Connection& db) {
  auto rows = db.run(
      "SELECT count(*) FROM information_schema.tables WHERE table_schema = 'public' AND "
      "table_type = 'BASE TABLE'");
  return rows.ok() ? rows->int64(0, 0) : -1;
}

}  // namespace

TEST(FleetSchema, ShipsVersionsNumberedFromOne) {
  const auto steps = fleet::migrations();
  ASSERT_GE(steps.size(), 1u);
  for (std::size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(steps[i].version, int(i) + 1);
  EXPECT_EQ(fleet::latest_schema_version(), steps.back().version);
}

TEST_F(FleetDb, AnEmptyDatabaseGetsEveryTableAtTheLatestVersion) {
  auto& db = store().connection();
  EXPECT_EQ(*fleet::schema_version(db), fleet::latest_schema_version());
  for (const char* table : {"aircraft", "seat_positions", "seat_units", "installations", "removals",
                            "passengers", "profile_contributions", "maintenance_records",
                            "calibration_sets", "findings", "cabin_audit", "ingest_ledger",
                            "ingest_conflicts", "ingest_batches", "sync_state", "fleet_schema"}) {
    auto rows = db.run("SELECT to_regclass($1) IS NOT NULL", {std::string(table)});
    ASSERT_TRUE(rows.ok()) << rows.to_string();
    EXPECT_TRUE(rows->boolean(0, 0)) << table;
  }
}

// unit_calibrations_for looks a unit's sets up by the unit their document names: an index, not
// a read of every set in the fleet (the planner is asked; nothing is timed).
TEST_F(FleetDb, AUnitsSetsAreFoundThroughAnIndexOnTheUnitTheyName) {
  auto& db = store().connection();
  FLEET_ASSERT_OK(db.exec("SET enable_seqscan = off", "plan"));
  auto plan = db.run(
      "EXPLAIN SELECT set_id FROM calibration_sets WHERE calibration ->> 'unit' = $1 "
      "ORDER BY created_ms DESC LIMIT 1",
      {std::string("SU-1042")});
  ASSERT_TRUE(plan.ok()) << plan.to_string();
  std::string text;
  for (int r = 0; r < plan->rows(); ++r) text += plan->text(r, 0) + "\n";
  EXPECT_NE(text.find("calibration_by_unit"), std::string::npos) << text;
}

TEST_F(FleetDb, ReopeningChangesNothingAndKeepsTheData) {
  ASSERT_TRUE(store().ingest(fleet_test::mixed_batch(1, 1)).ok());
  const std::int64_t tables = table_count(store().connection());
  for (int i = 0; i < 3; ++i) {
    auto again = open_store();
    ASSERT_TRUE(again.ok()) << again.to_string();
    EXPECT_EQ(*fleet::schema_version(again->connection()), fleet::latest_schema_version());
    EXPECT_EQ(table_count(again->connection()), tables);
  }
  auto versions = store().connection().run("SELECT count(*) FROM fleet_schema");
  ASSERT_TRUE(versions.ok());
  EXPECT_EQ(versions->int64(0, 0), fleet::latest_schema_version());
  EXPECT_EQ(count(fleet::ItemKind::kRecord), 1);
}

TEST_F(FleetDb, TwoServersMigratingAnEmptyDatabaseAtOnceMigrateItOnce) {
  FLEET_ASSERT_OK(server().create_database("fresh"));
  fleet::Status results[2];
  std::thread threads[2];
  for (int i = 0; i < 2; ++i) {
    threads[i] = std::thread([&, i] {
      auto s = fleet::FleetStore::open(server().conninfo("fresh"));
      results[i] = s.status();
    });
  }
  for (auto& t : threads) t.join();
  FLEET_ASSERT_OK(results[0]);
  FLEET_ASSERT_OK(results[1]);
  auto db = fleet::pg::Connection::connect(server().conninfo("fresh"));
  ASSERT_TRUE(db.ok());
  auto versions = db->run("SELECT count(*) FROM fleet_schema");
  ASSERT_TRUE(versions.ok()) << versions.to_string();
  EXPECT_EQ(versions->int64(0, 0), fleet::latest_schema_version());
}

TEST_F(FleetDb, ADatabaseFromANewerBuildIsRefusedUntouched) {
  const int newer = fleet::latest_schema_version() + 1;
  auto noted = store().connection().run(
      "INSERT INTO fleet_schema (version, description) VALUES ($1, 'from the future')",
      {fleet::pg::param(newer)});
  ASSERT_TRUE(noted.ok()) << noted.to_string();
  auto again = open_store();
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.code(), fleet::ErrorCode::kSchemaTooNew);
  EXPECT_NE(again.error().message.find(std::to_string(newer)), std::string::npos)
      << again.error().message;
  EXPECT_EQ(*fleet::schema_version(store().connection()), newer);
}
