// gate-sync as a process beside a hub's SQLite file: it sends what the hub stored, and the hub
// keeps storing while the ground is unreachable.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <filesystem>

#include "fleet/profiles_json.hpp"
#include "fleet/sync_planner.hpp"
#include "gate_fixture.hpp"
#include "storage/cabin_store.hpp"
#include "test_support/notify_listener.hpp"

namespace {

using fleet::ItemKind;
using fleet_test::FleetServerProcess;
using fleet_test::kAircraft;
using fleet_test::kNowMs;

// A loopback port free now (bound, read, released), for a server started later.
std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

storage::StoredRecord hub_record(int n) {
  storage::StoredRecord r;
  r.record_id = (n % 10 == 0 ? "hub-drift-12C-" : "12C-boot1-") + std::to_string(n);
  r.seat_id = "12C";
  r.kind = n % 10 == 0 ? storage::MaintenanceKind::kFinding : storage::MaintenanceKind::kZeroCheck;
  r.started_ms = kNowMs + n * 1000;
  r.finished_ms = r.started_ms + 500;
  r.passed = n % 10 != 0;
  r.summary = "record " + std::to_string(n);
  r.details_json = R"({"n": )" + std::to_string(n) + "}";
  r.duration_ms = 500;
  return r;
}

class GateSync : public fleet_test::GateTest {
 protected:
  std::string hub_db() const { return pki_.path("hub.db"); }

  std::vector<std::string> gate_sync_argv(std::uint16_t port) const {
    return {GATE_SYNC,
            "--hub-db",
            hub_db(),
            "--aircraft",
            kAircraft,
            "--state",
            pki_.path("gate-state.json"),
            "--ground",
            "127.0.0.1:" + std::to_string(port),
            "--server-name",
            fleet_test::kGroundName,
            "--cert",
            pki_.path(std::string(kAircraft) + ".pem"),
            "--key",
            pki_.path(std::string(kAircraft) + ".key"),
            "--ground-ca",
            pki_.path("ground-ca.pem"),
            "--period-ms",
            "50",
            "--batch-items",
            "40"};
  }
};

TEST_F(GateSync, WhatTheHubStoredReachesTheGroundAndTheHubNeverWaitsForIt) {
  auto hub = storage::CabinStore::open(hub_db());
  ASSERT_TRUE(hub.ok()) << hub.status().to_string();
  ASSERT_TRUE(hub->upsert_seat("12C", "thesis", kNowMs).ok());
  for (int n = 1; n <= 50; ++n) ASSERT_TRUE(hub->record_maintenance(hub_record(n)).ok());
  for (int v = 1; v <= 3; ++v) {
    storage::StoredCalibrationSet set{.set_id = "12C-boot1-cal" + std::to_string(v),
                                      .seat_id = "12C",
                                      .mat_name = "thesis",
                                      .created_ms = kNowMs + v,
                                      .calibration_json = R"({"gains": [1.0]})"};
    ASSERT_TRUE(hub->save_calibration(set).ok());
  }

  // The ground is not there yet: gate-sync fails, backs off, keeps its batches.
  const std::uint16_t port = free_port();
  test_support::ChildProcess gate(gate_sync_argv(port));
  int hub_writes = 0;
  for (int n = 51; n <= 250; ++n) {  // the hub keeps flying and storing
    auto stored = hub->record_maintenance(hub_record(n));
    ASSERT_TRUE(stored.ok()) << stored.status().to_string();  // never kBusy: gate-sync only reads
    auto audited = hub->append_audit(
        {.time_ms = kNowMs + n, .actor = "hub", .kind = "phase", .detail = "cruise"});
    ASSERT_TRUE(audited.ok()) << audited.status().to_string();
    hub_writes += 2;
  }
  EXPECT_EQ(hub_writes, 400);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(gate.running()) << gate.output();
  EXPECT_EQ(count(ItemKind::kRecord), 0);

  // The ground comes up on that port; everything arrives, once.
  FleetServerProcess server(pki_, conninfo(), false, port);
  ASSERT_TRUE(server.listening()) << server.log();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         (count(ItemKind::kRecord) < 250 || count(ItemKind::kAuditRow) < 200)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(count(ItemKind::kRecord), 250) << gate.output();
  EXPECT_EQ(count(ItemKind::kFinding), 25);  // every tenth record is a drift finding
  EXPECT_EQ(count(ItemKind::kCalibrationSet), 3);
  EXPECT_EQ(count(ItemKind::kAuditRow), 200);
  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok());
  EXPECT_TRUE(conflicts->empty());
  gate.stop();

  // Its state says the same: everything confirmed, nothing pending.
  auto text = common::read_file(pki_.path("gate-state.json"));
  ASSERT_TRUE(text.has_value());
  auto state = fleet::state_from_json(*text);
  ASSERT_TRUE(state.ok()) << state.to_string();
  EXPECT_TRUE(state->pending.empty());
  EXPECT_EQ(state->confirmed_seq, state->next_seq - 1);
  auto sync = store().sync_state(kAircraft);
  ASSERT_TRUE(sync.ok());
  EXPECT_EQ(sync->confirmed_seq, state->confirmed_seq);
  EXPECT_NE(gate.output().find("127.0.0.1"), std::string::npos) << "the failures were logged";
}

TEST_F(GateSync, OnceExits3WhileTheGroundIsUnreachableAnd0WhenAllIsConfirmed) {
  auto hub = storage::CabinStore::open(hub_db());
  ASSERT_TRUE(hub.ok());
  ASSERT_TRUE(hub->upsert_seat("12C", "thesis", kNowMs).ok());
  for (int n = 1; n <= 5; ++n) ASSERT_TRUE(hub->record_maintenance(hub_record(n)).ok());
  const std::uint16_t port = free_port();
  auto argv = gate_sync_argv(port);
  argv.push_back("--once");
  EXPECT_EQ(test_support::run_tool(argv), 3);
  FleetServerProcess server(pki_, conninfo(), false, port);
  ASSERT_TRUE(server.listening()) << server.log();
  std::string output;
  EXPECT_EQ(test_support::run_tool(argv, &output), 0) << output;
  EXPECT_EQ(count(ItemKind::kRecord), 5);
  EXPECT_EQ(test_support::run_tool(argv), 0);  // nothing new: nothing sent
  EXPECT_EQ(count(ItemKind::kRecord), 5);
}

TEST_F(GateSync, AManifestBringsDownItsPassengersProfilesForTheHub) {
  auto hub = storage::CabinStore::open(hub_db());
  ASSERT_TRUE(hub.ok());
  fleet::Batch earlier{.aircraft_id = "C-FTJP", .batch_seq = 1};
  earlier.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 3'600'000));
  FLEET_ASSERT_OK(store().ingest(earlier));
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  ASSERT_FALSE(
      common::write_file_atomically(pki_.path("manifest.txt"), "# AC873\np-7f3a\np-new\n"));
  auto argv = gate_sync_argv(server.port());
  for (const char* a : {"--once", "--manifest"}) argv.emplace_back(a);
  argv.push_back(pki_.path("manifest.txt"));
  argv.emplace_back("--profiles-out");
  argv.push_back(pki_.path("profiles.json"));
  std::string output;
  ASSERT_EQ(test_support::run_tool(argv, &output), 0) << output;
  auto text = common::read_file(pki_.path("profiles.json"));
  ASSERT_TRUE(text.has_value()) << output;
  auto profiles = fleet::profiles_from_json(*text);
  ASSERT_TRUE(profiles.ok()) << profiles.to_string();
  ASSERT_EQ(profiles->profiles.size(), 1u);
  EXPECT_EQ(profiles->profiles[0].passenger_id, "p-7f3a");
  EXPECT_TRUE(profiles->profiles[0].has_learned);
  EXPECT_EQ(profiles->unknown, std::vector<std::string>{"p-new"});

  ASSERT_FALSE(common::write_file_atomically(pki_.path("manifest.txt"), "p 7f3a\n"));
  EXPECT_EQ(test_support::run_tool(argv, &output), 3);
  EXPECT_NE(output.find("manifest line 1"), std::string::npos) << output;
}

// Both ends under systemd (Type=notify, WatchdogSec=1s; the test is the manager): READY=1 once
// each can do its work, keep-alives from its loop, none while it is stopped, STOPPING=1 at
// SIGTERM. gate-sync is ready with the ground unreachable: an aircraft at a remote stand is not
// a failed service.
TEST_F(GateSync, UnderItsServiceManagerReadyWithTheGroundAwayAndKeepAlivesFromItsLoop) {
  test_support::NotifyListener listener("@gate-notify-test-" + std::to_string(::getpid()));
  auto gate = test_support::start_supervised(listener, gate_sync_argv(free_port()));
  ASSERT_TRUE(listener.wait_for("READY=1", std::chrono::seconds(10))) << gate->output();
  test_support::expect_keepalives_stop_while_stalled(*gate, listener);
  test_support::expect_stopping_at_sigterm(*gate, listener);
}

TEST_F(GateSync, TheFleetServerUnderItsServiceManagerKeepsAliveWhileItServes) {
  test_support::NotifyListener listener("@fleet-notify-test-" + std::to_string(::getpid()));
  const std::string port_file = pki_.path("notify-port");
  auto server = test_support::start_supervised(
      listener, fleet_test::fleet_server_argv(pki_, conninfo(), 0, port_file));
  ASSERT_TRUE(listener.wait_for("READY=1", std::chrono::seconds(20))) << server->output();
  EXPECT_TRUE(common::read_file(port_file).has_value()) << "ready before listening";
  test_support::expect_keepalives_stop_while_stalled(*server, listener);
  test_support::expect_stopping_at_sigterm(*server, listener);
}

}  // namespace
