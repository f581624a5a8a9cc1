// gate-sync as a process beside a hub's SQLite file: it sends what the hub stored, and the hub
// keeps storing while the ground is unreachable.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "fleet/erasure.hpp"
#include "fleet/fleet_queries.hpp"
#include "fleet/profiles_json.hpp"
#include "fleet/report_table.hpp"
#include "fleet/sync_planner.hpp"
#include "gate_fixture.hpp"
#include "proto/samples.hpp"
#include "storage/cabin_store.hpp"
#include "test_support/notify_listener.hpp"
#include "test_support/test_domain.hpp"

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

  std::vector<std::string> gate_sync_argv(std::uint16_t port,
                                          const std::string& aircraft = kAircraft) const {
    const bool other = aircraft != kAircraft;
    return {GATE_SYNC,
            "--hub-db",
            other ? pki_.path("hub-" + aircraft + ".db") : hub_db(),
            "--aircraft",
            aircraft,
            "--state",
            pki_.path(other ? "gate-state-" + aircraft + ".json" : "gate-state.json"),
            "--ground",
            "127.0.0.1:" + std::to_string(port),
            "--server-name",
            fleet_test::kGroundName,
            "--cert",
            pki_.path(aircraft + ".pem"),
            "--key",
            pki_.path(aircraft + ".key"),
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
  // C-GSEA may keep p-7f3a's profile now: forgetting them leaves an erasure pending there too.
  auto forgotten = fleet::forget_passenger(store().connection(), "p-7f3a", kNowMs);
  ASSERT_TRUE(forgotten.ok()) << forgotten.to_string();
  EXPECT_EQ(forgotten->pending_aircraft, (std::vector<std::string>{"C-FTJP", kAircraft}));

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

TEST_F(GateSync, AUnitInstalledOnOneAircraftThenOnAnotherShowsBothOnTheGround) {
  const std::int64_t hour = 3'600'000;
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  std::string output;
  // C-GSEA: SU-1042 at 12C; sent while it is still there.
  auto a = storage::CabinStore::open(hub_db());
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  ASSERT_TRUE(a->upsert_seat("12C", "thesis", kNowMs).ok());
  ASSERT_TRUE(a->install_unit("12C", "SU-1042", kNowMs).ok());
  auto argv_a = gate_sync_argv(server.port());
  argv_a.emplace_back("--once");
  ASSERT_EQ(test_support::run_tool(argv_a, &output), 0) << output;
  EXPECT_EQ(count(ItemKind::kInstallation), 1);
  EXPECT_EQ(count(ItemKind::kRemoval), 0);
  // SU-2231 replaces it at 12C: the end of SU-1042's installation goes at the next sync.
  ASSERT_TRUE(a->install_unit("12C", "SU-2231", kNowMs + hour).ok());
  ASSERT_EQ(test_support::run_tool(argv_a, &output), 0) << output;
  // C-FTJP: SU-1042 at 3B.
  const std::string other = fleet_test::kOtherAircraft;
  auto b = storage::CabinStore::open(pki_.path("hub-" + other + ".db"));
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  ASSERT_TRUE(b->upsert_seat("3B", "thesis", kNowMs).ok());
  ASSERT_TRUE(b->install_unit("3B", "SU-1042", kNowMs + 2 * hour).ok());
  auto argv_b = gate_sync_argv(server.port(), other);
  argv_b.emplace_back("--once");
  ASSERT_EQ(test_support::run_tool(argv_b, &output), 0) << output;

  EXPECT_EQ(count(ItemKind::kInstallation), 3);
  EXPECT_EQ(count(ItemKind::kRemoval), 1);
  fleet::FleetQueries queries(store().connection());
  auto history = queries.unit_history("SU-1042");
  ASSERT_TRUE(history.ok()) << history.to_string();
  ASSERT_EQ(history->rows.size(), 3u) << fleet::to_text(*history);
  const auto event = [&](std::size_t r) {
    return *history->rows[r][0] + " " + *history->rows[r][1] + " " + *history->rows[r][2] + " " +
           *history->rows[r][3];
  };
  EXPECT_EQ(event(0), "installed C-GSEA 12C " + std::to_string(kNowMs));
  EXPECT_EQ(event(1), "removed C-GSEA 12C " + std::to_string(kNowMs + hour));
  EXPECT_EQ(event(2), "installed C-FTJP 3B " + std::to_string(kNowMs + 2 * hour));
  EXPECT_EQ(*history->rows[0][4], "C-GSEA/12C/SU-1042/" + std::to_string(kNowMs));
  // Sent again (a state file lost): the same ids, so duplicates and no conflict.
  std::filesystem::remove(pki_.path("gate-state.json"));
  ASSERT_EQ(test_support::run_tool(argv_a, &output), 0) << output;
  EXPECT_EQ(count(ItemKind::kInstallation), 3);
  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok());
  EXPECT_TRUE(conflicts->empty());
}

// A cabin-hub process on the hub's file, its control socket in the test's directory, on a DDS
// domain of the test's own (loopback, no security: the hub's cabin network plays no part here).
class HubProcess {
 public:
  HubProcess(const std::string& db, const std::string& socket, int domain_offset)
      : socket_(socket),
        process_({CABIN_HUB, "--db", db, "--domain",
                  std::to_string(proto_test::test_domain(domain_offset)), "--profiles",
                  CABIN_DDS_PROFILES, "--control-socket", socket, "--insecure"}) {}
  bool ready() { return test_support::wait_for_path(socket_, std::chrono::seconds(20)); }
  std::string output() const { return process_.output(); }

 private:
  std::string socket_;
  test_support::ChildProcess process_;
};

storage::Profile hub_profile(const std::string& passenger) {
  return storage::Profile{passenger, storage::IdealModel::kZenk, 0.2,
                          R"({"air_spring_kpa": [3.0, 2.0], "flights": 1})", kNowMs};
}

TEST_F(GateSync, AnErasureOnTheGroundReachesTheNextSyncedHubAndStaysPendingElsewhere) {
  proto_test::ignore_profiles_from_environment();
  // p-7f3a flew on both aircraft; the ground forgets them.
  for (const char* aircraft : {kAircraft, fleet_test::kOtherAircraft}) {
    fleet::Batch flights{.aircraft_id = aircraft, .batch_seq = 1};
    flights.contributions.push_back(
        fleet_test::contribution("p-7f3a", std::string("AC871-") + aircraft, 3.0, 2.0, 3'600'000));
    FLEET_ASSERT_OK(store().ingest(flights));
  }
  auto forgotten = fleet::forget_passenger(store().connection(), "p-7f3a", kNowMs);
  ASSERT_TRUE(forgotten.ok()) << forgotten.to_string();
  EXPECT_EQ(forgotten->pending_aircraft,
            (std::vector<std::string>{fleet_test::kOtherAircraft, kAircraft}));

  // C-GSEA's hub holds their profile and another passenger's.
  {
    auto hub = storage::CabinStore::open(hub_db());
    ASSERT_TRUE(hub.ok()) << hub.status().to_string();
    for (const char* p : {"p-7f3a", "p-keep"}) ASSERT_TRUE(hub->put_profile(hub_profile(p)).ok());
  }
  HubProcess hub(hub_db(), pki_.path("hub.sock"), 78);
  ASSERT_TRUE(hub.ready()) << hub.output();
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto argv = gate_sync_argv(server.port());
  for (const char* a : {"--once", "--hub-socket"}) argv.emplace_back(a);
  argv.push_back(pki_.path("hub.sock"));
  std::string output;
  ASSERT_EQ(test_support::run_tool(argv, &output), 0) << output << hub.output();

  // The hub erased it, audited, and kept the other; the ground shows C-GSEA done, C-FTJP pending.
  auto read = storage::CabinStore::open(hub_db(), {.database = {.read_only = true}});
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  EXPECT_EQ(read->profile("p-7f3a").code(), storage::ErrorCode::kNotFound);
  EXPECT_TRUE(read->profile("p-keep").ok());
  auto audited = read->audit({.kind = std::string(storage::audit_kind::kErasure)});
  ASSERT_TRUE(audited.ok());
  ASSERT_EQ(audited->size(), 1u);
  EXPECT_EQ(audited->front().actor, "gate-sync");
  EXPECT_NE(audited->front().detail.find("p-7f3a"), std::string::npos);
  auto after = fleet::forget_passenger(store().connection(), "p-7f3a", kNowMs);
  ASSERT_TRUE(after.ok()) << after.to_string();
  EXPECT_EQ(after->pending_aircraft, std::vector<std::string>{fleet_test::kOtherAircraft});
  EXPECT_EQ(after->done_aircraft, std::vector<std::string>{kAircraft});

  // Nothing is left for C-GSEA: a second sync asks nothing more of the hub.
  ASSERT_EQ(test_support::run_tool(argv, &output), 0) << output;
  EXPECT_EQ(read->audit({.kind = std::string(storage::audit_kind::kErasure)})->size(), 1u);
}

TEST_F(GateSync, OnceExits3WhenAnErasureCannotBeHandedToTheHub) {
  fleet::Batch flights{.aircraft_id = kAircraft, .batch_seq = 1};
  flights.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 3'600'000));
  FLEET_ASSERT_OK(store().ingest(flights));
  ASSERT_TRUE(fleet::forget_passenger(store().connection(), "p-7f3a", kNowMs).ok());
  {
    auto hub = storage::CabinStore::open(hub_db());
    ASSERT_TRUE(hub.ok());
    ASSERT_TRUE(hub->put_profile(hub_profile("p-7f3a")).ok());
  }
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto argv = gate_sync_argv(server.port());
  for (const char* a : {"--once", "--hub-socket"}) argv.emplace_back(a);
  argv.push_back(pki_.path("no-hub.sock"));
  std::string output;
  EXPECT_EQ(test_support::run_tool(argv, &output), 3);
  EXPECT_NE(output.find("no-hub.sock"), std::string::npos) << output;
  auto still = fleet::forget_passenger(store().connection(), "p-7f3a", kNowMs);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still->pending_aircraft, std::vector<std::string>{kAircraft});
}

TEST_F(GateSync, TheCrewsManifestBringsItsPassengersProfilesIntoTheHub) {
  proto_test::ignore_profiles_from_environment();
  fleet::Batch flights{.aircraft_id = fleet_test::kOtherAircraft, .batch_seq = 1};
  flights.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 3'600'000));
  FLEET_ASSERT_OK(store().ingest(flights));
  HubProcess hub(hub_db(), pki_.path("hub.sock"), 79);
  ASSERT_TRUE(hub.ready()) << hub.output();
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();

  // The crew hands the hub the next flight's manifest; gate-sync brings its profiles down.
  ASSERT_FALSE(common::write_file_atomically(pki_.path("next.txt"), "# AC873\np-7f3a\np-new\n"));
  const std::vector<std::string> ctl = {CABIN_CTL, "--control-socket", pki_.path("hub.sock")};
  auto manifest = ctl;
  for (const std::string& a : {std::string("manifest"), pki_.path("next.txt")}) {
    manifest.push_back(a);
  }
  std::string output;
  ASSERT_EQ(test_support::run_tool(manifest, &output), 0) << output << hub.output();
  // The hub writes behind its answer: the manifest's audit row is in its file soon after.
  auto read = storage::CabinStore::open(hub_db(), {.database = {.read_only = true}});
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  const auto audited = [&](std::string_view kind) {
    auto rows = read->audit({.kind = std::string(kind)});
    return rows.ok() ? rows->size() : 0u;
  };
  for (int i = 0; i < 100 && audited(storage::audit_kind::kManifest) == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_EQ(audited(storage::audit_kind::kManifest), 1u) << hub.output();
  auto argv = gate_sync_argv(server.port());
  for (const char* a : {"--once", "--hub-socket"}) argv.emplace_back(a);
  argv.push_back(pki_.path("hub.sock"));
  ASSERT_EQ(test_support::run_tool(argv, &output), 0) << output << hub.output();
  EXPECT_NE(output.find("1 taken"), std::string::npos) << output;

  // Again behind the answer: the profile and the audit row soon after (bounded wait).
  auto profile = read->profile("p-7f3a");
  for (int i = 0; i < 100 && (!profile.ok() || audited(storage::audit_kind::kProfilesLoaded) == 0);
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    profile = read->profile("p-7f3a");
  }
  ASSERT_TRUE(profile.ok()) << profile.to_string() << hub.output();
  const auto learned = nlohmann::json::parse(profile->learned_settings_json);
  EXPECT_DOUBLE_EQ(learned["air_spring_kpa"][0].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(learned["air_spring_kpa"][1].get<double>(), 2.0);
  EXPECT_EQ(learned["flights"], 1);
  EXPECT_EQ(read->profile("p-new").code(), storage::ErrorCode::kNotFound);  // unknown: cold
  EXPECT_EQ(audited(storage::audit_kind::kProfilesLoaded), 1u);

  // A new gate-sync brings the latest manifest down again: the hub already knows that flight and
  // takes nothing twice. A manifest line that is not an id is refused by name.
  ASSERT_EQ(test_support::run_tool(argv, &output), 0) << output;
  EXPECT_NE(output.find("(0 taken)"), std::string::npos) << output;
  ASSERT_FALSE(common::write_file_atomically(pki_.path("next.txt"), "p-1\np 7f3a\n"));
  EXPECT_EQ(test_support::run_tool(manifest, &output), 2);
  EXPECT_NE(output.find("line 2"), std::string::npos) << output;
}

// A set of `unit` as a seat with that unit makes it (the document names the unit).
storage::StoredCalibrationSet unit_set(const std::string& seat, const std::string& set_id,
                                       const std::string& unit, std::int64_t created_ms,
                                       double gain) {
  nlohmann::json doc =
      nlohmann::json::parse(proto::minimal_calibration_json("thesis", set_id, gain));
  doc["unit"] = unit;
  return storage::StoredCalibrationSet{.set_id = set_id,
                                       .seat_id = seat,
                                       .mat_name = "thesis",
                                       .created_ms = created_ms,
                                       .calibration_json = doc.dump()};
}

TEST_F(GateSync, AUnitsCalibrationSetFollowsItIntoAnotherAircraftsHub) {
  proto_test::ignore_profiles_from_environment();
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  // C-GSEA: SU-1042 at 12C and SU-2077 at 14A, each calibrated there; sent up.
  const std::string made_at_12c = "12C-1772323110000-4-cal";
  const std::string made_at_14a = "14A-1772323110000-2-cal";
  {
    auto a = storage::CabinStore::open(hub_db());
    ASSERT_TRUE(a.ok()) << a.status().to_string();
    for (const auto& [seat, unit] : {std::pair{"12C", "SU-1042"}, std::pair{"14A", "SU-2077"}}) {
      ASSERT_TRUE(a->upsert_seat(seat, "thesis", kNowMs).ok());
      ASSERT_TRUE(a->install_unit(seat, unit, kNowMs).ok());
    }
    ASSERT_TRUE(
        a->save_calibration(unit_set("12C", made_at_12c, "SU-1042", kNowMs + 1000, 1.0)).ok());
    ASSERT_TRUE(
        a->save_calibration(unit_set("14A", made_at_14a, "SU-2077", kNowMs + 2000, 1.0)).ok());
  }
  std::string output;
  auto argv_a = gate_sync_argv(server.port());
  argv_a.emplace_back("--once");
  ASSERT_EQ(test_support::run_tool(argv_a, &output), 0) << output;
  EXPECT_EQ(count(ItemKind::kCalibrationSet), 2);

  // C-FTJP: the units come to 3B and 5D. Its own 12C has a set under the same seat-made id as
  // C-GSEA's (another unit, another document); and its file already holds another document
  // under the id SU-2077's set would be imported as.
  const std::string other = fleet_test::kOtherAircraft;
  const std::string b_db = pki_.path("hub-" + other + ".db");
  const std::string own_json =
      unit_set("12C", made_at_12c, "SU-3000", kNowMs + 500, 0.7).calibration_json;
  const std::string kept_json =
      unit_set("5D", "C-GSEA/" + made_at_14a, "SU-2077", kNowMs, 0.5).calibration_json;
  {
    auto b = storage::CabinStore::open(b_db);
    ASSERT_TRUE(b.ok()) << b.status().to_string();
    for (const auto& [seat, unit] :
         {std::pair{"12C", "SU-3000"}, std::pair{"3B", "SU-1042"}, std::pair{"5D", "SU-2077"}}) {
      ASSERT_TRUE(b->upsert_seat(seat, "thesis", kNowMs).ok());
      ASSERT_TRUE(b->install_unit(seat, unit, kNowMs + 3'600'000).ok());
    }
    ASSERT_TRUE(
        b->save_calibration(unit_set("12C", made_at_12c, "SU-3000", kNowMs + 500, 0.7)).ok());
    ASSERT_TRUE(
        b->save_calibration(unit_set("5D", "C-GSEA/" + made_at_14a, "SU-2077", kNowMs, 0.5)).ok());
  }
  HubProcess hub(b_db, pki_.path("hub.sock"), 80);
  ASSERT_TRUE(hub.ready()) << hub.output();
  auto argv_b = gate_sync_argv(server.port(), other);
  for (const char* a : {"--once", "--hub-socket"}) argv_b.emplace_back(a);
  argv_b.push_back(pki_.path("hub.sock"));
  ASSERT_EQ(test_support::run_tool(argv_b, &output), 0) << output << hub.output();
  EXPECT_NE(output.find("unit calibrations: 1 handed to the hub"), std::string::npos) << output;
  EXPECT_NE(output.find("C-GSEA/" + made_at_14a + ": kept, not replaced"), std::string::npos)
      << output;

  // The hub writes behind its answer: SU-1042's set is in its file soon after (bounded wait),
  // at 3B under C-GSEA's key, and is what a calibration request from 3B is answered with.
  auto read = storage::CabinStore::open(b_db, {.database = {.read_only = true}});
  ASSERT_TRUE(read.ok()) << read.status().to_string();
  auto restored = read->latest_unit_calibration("SU-1042");
  for (int i = 0; i < 100 && !restored.ok(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    restored = read->latest_unit_calibration("SU-1042");
  }
  ASSERT_TRUE(restored.ok()) << restored.to_string() << hub.output();
  EXPECT_EQ(restored->set_id, "C-GSEA/" + made_at_12c);
  EXPECT_EQ(restored->seat_id, "3B");
  EXPECT_EQ(restored->created_ms, kNowMs + 1000);
  EXPECT_EQ(
      nlohmann::json::parse(restored->calibration_json),
      nlohmann::json::parse(unit_set("12C", made_at_12c, "SU-1042", 0, 1.0).calibration_json));
  auto audited = read->audit({.kind = std::string(storage::audit_kind::kCalibration)});
  ASSERT_TRUE(audited.ok());
  ASSERT_EQ(audited->size(), 1u);
  EXPECT_EQ(audited->front().actor, "gate-sync");
  // The hub's own set under the seat-made id, and the other document under SU-2077's id, stay.
  auto own = read->latest_calibration("12C");
  ASSERT_TRUE(own.ok());
  EXPECT_EQ(own->set_id, made_at_12c);
  EXPECT_EQ(nlohmann::json::parse(own->calibration_json), nlohmann::json::parse(own_json));
  auto at_5d = read->calibration_versions("5D");
  ASSERT_TRUE(at_5d.ok());
  EXPECT_EQ(at_5d->size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(read->latest_unit_calibration("SU-2077")->calibration_json),
            nlohmann::json::parse(kept_json));

  // A second sync brings nothing twice; the imported set is not sent up again as C-FTJP's.
  ASSERT_EQ(test_support::run_tool(argv_b, &output), 0) << output;
  EXPECT_EQ(output.find("handed to the hub"), std::string::npos) << output;
  EXPECT_EQ(read->calibration_versions("3B")->size(), 1u);
  auto imported_up = store().connection().run(
      "SELECT count(*) FROM calibration_sets WHERE aircraft_id = 'C-FTJP' AND set_id LIKE '%/%'");
  ASSERT_TRUE(imported_up.ok()) << imported_up.to_string();
  EXPECT_EQ(imported_up->int64(0, 0), 0);
}

}  // namespace
