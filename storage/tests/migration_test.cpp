// Migrations: an empty file becomes the latest schema; a file written by the v1 hub (made here
// with the shipped v1 SQL) keeps its rows and gains what v2 adds; a file from a newer hub is
// refused untouched; a step that fails leaves the file at the version before it.
#include <gtest/gtest.h>

#include <set>

#include "storage/cabin_store.hpp"
#include "storage/schema.hpp"
#include "storage_test_support.hpp"

using storage::CabinStore;
using storage::Database;
using storage::ErrorCode;
using storage::MaintenanceKind;
using storage_test::kNowMs;
using storage_test::TempDb;

namespace {

std::set<std::string> schema_objects(Database& db) {
  std::set<std::string> names;
  auto stmt = db.prepare("SELECT name FROM sqlite_schema WHERE name NOT LIKE 'sqlite_%'");
  if (!stmt.ok()) return names;
  while (true) {
    auto row = stmt->step();
    if (!row.ok() || !*row) return names;
    names.insert(stmt->column_text(0));
  }
}

int version_of(const std::string& path) {
  auto db = Database::open(path);
  if (!db.ok()) return -1;
  auto version = db->user_version();
  return version.ok() ? *version : -1;
}

// What the v1 hub left behind: its schema and a few rows, written with its own SQL.
void make_v1_database(const std::string& path) {
  auto db = Database::open(path);
  ASSERT_OK(db);
  ASSERT_OK(storage::migrate(*db, 1));
  auto run = [&](std::string_view sql, auto... values) {
    auto stmt = db->prepare(sql);
    ASSERT_OK(stmt);
    int index = 1;
    (stmt->bind(index++, values), ...);
    ASSERT_OK(stmt->run());
  };
  run("INSERT INTO seats VALUES (?1, ?2, ?3, ?4)", "12C", "thesis", kNowMs - 5000, kNowMs);
  run("INSERT INTO profiles VALUES (?1, ?2, ?3, ?4, ?5)", "p-7f3a", "mergl", 0.5,
      R"({"lumbar_kpa":[3.1,2.4]})", kNowMs);
  run("INSERT INTO maintenance_records VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
      "12C-boot1-1", "12C", "recalibrate", kNowMs - 100, kNowMs, 1, "ok", R"({"n":72})",
      std::int64_t{100}, kNowMs);
  run("INSERT INTO audit_log (time_ms, actor, kind, seat_id, detail) VALUES (?1, ?2, ?3, ?4, ?5)",
      kNowMs, "crew:FA1", "lockout", "12C", "locked for taxi");
}

}  // namespace

TEST(Migration, ShipsAtLeastTwoVersionsNumberedFromOne) {
  const auto steps = storage::migrations();
  ASSERT_GE(steps.size(), 2u);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].version, static_cast<int>(i) + 1);
  }
  EXPECT_EQ(storage::latest_schema_version(), steps.back().version);
}

TEST(Migration, FromAnEmptyFileCreatesEveryTableAtTheLatestVersion) {
  TempDb file;
  {
    auto store = CabinStore::open(file.path());
    ASSERT_OK(store);
    const auto names = schema_objects(store->database());
    for (const char* table : {"seats", "profiles", "maintenance_records", "audit_log",
                              "calibration_sets", "seat_installations"}) {
      EXPECT_EQ(names.count(table), 1u) << table;
    }
  }
  EXPECT_EQ(version_of(file.path()), storage::latest_schema_version());
}

TEST(Migration, StopsAtTheTargetVersionAndContinuesLater) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  ASSERT_OK(storage::migrate(*db, 1));
  EXPECT_EQ(*db->user_version(), 1);
  EXPECT_EQ(schema_objects(*db).count("calibration_sets"), 0u);
  ASSERT_OK(storage::migrate(*db, 2));
  EXPECT_EQ(*db->user_version(), 2);
  EXPECT_EQ(schema_objects(*db).count("calibration_sets"), 1u);
  EXPECT_EQ(schema_objects(*db).count("audit_by_seat"), 1u);
  ASSERT_OK(storage::migrate(*db));
  EXPECT_EQ(*db->user_version(), 3);
  EXPECT_EQ(schema_objects(*db).count("seat_installations"), 1u);
}

TEST(Migration, FromVersionOneKeepsEveryRowAndAddsCalibrationSets) {
  TempDb file;
  make_v1_database(file.path());
  ASSERT_EQ(version_of(file.path()), 1);

  auto store = CabinStore::open(file.path(), storage_test::hub_options());
  ASSERT_OK(store);
  EXPECT_EQ(*store->database().user_version(), storage::latest_schema_version());

  auto seat = store->seat("12C");
  ASSERT_OK(seat);
  EXPECT_EQ(seat->mat_name, "thesis");
  EXPECT_EQ(seat->first_seen_ms, kNowMs - 5000);
  auto profile = store->profile("p-7f3a");
  ASSERT_OK(profile);
  EXPECT_EQ(profile->ideal_model, storage::IdealModel::kMergl);
  EXPECT_EQ(profile->learned_settings_json, R"({"lumbar_kpa":[3.1,2.4]})");
  auto record = store->maintenance_record("12C-boot1-1");
  ASSERT_OK(record);
  EXPECT_EQ(record->kind, MaintenanceKind::kRecalibrate);
  EXPECT_TRUE(record->passed);
  auto audit = store->audit({.seat_id = "12C"});  // served by v2's index
  ASSERT_OK(audit);
  ASSERT_EQ(audit->size(), 1u);
  EXPECT_EQ((*audit)[0].detail, "locked for taxi");

  // What v2 added works on the migrated file.
  auto saved = store->save_calibration({.set_id = "12C-boot1-cal1",
                                        .seat_id = "12C",
                                        .format_version = 1,
                                        .mat_name = "thesis",
                                        .created_ms = kNowMs,
                                        .calibration_json = R"({"gains":[1.0]})"});
  ASSERT_OK(saved);
  EXPECT_EQ(saved->version, 1);
  // And what v3 added: the set names no unit; a unit can be installed at the old seat.
  auto latest = store->latest_calibration("12C");
  ASSERT_OK(latest);
  EXPECT_EQ(latest->unit_serial, "");
  auto installed = store->install_unit("12C", "SU-1", kNowMs);
  ASSERT_OK(installed);
  EXPECT_TRUE(installed->changed);
}

TEST(Migration, ASchemaNewerThanThisBuildIsRefusedWithBothVersionsAndLeftUntouched) {
  TempDb file;
  {
    auto db = Database::open(file.path());
    ASSERT_OK(db);
    ASSERT_OK(storage::migrate(*db));
    ASSERT_OK(db->set_user_version(7));
  }
  auto store = CabinStore::open(file.path());
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kSchemaTooNew);
  const std::string& message = store.error().message;
  EXPECT_NE(message.find("schema version 7"), std::string::npos) << message;
  EXPECT_NE(message.find("(" + std::to_string(storage::latest_schema_version()) + ")"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find(file.path()), std::string::npos);
  EXPECT_EQ(version_of(file.path()), 7);
}

TEST(Migration, OpeningALatestFileAgainChangesNothing) {
  TempDb file;
  {
    auto store = CabinStore::open(file.path());
    ASSERT_OK(store);
    ASSERT_OK(store->upsert_seat("1A", "thesis", kNowMs));
  }
  auto store = CabinStore::open(file.path());
  ASSERT_OK(store);
  EXPECT_EQ(*store->database().user_version(), storage::latest_schema_version());
  ASSERT_OK(store->seat("1A"));
}

TEST(Migration, AFailingStepRollsBackAndLeavesThePreviousVersion) {
  TempDb file;
  make_v1_database(file.path());
  {
    // Something v2 wants to create is in the way, so v2's script fails half way.
    auto db = Database::open(file.path());
    ASSERT_OK(db);
    ASSERT_OK(db->exec_script("CREATE INDEX audit_by_seat ON audit_log (actor)", "block v2"));
  }
  auto store = CabinStore::open(file.path());
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().message.find("migrate to schema v2"), std::string::npos)
      << store.error().message;
  EXPECT_EQ(version_of(file.path()), 1);
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  EXPECT_EQ(schema_objects(*db).count("calibration_sets"), 0u);  // v2's first statement undone
}

TEST(Migration, AReadOnlyStoreNeverMigratesAndSaysTheHubWill) {
  TempDb file;
  make_v1_database(file.path());
  storage::StoreOptions options;
  options.database.read_only = true;
  auto store = CabinStore::open(file.path(), options);
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kSchemaTooOld) << store.to_string();
  EXPECT_EQ(version_of(file.path()), 1);
}
