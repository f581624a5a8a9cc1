// fleet-ctl as a process on a fleet database of the test's own, filled through FleetStore::ingest.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "fleet/erasure.hpp"
#include "fleet_db_fixture.hpp"
#include "test_support/child_process.hpp"

namespace {

using nlohmann::json;

constexpr std::int64_t kDay = 86'400'000;

fleet::TimeMs real_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

fleet::MaintenanceRecord rec(const std::string& id, const std::string& seat,
                             const std::string& kind, fleet::TimeMs at_ms, bool passed = true) {
  return {.record_id = id,
          .seat_id = seat,
          .kind = kind,
          .started_ms = at_ms,
          .finished_ms = at_ms + 60'000,
          .passed = passed,
          .summary = kind + " at " + seat,
          .details_json = "{}",
          .duration_ms = 60'000};
}

fleet::Finding drift(const std::string& id, const std::string& seat, fleet::TimeMs at_ms) {
  return {.finding_id = id,
          .seat_id = seat,
          .time_ms = at_ms,
          .code = "pressure_drift",
          .detail = "drifts"};
}

// SU-1001 sat at C-GSEA 12C from 200 to 100 days ago, then at C-FTJP 3B from 90 days ago on.
class FleetCtl : public fleet_test::FleetDb {
 protected:
  void SetUp() override {
    FleetDb::SetUp();
    if (HasFatalFailure()) return;
    const fleet::TimeMs now = real_now_ms();
    fleet::Batch gsea{.aircraft_id = "C-GSEA", .batch_seq = 1};
    gsea.installations.push_back({.installation_id = "inst-1",
                                  .unit_serial = "SU-1001",
                                  .seat_id = "12C",
                                  .from_ms = now - 200 * kDay});
    gsea.removals.push_back({.installation_id = "inst-1", .to_ms = now - 100 * kDay});
    gsea.records.push_back(rec("12C-b1-1", "12C", "recalibrate", now - 121 * kDay));
    gsea.records.push_back(rec("14A-b1-1", "14A", "recalibrate", now - 10 * kDay));
    gsea.records.push_back(rec("12C-b1-2", "12C", "fault", now - 150 * kDay, false));
    gsea.records.push_back(rec("14A-b1-2", "14A", "fault", now - 5 * kDay, false));
    gsea.findings.push_back(drift("hub-drift-12C-1", "12C", now - 190 * kDay));
    gsea.findings.push_back(drift("hub-drift-12C-2", "12C", now - 20 * kDay));
    gsea.findings.push_back(drift("hub-drift-12C-3", "12C", now - 19 * kDay));
    gsea.findings.push_back(drift("hub-drift-14A-1", "14A", now - 2 * kDay));
    FLEET_ASSERT_OK(store().ingest(gsea));
    fleet::Batch ftjp{.aircraft_id = "C-FTJP", .batch_seq = 1};
    ftjp.installations.push_back({.installation_id = "inst-2",
                                  .unit_serial = "SU-1001",
                                  .seat_id = "3B",
                                  .from_ms = now - 90 * kDay});
    ftjp.records.push_back(rec("3B-b1-1", "3B", "fault", now - 50 * kDay, false));
    ftjp.findings.push_back(drift("hub-drift-3B-1", "3B", now - 40 * kDay));
    ftjp.findings.push_back(drift("hub-drift-3B-2", "3B", now - 30 * kDay));
    FLEET_ASSERT_OK(store().ingest(ftjp));
  }

  int ctl(std::vector<std::string> args, std::string* output) {
    std::vector<std::string> argv = {FLEET_CTL, "--db", server().conninfo("fleet")};
    argv.insert(argv.end(), args.begin(), args.end());
    return test_support::run_tool(argv, output);
  }

  json ctl_json(std::vector<std::string> args) {
    args.insert(args.begin(), "--json");
    std::string out;
    EXPECT_EQ(ctl(args, &out), 0) << out;
    return json::parse(out, nullptr, false);
  }
};

TEST_F(FleetCtl, DueListsPositionsNeverOrLongAgoRecalibratedOldestFirst) {
  const json due = ctl_json({"due", "--older-than", "90d"});
  ASSERT_EQ(due.size(), 2u) << due.dump();  // 3B and 12C (14A: 10 days ago)
  EXPECT_EQ(due[0]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(due[0]["seat_id"], "3B");
  EXPECT_EQ(due[0]["unit_serial"], "SU-1001");  // installed there now
  EXPECT_TRUE(due[0]["last_recalibrated_ms"].is_null());
  EXPECT_EQ(due[1]["aircraft_id"], "C-GSEA");
  EXPECT_EQ(due[1]["seat_id"], "12C");
  EXPECT_TRUE(due[1]["unit_serial"].is_null());  // removed
  EXPECT_EQ(due[1]["age_days"], 120);            // finished 121 days less a minute ago
  // 14A has a position only through its records: its recalibration is recent
  for (const auto& row : due) EXPECT_NE(row["seat_id"], "14A");
  EXPECT_EQ(ctl_json({"due", "--older-than", "90d", "--aircraft", "C-GSEA"}).size(), 1u);
}

TEST_F(FleetCtl, FindingsByUnitFollowItAcrossAircraftOnlyWhileItSatThere) {
  std::string out;
  ASSERT_EQ(ctl({"--csv", "findings", "--unit", "SU-1001"}, &out), 0) << out;
  // 12C's fault and first drift (while installed), 3B's fault and both drifts; not 12C's later
  // drifts (after the removal), not 14A's.
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1 + 5) << out;
  EXPECT_NE(out.find("fault,12C-b1-2,C-GSEA,12C"), std::string::npos) << out;
  EXPECT_NE(out.find("finding,hub-drift-3B-2,C-FTJP,3B"), std::string::npos) << out;
  EXPECT_EQ(out.find("hub-drift-12C-2"), std::string::npos) << out;
  EXPECT_EQ(ctl_json({"findings", "--aircraft", "C-GSEA", "--seat", "14A"}).size(), 2u);
}

TEST_F(FleetCtl, HistoryOfAUnitIsItsInstallationsAndTheirRecordsInOrder) {
  const json h = ctl_json({"history", "SU-1001"});
  ASSERT_EQ(h.size(), 6u) << h.dump();
  EXPECT_EQ(h[0]["event"], "installed");
  EXPECT_EQ(h[0]["aircraft_id"], "C-GSEA");
  EXPECT_EQ(h[1]["event"], "record");  // the fault 150 days ago
  EXPECT_EQ(h[1]["passed"], false);
  EXPECT_EQ(h[2]["event"], "record");  // the recalibration 121 days ago
  EXPECT_EQ(h[3]["event"], "removed");
  EXPECT_EQ(h[4]["event"], "installed");
  EXPECT_EQ(h[4]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(h[5]["id"], "3B-b1-1");  // 3B's fault 50 days ago, while SU-1001 sat there
}

TEST_F(FleetCtl, SyncAndDriftRankTheFleet) {
  const json sync = ctl_json({"sync"});
  ASSERT_EQ(sync.size(), 2u);
  EXPECT_EQ(sync[0]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(sync[0]["confirmed_seq"], 1);
  EXPECT_EQ(sync[0]["gap"], 0);
  const json drift = ctl_json({"drift"});
  ASSERT_EQ(drift.size(), 3u);
  EXPECT_EQ(drift[0]["seat_id"], "12C");
  EXPECT_EQ(drift[0]["findings"], 3);
  EXPECT_EQ(drift[1]["seat_id"], "3B");
}

TEST_F(FleetCtl, UnknownNamesAndBadArgumentsHaveTheirOwnExitCodes) {
  std::string out;
  EXPECT_EQ(ctl({"due", "--aircraft", "C-XXXX"}, &out), 3);
  EXPECT_NE(out.find("no aircraft C-XXXX in the fleet database"), std::string::npos) << out;
  EXPECT_EQ(ctl({"history", "SU-9"}, &out), 3);
  EXPECT_NE(out.find("no seat unit SU-9 in the fleet database"), std::string::npos) << out;
  EXPECT_EQ(ctl({"sync", "C-XXXX"}, &out), 3);
  EXPECT_EQ(ctl({"due", "--older-than", "90 days"}, &out), 1);
  EXPECT_NE(out.find("--older-than '90 days'"), std::string::npos) << out;
  EXPECT_EQ(ctl({"findings", "--since", "2026-13-01"}, &out), 1);
  EXPECT_EQ(test_support::run_tool(
                {FLEET_CTL, "--db", "host=127.0.0.1 port=1 dbname=fleet", "sync"}, &out),
            2)
      << out;
}

TEST_F(FleetCtl, ForgetErasesAPassengersContributionsAndShowsEachAircraftPendingOrDone) {
  fleet::Batch flights{.aircraft_id = "C-GSEA", .batch_seq = 2};
  flights.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 3'600'000));
  FLEET_ASSERT_OK(store().ingest(flights));
  fleet::Batch other{.aircraft_id = "C-FTJP", .batch_seq = 2};
  other.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC872-2026-03-02", 4.0, 3.0, 1'800'000));
  other.contributions.push_back(
      fleet_test::contribution("p-other", "AC872-2026-03-02", 4.0, 3.0, 1'800'000));
  FLEET_ASSERT_OK(store().ingest(other));
  ASSERT_TRUE(store().profile("p-7f3a").ok());

  const json erased = ctl_json({"forget", "p-7f3a"});
  ASSERT_EQ(erased.size(), 2u) << erased.dump();
  EXPECT_EQ(erased[0]["contributions_deleted"], 2);
  EXPECT_EQ(erased[0]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(erased[0]["erasure"], "pending");
  EXPECT_EQ(erased[1]["aircraft_id"], "C-GSEA");
  EXPECT_EQ(erased[1]["erasure"], "pending");
  EXPECT_EQ(store().profile("p-7f3a").code(), fleet::ErrorCode::kNotFound);
  EXPECT_TRUE(store().profile("p-other").ok());
  EXPECT_EQ(count(fleet::ItemKind::kContribution), 1);

  // An aircraft resending what it had sent stores nothing again: the ledger knows the keys.
  auto resent = store().ingest(flights);
  ASSERT_TRUE(resent.ok()) << resent.to_string();
  EXPECT_EQ(resent->counts.duplicates, 1u);
  EXPECT_EQ(count(fleet::ItemKind::kContribution), 1);
  const json again = ctl_json({"forget", "p-7f3a"});  // still pending where it was
  EXPECT_EQ(again[0]["contributions_deleted"], 0);
  EXPECT_EQ(again.size(), 2u);

  // C-GSEA's hub erased the profile: done there, still pending on C-FTJP; confirming twice
  // changes nothing.
  auto moved =
      fleet::confirm_erasures(store().connection(), "C-GSEA", {"p-7f3a", "p-other"}, real_now_ms());
  ASSERT_TRUE(moved.ok()) << moved.to_string();
  EXPECT_EQ(*moved, std::vector<std::string>{"p-7f3a"});
  EXPECT_TRUE(
      fleet::confirm_erasures(store().connection(), "C-GSEA", {"p-7f3a"}, real_now_ms())->empty());
  const json after = ctl_json({"forget", "p-7f3a"});
  ASSERT_EQ(after.size(), 2u) << after.dump();
  EXPECT_EQ(after[0]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(after[0]["erasure"], "pending");
  EXPECT_EQ(after[1]["aircraft_id"], "C-GSEA");
  EXPECT_EQ(after[1]["erasure"], "done");
  const json sync = ctl_json({"sync"});
  ASSERT_EQ(sync.size(), 2u) << sync.dump();
  EXPECT_EQ(sync[0]["aircraft_id"], "C-FTJP");
  EXPECT_EQ(sync[0]["erasures_pending"], 1);
  EXPECT_EQ(sync[1]["erasures_pending"], 0);

  std::string out;
  EXPECT_EQ(ctl({"forget", "p-nobody"}, &out), 3);
  EXPECT_NE(out.find("no passenger p-nobody in the fleet database"), std::string::npos) << out;
}

TEST_F(FleetCtl, RetentionForgetsOnlyThePassengersUnusedForLongerThanThePeriod) {
  const fleet::TimeMs now = real_now_ms();
  fleet::Batch flights{.aircraft_id = "C-GSEA", .batch_seq = 2};
  flights.contributions.push_back(
      fleet_test::contribution("p-old", "AC871-old", 3.0, 2.0, 3'600'000, now - 800 * kDay));
  flights.contributions.push_back(
      fleet_test::contribution("p-back", "AC871-old", 3.0, 2.0, 3'600'000, now - 800 * kDay));
  flights.contributions.push_back(
      fleet_test::contribution("p-back", "AC871-new", 3.0, 2.0, 3'600'000, now - 10 * kDay));
  FLEET_ASSERT_OK(store().ingest(flights));

  const json listed = ctl_json({"retention", "--older-than", "730d", "--dry-run"});
  ASSERT_EQ(listed.size(), 1u) << listed.dump();
  EXPECT_EQ(listed[0]["passenger_id"], "p-old");
  EXPECT_EQ(listed[0]["erasure"], "expired");
  EXPECT_TRUE(store().profile("p-old").ok());  // a dry run forgets nothing

  const json forgotten = ctl_json({"retention", "--older-than", "730d"});
  ASSERT_EQ(forgotten.size(), 1u) << forgotten.dump();
  EXPECT_EQ(forgotten[0]["passenger_id"], "p-old");
  EXPECT_EQ(forgotten[0]["aircraft_id"], "C-GSEA");
  EXPECT_EQ(forgotten[0]["erasure"], "pending");  // the aircraft still to erase it
  EXPECT_EQ(store().profile("p-old").code(), fleet::ErrorCode::kNotFound);
  EXPECT_TRUE(store().profile("p-back").ok());
  EXPECT_TRUE(ctl_json({"retention", "--older-than", "730d"}).empty());

  std::string out;
  EXPECT_EQ(ctl({"retention", "--older-than", "two-years"}, &out), 1);
  EXPECT_NE(out.find("--older-than 'two-years'"), std::string::npos) << out;
}

}  // namespace
