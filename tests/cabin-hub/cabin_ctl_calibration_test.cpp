// cabin-ctl calibration as a process on a real SQLite file: what a technician at the panel sees of
// a seat's stored calibration sets. The database is made with the storage layer the hub uses; no
// hub and no DDS are needed (the command reads the file, read-only).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "storage/cabin_store.hpp"
#include "test_support/child_process.hpp"

namespace {

using nlohmann::json;

using CtlRun = test_support::RunResult;

CtlRun ctl(std::vector<std::string> args) {
  std::vector<std::string> argv = {CABIN_CTL};
  argv.insert(argv.end(), args.begin(), args.end());
  return test_support::run_to_end(std::move(argv), std::chrono::seconds(15));
}

class CabinCtlCalibration : public ::testing::Test {
 protected:
  void SetUp() override {
    db_ = test_support::unique_tmp_path("ctl-calibration") + ".db";
    storage::StoreOptions options;
    options.now_ms = [] { return std::int64_t{1797172120000}; };
    auto store = storage::CabinStore::open(db_, options);
    ASSERT_TRUE(store.ok()) << store.error().message;
    ASSERT_TRUE(store->upsert_seat("12C", "thesis-g5000-backrest", 1797172000000).ok());
    ASSERT_TRUE(store->upsert_seat("14A", "thesis-g5000-backrest", 1797172000000).ok());
    for (int v = 1; v <= 2; ++v) {
      storage::StoredCalibrationSet set;
      set.set_id = "12C-" + std::to_string(v) + "-cal";
      set.seat_id = "12C";
      set.mat_name = "thesis-g5000-backrest";
      set.created_ms = 1797172000000 + v;
      set.calibration_json = R"({"format":1,"gain":)" + std::to_string(v) + "}";
      ASSERT_TRUE(store->save_calibration(set).ok());
    }
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((db_ + suffix).c_str());
  }
  std::string db_;
};

TEST_F(CabinCtlCalibration, ListsEachStoredVersionOldestFirst) {
  const CtlRun r = ctl({"calibration", "12C", "--db", db_, "--json"});
  ASSERT_EQ(r.code, 0) << r.output;
  const json rows = json::parse(r.output, nullptr, false);
  ASSERT_TRUE(rows.is_array()) << r.output;
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0]["version"], 1);
  EXPECT_EQ(rows[0]["set_id"], "12C-1-cal");
  EXPECT_EQ(rows[1]["version"], 2);
  EXPECT_EQ(rows[1]["mat"], "thesis-g5000-backrest");
  // The table a technician reads names the same sets.
  const CtlRun table = ctl({"calibration", "12C", "--db", db_});
  ASSERT_EQ(table.code, 0) << table.output;
  EXPECT_NE(table.output.find("12C-2-cal"), std::string::npos) << table.output;
}

TEST_F(CabinCtlCalibration, PrintsOneVersionAsTheDocumentASeatLoads) {
  const CtlRun r = ctl({"calibration", "12C", "--version", "1", "--db", db_});
  ASSERT_EQ(r.code, 0) << r.output;
  const json document = json::parse(r.output, nullptr, false);
  ASSERT_TRUE(document.is_object()) << r.output;
  EXPECT_EQ(document["gain"], 1);  // the set itself, ready for calibration = FILE
  const json meta = json::parse(
      ctl({"calibration", "12C", "--version", "2", "--db", db_, "--json"}).output, nullptr, false);
  EXPECT_EQ(meta["version"], 2);
  EXPECT_EQ(meta["calibration"]["gain"], 2);
}

TEST_F(CabinCtlCalibration, ASeatWithoutSetsListsNothing) {
  const CtlRun r = ctl({"calibration", "14A", "--db", db_, "--json"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(json::parse(r.output, nullptr, false), json::array());
}

TEST_F(CabinCtlCalibration, AMissingVersionAnUnknownSeatAndABrokenDatabaseSayWhatIsWrong) {
  const CtlRun missing = ctl({"calibration", "12C", "--version", "9", "--db", db_});
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no calibration set version 9"), std::string::npos)
      << missing.output;
  const CtlRun unknown = ctl({"calibration", "30F", "--db", db_});
  EXPECT_EQ(unknown.code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown seat 30F"), std::string::npos) << unknown.output;
  const CtlRun malformed = ctl({"calibration", "99Z", "--db", db_});
  EXPECT_EQ(malformed.code, 2) << malformed.output;
  EXPECT_NE(malformed.output.find("seat id \"99Z\""), std::string::npos) << malformed.output;
  const std::string broken = test_support::unique_tmp_path("ctl-broken") + ".db";
  std::ofstream(broken) << "this is not a database, it is a note from maintenance";
  const CtlRun corrupt = ctl({"calibration", "12C", "--db", broken});
  std::remove(broken.c_str());
  EXPECT_EQ(corrupt.code, 1) << corrupt.output;
  EXPECT_NE(corrupt.output.find("cannot read the database " + broken), std::string::npos)
      << corrupt.output;
}

}  // namespace
