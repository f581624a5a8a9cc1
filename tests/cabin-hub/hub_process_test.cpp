// cabin-hub and cabin-ctl as processes: the hub on loopback DDS with dds-probe and
// cabin-fake-seat processes as seats, cabin-ctl as the crew. Each test on its own domain id
// (tests/support/test_support/test_domain.hpp); every wait is bounded; every child is stopped by
// its PID; the temporary database and socket are removed.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "proto/dds.hpp"
#include "storage/database.hpp"
#include "test_support/agent_socket.hpp"
#include "test_support/as_user.hpp"
#include "test_support/child_process.hpp"
#include "test_support/notify_listener.hpp"
#include "test_support/test_domain.hpp"

namespace {

using test_support::read_file;

using nlohmann::json;
using std::chrono::milliseconds;
using test_support::ChildProcess;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kStartLimit{15'000};
constexpr milliseconds kDiscoveryLimit{20'000};
constexpr milliseconds kCtlLimit{15'000};

using CtlRun = test_support::RunResult;

// Polls every 100 ms: a check often runs cabin-ctl.
template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  return test_support::wait_until(pred, limit, std::chrono::milliseconds(100));
}

class HubProcess : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
  void TearDown() override {
    children_.clear();  // stops them by PID
    for (const std::string& p : files_) std::remove(p.c_str());
    remove_kept_flight_states();
  }
  // A damaged state file is kept aside as "<file>.bad-<ms>".
  void remove_kept_flight_states() const {
    if (db_.empty()) return;
    const std::filesystem::path state(flight_state());
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(state.parent_path(), ec)) {
      if (entry.path().filename().string().starts_with(state.filename().string() + ".bad-")) {
        std::filesystem::remove(entry.path(), ec);
      }
    }
  }
  std::string flight_state() const { return db_ + ".flight-state.json"; }

  void use_domain(int offset) {
    domain_ = proto_test::test_domain(offset);
    db_ = tmp("hub-process") + ".db";
    socket_ = tmp("hub-process") + ".sock";
    files_.push_back(db_);
    files_.push_back(socket_);
    files_.push_back(db_ + "-wal");
    files_.push_back(db_ + "-shm");
    files_.push_back(flight_state());
    files_.push_back(flight_state() + ".tmp");
  }
  std::string tmp(const std::string& stem) {
    files_.push_back(test_support::unique_tmp_path(stem));
    return files_.back();
  }
  std::vector<std::string> hub_args() const {
    return {CABIN_HUB,
            "--db",
            db_,
            "--domain",
            std::to_string(domain_),
            "--profiles",
            CABIN_DDS_PROFILES,
            "--control-socket",
            socket_,
            "--insecure"};
  }
  ChildProcess& start_hub() {
    hub_ = spawn(hub_args());
    EXPECT_TRUE(test_support::wait_for_path(socket_, kStartLimit)) << hub_->output();
    return *hub_;
  }
  ChildProcess* spawn(std::vector<std::string> argv) {
    children_.push_back(std::make_unique<ChildProcess>(std::move(argv)));
    return children_.back().get();
  }
  ChildProcess* probe_seat(const std::string& seat, const std::string& ready) {
    return spawn({DDS_PROBE, "--domain", std::to_string(domain_), "--profiles", CABIN_DDS_PROFILES,
                  "seat", "--seat", seat, "--ready", ready});
  }
  ChildProcess* fake_seat(std::vector<std::string> args) {
    std::vector<std::string> argv = {CABIN_FAKE_SEAT, "--domain", std::to_string(domain_),
                                     "--profiles", CABIN_DDS_PROFILES};
    argv.insert(argv.end(), args.begin(), args.end());
    return spawn(std::move(argv));
  }

  // Runs a process to its end (bounded) and returns its exit code and output.
  static CtlRun run(std::vector<std::string> argv) {
    return test_support::run_to_end(std::move(argv), kCtlLimit, std::chrono::milliseconds(100));
  }
  CtlRun ctl(std::vector<std::string> args) const {
    std::vector<std::string> argv = {CABIN_CTL, "--control-socket", socket_};
    argv.insert(argv.end(), args.begin(), args.end());
    return run(std::move(argv));
  }
  json ctl_json(std::vector<std::string> args) const {
    args.push_back("--json");
    const CtlRun r = ctl(std::move(args));
    if (r.code != 0) return json();
    return json::parse(r.output, nullptr, false);
  }
  json status() const { return ctl_json({"status"}); }

  int domain_ = 0;
  std::string db_;
  std::string socket_;
  ChildProcess* hub_ = nullptr;
  std::vector<std::unique_ptr<ChildProcess>> children_;
  std::vector<std::string> files_;
};

std::size_t heard(const json& status) {
  std::size_t n = 0;
  if (!status.is_object()) return 0;
  for (const json& s : status["seats"]) n += s.value("heard", false) ? 1 : 0;
  return n;
}

TEST_F(HubProcess, LockoutOnReachesThreeSeatsAndStatusShowsThemCompliant) {
  use_domain(20);
  start_hub();
  std::vector<std::string> ready;
  for (const char* seat : {"12A", "12B", "12C"}) {
    ready.push_back(tmp("hub-seat-ready"));
    probe_seat(seat, ready.back());
  }
  for (const std::string& r : ready) ASSERT_TRUE(test_support::wait_for_path(r, kDiscoveryLimit));
  ASSERT_TRUE(wait_until([&] { return heard(status()) == 3; }, kDiscoveryLimit))
      << status().dump() << hub_->output();

  const CtlRun on = ctl({"lockout", "on", "--reason", "turbulence", "--json"});
  ASSERT_EQ(on.code, 0) << on.output;
  const json order = json::parse(on.output);
  EXPECT_EQ(order["active"], true);
  EXPECT_EQ(order["reason"], "turbulence");

  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status();
        return s.is_object() && s["lockout"]["seq"] == order["seq"] &&
               s["lockout"]["all_compliant"] == true && s["lockout"]["compliant"] == 3;
      },
      milliseconds(10'000)))
      << s.dump(2);
  for (const json& seat : s["seats"]) {
    EXPECT_EQ(seat["compliant"], true) << seat.dump();
    EXPECT_EQ(seat["mode"], "locked") << seat.dump();
  }

  const CtlRun map = ctl({"status"});
  ASSERT_EQ(map.code, 0) << map.output;
  EXPECT_NE(map.output.find("lockout  ON (turbulence)"), std::string::npos) << map.output;
  EXPECT_NE(map.output.find("12C LOCK ok"), std::string::npos) << map.output;
  const CtlRun csv = ctl({"status", "--csv"});
  EXPECT_NE(csv.output.find("12B,locked,true"), std::string::npos) << csv.output;

  // The trail has the order and an acknowledgement from every seat, readable while the hub runs.
  const json acks = ctl_json({"audit", "--kind", "ack", "--db", db_});
  ASSERT_TRUE(acks.is_array()) << acks.dump();
  std::size_t for_order = 0;
  for (const json& a : acks) for_order += a["detail"]["lockout_seq"] == order["seq"] ? 1 : 0;
  EXPECT_EQ(for_order, 3U) << acks.dump(2);
}

TEST_F(HubProcess, CrewErrorsAreClearAndHaveTheirExitCodes) {
  use_domain(21);
  start_hub();
  const CtlRun takeoff = ctl({"phase", "takeoff"});
  EXPECT_EQ(takeoff.code, 4) << takeoff.output;
  EXPECT_NE(takeoff.output.find("boarding -> takeoff is not allowed"), std::string::npos)
      << takeoff.output;

  const CtlRun unknown = ctl({"maintain", "99K", "recalibrate"});
  EXPECT_EQ(unknown.code, 2) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown seat 99K"), std::string::npos) << unknown.output;
  EXPECT_EQ(ctl({"assign", "12Z", "--passenger", "p-1"}).code, 2) << "not a seat id";
  EXPECT_EQ(ctl({"lockout", "on"}).code, 2) << "needs a reason";
  EXPECT_EQ(ctl({"lockout", "on", "--reason", "boredom"}).code, 2);
  EXPECT_EQ(ctl({"frobnicate"}).code, 2);

  const CtlRun history = ctl({"history", "99K", "--db", db_});
  EXPECT_EQ(history.code, 2) << history.output;
  EXPECT_NE(history.output.find("unknown seat 99K"), std::string::npos) << history.output;
  const CtlRun date = ctl({"history", "--since", "2026-13-01", "--db", db_});
  EXPECT_EQ(date.code, 2) << date.output;
  EXPECT_NE(date.output.find("2026-13-01"), std::string::npos) << date.output;
  EXPECT_EQ(ctl({"due", "--older-than", "90x", "--db", db_}).code, 2);

  const CtlRun taxi = ctl({"phase", "taxi_out", "--json"});
  ASSERT_EQ(taxi.code, 0) << taxi.output;
  EXPECT_EQ(json::parse(taxi.output)["lockout"]["reason"], "taxi");
}

// The requests below come from a child process that has become nobody (uid 65534, group
// nogroup); the tests run as root, whom the hub lets do everything.
TEST_F(HubProcess, AnotherUserMayReadButNotCommandAndTheAuditNamesWhoAsked) {
  if (::geteuid() != 0) GTEST_SKIP() << "changing user needs root";
  use_domain(60);
  start_hub();
  ASSERT_EQ(::chmod(socket_.c_str(), 0666), 0);  // the file no longer keeps nobody out
  const test_support::TestUser nobody{65534, 65534, {}};
  json r =
      json::parse(test_support::request_as(nobody, socket_, R"({"cmd":"status"})"), nullptr, false);
  EXPECT_EQ(r["ok"], true) << r.dump();
  r = json::parse(test_support::request_as(
                      nobody, socket_,
                      R"({"cmd":"lockout","on":true,"reason":"turbulence","actor":"crew:FA9"})"),
                  nullptr, false);
  EXPECT_EQ(r["error"], "forbidden") << r.dump();
  EXPECT_NE(r.value("message", "").find("crew level"), std::string::npos) << r.dump();
  r = json::parse(test_support::request_as(nobody, socket_, R"({"cmd":"reset_depressurization"})"),
                  nullptr, false);
  EXPECT_EQ(r["error"], "forbidden") << r.dump();
  EXPECT_NE(r.value("message", "").find("maintenance level"), std::string::npos) << r.dump();
  EXPECT_EQ(status()["lockout"]["active"], false) << "the refused lockout did not happen";
  const std::string log = hub_->output();
  EXPECT_NE(log.find(R"("event":"control_forbidden")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("uid":65534)"), std::string::npos) << log;

  // Root may; the audit entry has the actor label and, beside it, who the kernel says asked.
  const CtlRun on = ctl({"lockout", "on", "--reason", "turbulence", "--actor", "crew:FA2"});
  ASSERT_EQ(on.code, 0) << on.output;
  json audit;
  json entry;
  ASSERT_TRUE(wait_until(
      [&] {
        audit = ctl_json({"audit", "--db", db_, "--kind", "lockout"});
        for (const json& e : audit.is_array() ? audit : json::array()) {
          if (e.value("actor", "") == "crew:FA2") entry = e;
        }
        return entry.is_object();
      },
      kCtlLimit))
      << audit.dump();
  EXPECT_EQ(entry["actor"], "crew:FA2") << entry.dump();
  const json detail = entry["detail"].is_string() ? json::parse(entry["detail"].get<std::string>())
                                                  : entry["detail"];
  EXPECT_EQ(detail["peer"]["uid"], 0) << entry.dump();
  EXPECT_EQ(detail["peer"]["gid"], 0) << entry.dump();
  EXPECT_GT(detail["peer"]["pid"].get<int>(), 0) << entry.dump();
}

TEST_F(HubProcess, ARequestPastItsDeadlineIsNotExecuted) {
  use_domain(61);
  start_hub();
  const std::int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  json r = agent_test::ask(
      socket_,
      {{"cmd", "lockout"}, {"on", true}, {"reason", "turbulence"}, {"deadline_ms", now - 1000}});
  EXPECT_EQ(r["error"], "deadline_exceeded") << r.dump();
  EXPECT_EQ(status()["lockout"]["active"], false) << "the late lockout did not happen";
  EXPECT_NE(hub_->output().find(R"("event":"control_deadline_exceeded")"), std::string::npos);
  r = agent_test::ask(
      socket_,
      {{"cmd", "lockout"}, {"on", true}, {"reason", "turbulence"}, {"deadline_ms", now + 60'000}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(status()["lockout"]["active"], true);
}

TEST_F(HubProcess, AnUnknownGroupInTheConfigIsAConfigError) {
  use_domain(62);
  const std::string config = tmp("hub-process-config") + ".json";
  files_.push_back(config);
  { std::ofstream(config) << R"({"control": {"crew_groups": ["no-such-group-xyz"]}})"; }
  std::vector<std::string> argv = hub_args();
  argv.insert(argv.end(), {"--config", config});
  const CtlRun r = run(argv);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("control.crew_groups[0]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no-such-group-xyz"), std::string::npos) << r.output;
}

TEST_F(HubProcess, CabinCtlWithoutAHubExitsThreeAndSaysSo) {
  use_domain(22);
  const CtlRun r = ctl({"status"});
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("cabin-hub is not running"), std::string::npos) << r.output;
  EXPECT_EQ(ctl({"lockout", "on", "--reason", "turbulence"}).code, 3);
  const CtlRun history = ctl({"history"});
  EXPECT_EQ(history.code, 3) << history.output;
  EXPECT_NE(history.output.find("--db"), std::string::npos) << "says how to do without the hub";
}

TEST_F(HubProcess, ARecordPublishedWhileTheHubIsDownIsStoredExactlyOnce) {
  use_domain(23);
  ChildProcess& first = start_hub();
  const std::string ready = tmp("hub-fake-ready");
  const std::string acked = tmp("hub-fake-acked");
  ChildProcess* seat =
      fake_seat({"--seat", "14A", "--ready", ready, "--record-id", "14A-77-1", "--acked", acked});
  ASSERT_TRUE(test_support::wait_for_path(ready, kDiscoveryLimit)) << seat->output();

  first.signal(SIGKILL);
  ASSERT_TRUE(wait_until([&] { return !first.running(); }, milliseconds(5000)));
  seat->signal(SIGUSR1);  // the seat publishes (and republishes) while the hub is down
  std::this_thread::sleep_for(milliseconds(1500));
  EXPECT_FALSE(test_support::wait_for_path(acked, milliseconds(10))) << "nobody to ack it";

  start_hub();  // same database, same socket path (the killed hub left the socket file)
  ASSERT_TRUE(test_support::wait_for_path(acked, kDiscoveryLimit)) << hub_->output();
  // A resend after the ack (as after a lost ack) is acknowledged again, not stored again.
  const int acks_before = std::stoi(read_file(acked));
  seat->signal(SIGUSR2);
  ASSERT_TRUE(
      wait_until([&] { return std::stoi(read_file(acked)) > acks_before; }, milliseconds(10'000)));

  const json history = ctl_json({"history", "14A", "--db", db_});
  ASSERT_TRUE(history.is_array()) << history.dump();
  ASSERT_EQ(history.size(), 1U) << history.dump(2);
  EXPECT_EQ(history[0]["record_id"], "14A-77-1");
  EXPECT_EQ(history[0]["kind"], "zero_check");
  // Without --db, cabin-ctl asks the running hub where its database is.
  EXPECT_EQ(ctl_json({"history", "--kind", "zero_check"}).size(), 1U);

  const json due = ctl_json({"due", "--older-than", "90d", "--db", db_});
  ASSERT_TRUE(due.is_array()) << due.dump();
  std::vector<std::string> kinds;
  for (const json& d : due) {
    if (d["seat"] == "14A") kinds.push_back(d["kind"]);
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"precondition", "normalize", "recalibrate"}))
      << "the zero check passed just now; the others never ran";
  const CtlRun table = ctl({"due", "--older-than", "90d", "--db", db_});
  EXPECT_NE(table.output.find("never"), std::string::npos) << table.output;
}

TEST_F(HubProcess, AReaderRunsWhileTheHubWrites) {
  use_domain(24);
  start_hub();
  const std::string ready = tmp("hub-fake-ready");
  fake_seat({"--seat", "3C", "--ready", ready, "--pressure-kpa", "77.9"});
  ASSERT_TRUE(test_support::wait_for_path(ready, kDiscoveryLimit));
  std::size_t last = 0;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(ctl({"lockout", "on", "--reason", "crew"}).code, 0);
    ASSERT_EQ(ctl({"lockout", "off"}).code, 0);
    const json trail = ctl_json({"audit", "--db", db_});
    ASSERT_TRUE(trail.is_array()) << "reader " << i;
    EXPECT_GE(trail.size(), last + 2) << "the reader sees the hub's writes as they commit";
    last = trail.size();
  }
}

TEST_F(HubProcess, TheHubRefusesABadConfigACorruptDatabaseAndASecondHub) {
  use_domain(25);
  const std::string config = tmp("hub-config") + ".json";
  files_.push_back(config);
  {
    std::ofstream out(config);
    out << R"({"depressurization": {"level_limt_ft": 9000}})";
  }
  std::vector<std::string> args = hub_args();
  args.insert(args.end(), {"--config", config});
  const CtlRun bad = run(args);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("depressurization.level_limt_ft"), std::string::npos) << bad.output;

  start_hub();
  const CtlRun second = run(hub_args());
  EXPECT_EQ(second.code, 3) << second.output;
  EXPECT_NE(second.output.find("another cabin-hub"), std::string::npos) << second.output;
  hub_->stop();

  const std::string corrupt = tmp("hub-corrupt") + ".db";
  files_.push_back(corrupt);
  {
    std::ofstream out(corrupt);
    out << std::string(8192, 'x');
  }
  std::vector<std::string> on_corrupt = hub_args();
  on_corrupt[2] = corrupt;
  const CtlRun broken = run(on_corrupt);
  EXPECT_EQ(broken.code, 3) << broken.output;
  EXPECT_NE(broken.output.find("db_unusable"), std::string::npos) << broken.output;
}

// A crew display in the test's own process: the last CabinState it heard.
class StateListener {
 public:
  explicit StateListener(int domain)
      : participant_(proto::ParticipantOptions{.domain_id = domain,
                                               .network = proto::Network::kLoopback,
                                               .name = "hub-kill-listener",
                                               .profiles_file = CABIN_DDS_PROFILES,
                                               .role = proto::Role::kObserver,
                                               .seat_id = {},
                                               .security_dir = {},
                                               .discovery = {}}),
        sub_(participant_, [this](const cabin::CabinState& s, const proto::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex_);
          last_ = s;
        }) {}
  std::optional<cabin::CabinState> last() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<cabin::CabinState> last_;
  proto::Participant participant_;
  proto::Subscriber<cabin::CabinState> sub_;  // last: no callback outlives the members
};

std::string reason_name(cabin::LockoutReason r) {
  static const char* const kNames[] = {"none",       "taxi",      "takeoff", "landing",
                                       "turbulence", "emergency", "crew"};
  const auto i = static_cast<std::size_t>(r);
  return i < std::size(kNames) ? kNames[i] : "?";
}

// The crew toggles the lockout; the hub is killed (SIGKILL) at pseudo-random moments, half the
// time with the database write-locked by another connection, so the audit rows are still queued.
// After each restart the hub's lockout is the one the listener last heard before the kill.
TEST_F(HubProcess, AfterKillNineTheHubHasTheLockoutTheSeatsLastHeard) {
  use_domain(27);
  constexpr int kToggleLimit = 100;
  constexpr int kKills = 5;
  constexpr auto kToggleTimeLimit = std::chrono::seconds(40);
  std::mt19937 random(20261213);  // fixed: the same moments on every run
  std::set<int> kill_after;
  while (kill_after.size() < kKills) {
    kill_after.insert(std::uniform_int_distribution<int>(3, kToggleLimit - 1)(random));
  }

  start_hub();
  StateListener listener(domain_);
  ASSERT_TRUE(wait_until([&] { return listener.last().has_value(); }, kDiscoveryLimit))
      << hub_->output();
  // A seat with a record to store across the kills: stored exactly once in the end.
  const std::string ready = tmp("hub-fake-ready");
  const std::string acked = tmp("hub-fake-acked");
  ChildProcess* seat =
      fake_seat({"--seat", "14A", "--ready", ready, "--record-id", "14A-99-1", "--acked", acked});
  ASSERT_TRUE(test_support::wait_for_path(ready, kDiscoveryLimit)) << seat->output();
  seat->signal(SIGUSR1);  // republished every second until acknowledged

  std::optional<storage::Database> other;
  std::optional<storage::Transaction> write_lock;  // after other: ends first
  bool locked_segment = true;
  bool on = false;
  int kills = 0;
  const auto deadline = Clock::now() + kToggleTimeLimit;
  for (int toggle = 0; toggle < kToggleLimit && Clock::now() < deadline; ++toggle) {
    if (locked_segment && !write_lock) {
      auto db = storage::Database::open(db_);
      ASSERT_TRUE(db.ok()) << db.error().message;
      other.emplace(std::move(*db));
      auto txn = storage::Transaction::begin(*other);  // BEGIN IMMEDIATE, held
      ASSERT_TRUE(txn.ok()) << txn.error().message;
      write_lock.emplace(std::move(*txn));
    }
    on = !on;
    const json reply =
        on ? ctl_json({"lockout", "on", "--reason", "emergency"}) : ctl_json({"lockout", "off"});
    ASSERT_TRUE(reply.is_object()) << "toggle " << toggle << "\n" << hub_->output();
    const std::uint32_t seq = reply["seq"].get<std::uint32_t>();
    ASSERT_TRUE(wait_until(
        [&] {
          const auto last = listener.last();
          return last && last->lockout_seq() >= seq;
        },
        milliseconds(5000)))
        << "toggle " << toggle;
    if (!kill_after.contains(toggle)) continue;

    std::this_thread::sleep_for(milliseconds(std::uniform_int_distribution<int>(0, 50)(random)));
    hub_->signal(SIGKILL);
    ASSERT_TRUE(wait_until([&] { return !hub_->running(); }, milliseconds(5000)));
    std::this_thread::sleep_for(milliseconds(300));  // what was on the wire has arrived
    const cabin::CabinState seen = *listener.last();
    write_lock.reset();  // rolled back: the hub must find the database free at start
    other.reset();
    ++kills;

    std::remove(socket_.c_str());  // the killed hub's socket file
    start_hub();
    json s;
    ASSERT_TRUE(wait_until(
        [&] {
          s = status();
          return s.is_object();
        },
        kStartLimit))
        << hub_->output();
    EXPECT_EQ(s["lockout"]["active"], seen.lockout_active())
        << "kill " << kills << (locked_segment ? " (database locked)" : "") << ": " << s.dump();
    EXPECT_EQ(s["lockout"]["reason"], reason_name(seen.lockout_reason())) << s.dump();
    EXPECT_EQ(s["lockout"]["crew_demand"], seen.lockout_active() ? "emergency" : "none");
    EXPECT_GT(s["lockout"]["seq"].get<std::uint32_t>(), seen.lockout_seq());
    on = seen.lockout_active();
    locked_segment = !locked_segment;
  }
  EXPECT_EQ(kills, kKills) << "the time limit came first";
  ASSERT_TRUE(test_support::wait_for_path(acked, kDiscoveryLimit)) << seat->output();
  const json history = ctl_json({"history", "14A", "--db", db_});
  ASSERT_TRUE(history.is_array()) << history.dump();
  EXPECT_EQ(history.size(), 1U) << "stored exactly once across the kills: " << history.dump(2);
}

TEST_F(HubProcess, ADamagedFlightStateFileIsKeptAsideAndTheHubStartsLockedOut) {
  use_domain(19);
  {
    std::ofstream out(flight_state());
    out << R"({"format":1,"phase":"cruise","crew_lo)";
  }
  start_hub();
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status();
        return s.is_object();
      },
      kStartLimit))
      << hub_->output();
  EXPECT_EQ(s["lockout"]["active"], true) << s.dump();
  EXPECT_EQ(s["lockout"]["crew_demand"], "crew") << s.dump();
  EXPECT_NE(hub_->output().find("flight_state_damaged"), std::string::npos) << hub_->output();
  ASSERT_TRUE(wait_until([&] { return std::ifstream(flight_state()).good(); }, kStartLimit));
  EXPECT_NE(read_file(flight_state()).find(R"("crew_lockout":"crew")"), std::string::npos)
      << "replaced by the state the seats were sent";
}

}  // namespace

namespace {

// A file system of its own for the hub's database: a small tmpfs mounted in a mount namespace
// private to this test process (the hub and cabin-ctl, its children, share it), so nothing is
// left mounted if the test dies. Needs CAP_SYS_ADMIN (root, as in CI).
class SmallDisk {
 public:
  explicit SmallDisk(std::string dir) : dir_(std::move(dir)) {
    if (::unshare(CLONE_NEWNS) != 0 ||
        ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
      why_not_ = std::string("no private mount namespace: ") + std::strerror(errno);
      return;
    }
    std::filesystem::create_directories(dir_);
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", 0, "size=4m,mode=0700") != 0) {
      why_not_ = std::string("cannot mount a tmpfs: ") + std::strerror(errno);
      return;
    }
    mounted_ = true;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::string& why_not() const { return why_not_; }
  // Writes a filler file until the file system is full (bounded by its size).
  void fill() {
    std::ofstream out(filler(), std::ios::binary);
    const std::string block(4096, 'f');
    for (int i = 0; i < 2048 && out.write(block.data(), block.size()); ++i) out.flush();
  }
  void free() { std::filesystem::remove(filler()); }

 private:
  std::string filler() const { return dir_ + "/filler"; }
  std::string dir_;
  std::string why_not_;
  bool mounted_ = false;
};

bool has_alarm(const json& status, const std::string& name) {
  if (!status.is_object()) return false;
  for (const json& a : status.value("alarms", json::array())) {
    if (a.value("alarm", "") == name) return true;
  }
  return false;
}

}  // namespace

// The disk under the database fills up while a seat has a record to store and the crew orders a
// lockout: the lockout goes out at once, the record is not refused (the seat keeps it), the
// alarm shows in the CabinState and in cabin-ctl status; once there is room again the record is
// stored exactly once and the alarms clear.
TEST_F(HubProcess, AFullDiskLosesNothingDelaysNoLockoutAndShowsTheAlarm) {
  use_domain(26);
  const std::string dir = test_support::unique_tmp_path("hub-small-disk");
  SmallDisk disk(dir);
  if (!disk.why_not().empty()) GTEST_SKIP() << disk.why_not() << " (run as root)";
  db_ = dir + "/hub.db";  // the files in dir go with it
  start_hub();
  StateListener listener(domain_);
  const std::string ready = tmp("hub-fake-ready");
  const std::string acked = tmp("hub-fake-acked");
  ChildProcess* seat =
      fake_seat({"--seat", "14A", "--ready", ready, "--record-id", "14A-88-1", "--acked", acked});
  ASSERT_TRUE(test_support::wait_for_path(ready, kDiscoveryLimit)) << seat->output();
  ASSERT_TRUE(wait_until([&] { return heard(status()) == 1; }, kDiscoveryLimit));

  disk.fill();
  seat->signal(SIGUSR1);  // the record, republished every second until acknowledged
  const json lockout = ctl_json({"lockout", "on", "--reason", "crew"});
  ASSERT_TRUE(lockout.is_object()) << hub_->output();
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status();
        return has_alarm(s, "storage") && s["lockout"]["acknowledged"] == 1;
      },
      milliseconds(20'000)))
      << s.dump(2) << hub_->output();
  EXPECT_TRUE(s["lockout"]["active"].get<bool>()) << "a full disk holds back no lockout";
  EXPECT_TRUE(has_alarm(s, "state_file")) << s.dump(2);
  EXPECT_TRUE(wait_until(
      [&] {
        const auto heard_state = listener.last();
        return heard_state && (heard_state->hub_alarms() & cabin::HUB_ALARM_STORAGE) != 0;
      },
      milliseconds(5000)))
      << "the displays hear the alarm";
  const CtlRun text = ctl({"status"});
  EXPECT_NE(text.output.find("ALARM    storage"), std::string::npos) << text.output;
  std::this_thread::sleep_for(milliseconds(2000));  // resends meanwhile
  EXPECT_FALSE(test_support::wait_for_path(acked, milliseconds(10)))
      << "nothing acknowledged (or refused) while the disk is full";

  disk.free();
  ASSERT_TRUE(test_support::wait_for_path(acked, milliseconds(30'000))) << hub_->output();
  ASSERT_TRUE(wait_until(
      [&] {
        s = status();
        return s.is_object() && s["alarms"].empty();
      },
      milliseconds(15'000)))
      << s.dump(2);
  EXPECT_EQ(s["counters"]["records_refused"], 0) << s.dump(2);
  const json history = ctl_json({"history", "14A", "--db", db_});
  ASSERT_TRUE(history.is_array()) << history.dump();
  EXPECT_EQ(history.size(), 1U) << history.dump(2);
  children_.clear();  // stopped before the disk goes
}

// Under systemd (Type=notify, WatchdogSec=1s; the test is the manager): READY=1 once the hub is
// up (database open, DDS up, its control socket answering), keep-alives from its loop that stop
// while it is stopped, STOPPING=1 at SIGTERM.
TEST_F(HubProcess, UnderItsServiceManagerReadyWhenUpKeepAlivesFromItsLoop) {
  use_domain(63);
  test_support::NotifyListener listener("@hub-notify-test-" + std::to_string(::getpid()));
  children_.push_back(test_support::start_supervised(listener, hub_args()));
  ChildProcess& hub = *children_.back();
  ASSERT_TRUE(listener.wait_for("READY=1", kStartLimit)) << hub.output();
  EXPECT_EQ(ctl({"status"}).code, 0) << hub.output();
  test_support::expect_keepalives_stop_while_stalled(hub, listener);
  test_support::expect_stopping_at_sigterm(hub, listener);
}
