// Real seat-agents and the real cabin-hub on loopback DDS (issue 6, item 6): each seat-agent with
// its own seat-board-sim (v1, 25 Hz) on a pty, cabin-ctl as the crew. Each test on its own
// domain id (tests/proto/test_domain.hpp, offsets 28..30; the maintenance test 40 + pid % 190,
// inside 0..232); every wait is bounded; every child is stopped by its PID; temporary files are
// removed.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../proto/test_domain.hpp"
#include "../support/child_process.hpp"
#include "control_socket_client.hpp"

namespace {

using test_support::read_file;

using namespace std::chrono_literals;
using agent_test::ask;
using agent_test::status_of;
using nlohmann::json;
using std::chrono::milliseconds;
using test_support::ChildProcess;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kStartLimit{15'000};
constexpr milliseconds kDiscoveryLimit{20'000};

// Polls every 100 ms: a check often runs cabin-ctl.
template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  return test_support::wait_until(pred, limit, std::chrono::milliseconds(100));
}

struct Seat {
  std::string id;
  std::string link, socket, status_file, config, outbox;
  ChildProcess* sim = nullptr;
  ChildProcess* agent = nullptr;
};

class AgentDds : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
  void TearDown() override {
    // Agents before their boards, then the hub.
    for (auto it = children_.rbegin(); it != children_.rend(); ++it) (*it)->stop();
    children_.clear();
    for (const std::string& p : files_) {
      std::remove(p.c_str());
      std::remove((p + ".tmp").c_str());
    }
  }

  void use_domain(int offset) { use_domain_id(proto_test::test_domain(offset)); }
  void use_domain_id(int id) {
    domain_ = id;
    db_ = tmp("agent-dds-hub", ".db");
    hub_socket_ = tmp("agent-dds-hub", ".sock");
    for (const char* suffix : {"-wal", "-shm"}) files_.push_back(db_ + suffix);
  }
  std::string tmp(const std::string& stem, const std::string& suffix = "") {
    files_.push_back(test_support::unique_tmp_path(stem) + suffix);
    return files_.back();
  }
  ChildProcess* spawn(std::vector<std::string> argv) {
    children_.push_back(std::make_unique<ChildProcess>(std::move(argv)));
    return children_.back().get();
  }

  // Starts the hub and waits until cabin-ctl reaches it (a killed hub leaves its socket file).
  void start_hub() {
    hub_ = spawn({CABIN_HUB, "--db", db_, "--domain", std::to_string(domain_), "--profiles",
                  CABIN_DDS_PROFILES, "--control-socket", hub_socket_});
    ASSERT_TRUE(wait_until([&] { return ctl({"status"}).code == 0; }, kStartLimit))
        << hub_->output();
  }

  // A board simulator on a pty and a seat-agent on it with lockout.source "hub".
  Seat& add_seat(const std::string& id, std::vector<std::string> sim_extra = {},
                 const json& maintenance = nullptr) {
    seats_.push_back(std::make_unique<Seat>());
    Seat& s = *seats_.back();
    s.id = id;
    s.link = tmp("agent-dds-pty-" + id);
    s.socket = tmp("agent-dds-" + id, ".sock");
    s.status_file = tmp("agent-dds-" + id, ".status.json");
    s.config = tmp("agent-dds-" + id, ".json");
    s.outbox = tmp("agent-dds-" + id, ".outbox.json");
    files_.push_back(s.outbox + ".bad");
    json config{{"lockout", {{"source", "hub"}}},
                {"cabin",
                 {{"dds_profile", "loopback"},
                  {"profiles_file", CABIN_DDS_PROFILES},
                  {"hub_silence_ms", 3000},
                  {"outbox", s.outbox}}}};
    if (!maintenance.is_null()) config["maintenance"] = maintenance;
    std::ofstream(s.config) << config.dump();
    std::vector<std::string> sim_argv{SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link",
                                      s.link,         "--rate",     "25"};
    sim_argv.insert(sim_argv.end(), sim_extra.begin(), sim_extra.end());
    s.sim = spawn(sim_argv);
    EXPECT_TRUE(test_support::wait_for_path(s.link, 5s)) << s.sim->output();
    start_agent(s);
    return s;
  }
  void start_agent(Seat& s) {
    s.agent = spawn({SEAT_AGENT, "--seat-id", s.id, "--device", s.link, "--protocol", "v1",
                     "--config", s.config, "--control-socket", s.socket, "--status-file",
                     s.status_file, "--domain", std::to_string(domain_)});
    EXPECT_TRUE(test_support::wait_for_path(s.socket, kStartLimit)) << s.agent->output();
  }

  struct Run {
    int code = -1;
    std::string output;
  };
  Run ctl(std::vector<std::string> args) const {
    std::vector<std::string> argv = {CABIN_CTL, "--control-socket", hub_socket_};
    argv.insert(argv.end(), args.begin(), args.end());
    ChildProcess child(std::move(argv));
    Run r;
    if (!wait_until([&] { return !child.running(); }, 15s)) {
      child.stop();
      r.output = "(timed out) " + child.output();
      return r;
    }
    const int status = child.stop();
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.output = child.output();
    return r;
  }
  json ctl_json(std::vector<std::string> args) const {
    args.push_back("--json");
    const Run r = ctl(std::move(args));
    if (r.code != 0) return json();
    return json::parse(r.output, nullptr, false);
  }
  json hub_status() const { return ctl_json({"status"}); }

  // Waits (bounded) until the hub's ack has emptied the seat's outbox, then checks, 2 s later,
  // that record_id is stored exactly once. Returns the seat's history.
  json expect_delivered_once(const Seat& seat, const std::string& seat_id,
                             const std::string& record_id) {
    json box;
    EXPECT_TRUE(wait_until(
        [&] {
          box = json::parse(read_file(seat.outbox), nullptr, false);
          return box.is_object() && box["records"].empty();
        },
        10s))
        << read_file(seat.outbox) << agent_logs();
    std::this_thread::sleep_for(2000ms);
    const json history = ctl_json({"history", seat_id, "--db", db_});
    EXPECT_TRUE(history.is_array()) << history.dump();
    std::size_t ours = 0;
    for (const json& r : history) ours += r["record_id"] == record_id ? 1 : 0;
    EXPECT_EQ(ours, 1U) << history.dump(2);
    return history;
  }

  static const json* seat_in(const json& status, const std::string& id) {
    if (!status.is_object() || !status.contains("seats")) return nullptr;
    for (const json& s : status["seats"]) {
      if (s.value("seat", "") == id) return &s;
    }
    return nullptr;
  }
  // Every seat heard and acknowledging seq with the given mode.
  bool all_seats(const json& status, std::uint32_t seq, const std::string& mode) const {
    for (const auto& seat : seats_) {
      const json* s = seat_in(status, seat->id);
      if (s == nullptr || !s->value("heard", false)) return false;
      if (s->value("acked_lockout_seq", -1) != static_cast<int>(seq)) return false;
      if (s->value("mode", "") != mode) return false;
    }
    return true;
  }
  std::string agent_logs() const {
    std::string out;
    for (const auto& s : seats_) out += "--- " + s->id + "\n" + s->agent->output();
    return out;
  }

  int domain_ = 0;
  std::string db_, hub_socket_;
  ChildProcess* hub_ = nullptr;
  std::vector<std::unique_ptr<Seat>> seats_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
  std::vector<std::string> files_;
};

TEST_F(AgentDds, ThreeSeatAgentsAcknowledgeTheHubsLockoutAndResumeAfterIt) {
  use_domain(28);
  start_hub();
  for (const char* id : {"12A", "12B", "12C"}) add_seat(id);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        return s.is_object() && all_seats(s, s["lockout"]["seq"].get<std::uint32_t>(), "auto");
      },
      kDiscoveryLimit))
      << s.dump(2) << agent_logs();

  const Run on = ctl({"lockout", "on", "--reason", "turbulence", "--json"});
  ASSERT_EQ(on.code, 0) << on.output;
  const std::uint32_t seq = json::parse(on.output)["seq"].get<std::uint32_t>();
  const auto ordered = Clock::now();
  // Acknowledged (the seq applied, compressor off) at once; compliant (air-springs vented to
  // the take-off/landing state) once the sim's air-springs have emptied.
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        if (!s.is_object() || !all_seats(s, seq, "locked")) return false;
        for (const json& seat : s["seats"]) {
          if (seat["acknowledged"] != true) return false;
        }
        return true;
      },
      3s))
      << s.dump(2) << agent_logs();
  const auto acked_ms = std::chrono::duration_cast<milliseconds>(Clock::now() - ordered).count();
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        return s.is_object() && all_seats(s, seq, "locked") &&
               s["lockout"]["all_compliant"] == true && s["lockout"]["compliant"] == 3;
      },
      20s))
      << s.dump(2) << agent_logs();
  std::printf(
      "lockout on: 3 seats acknowledged (seq, compressor off) within %lld ms, compliant "
      "within %lld ms (cabin-ctl polling included)\n",
      static_cast<long long>(acked_ms),
      static_cast<long long>(
          std::chrono::duration_cast<milliseconds>(Clock::now() - ordered).count()));
  for (const auto& seat : seats_) {
    const json a = status_of(seat->socket);
    EXPECT_EQ(a["lockout"]["known"], true) << a.dump();
    EXPECT_EQ(a["lockout"]["reason"], "turbulence") << a.dump();
    EXPECT_EQ(a["lockout"]["acked_seq"], seq) << a.dump();
    EXPECT_EQ(a["command"]["compressor_volts"], 0) << a.dump();
    // Only the hub may set the lockout now.
    EXPECT_EQ(ask(seat->socket, {{"cmd", "lockout"}, {"active", false}})["ok"], false);
  }

  const Run off = ctl({"lockout", "off", "--json"});
  ASSERT_EQ(off.code, 0) << off.output;
  const std::uint32_t seq_off = json::parse(off.output)["seq"].get<std::uint32_t>();
  EXPECT_GT(seq_off, seq);
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        return s.is_object() && all_seats(s, seq_off, "auto");
      },
      10s))
      << s.dump(2) << agent_logs();
  for (const auto& seat : seats_) {
    const json a = status_of(seat->socket);
    EXPECT_EQ(a["lockout"]["active"], false) << a.dump();
    EXPECT_EQ(a["safety"]["state"], "normal") << a.dump();
  }

  // Commands: an assignment reaches the seat and shows in its status; a maintenance procedure
  // the seat cannot run (no rig) is refused with a clear message, never pretended.
  const Run assign = ctl({"assign", "12B", "--passenger", "p-7f3a"});
  ASSERT_EQ(assign.code, 0) << assign.output;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        const json* seat = seat_in(s, "12B");
        return seat != nullptr && seat->value("passenger", "") == "p-7f3a" &&
               (*seat)["last_command"].value("ok", false);
      },
      10s))
      << s.dump(2) << agent_logs();
  const Run maintain = ctl({"maintain", "12A", "recalibrate"});
  ASSERT_EQ(maintain.code, 0) << maintain.output;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        const json* seat = seat_in(s, "12A");
        return seat != nullptr && (*seat)["last_command"].contains("ok");
      },
      10s))
      << s.dump(2) << agent_logs();
  const json& refused = (*seat_in(s, "12A"))["last_command"];
  EXPECT_EQ(refused["ok"], false) << refused.dump();
  EXPECT_NE(refused["message"].get<std::string>().find("no rig configured"), std::string::npos)
      << refused.dump();
}

TEST_F(AgentDds, AFaultLatchedWhileTheHubIsDownIsStoredExactlyOnce) {
  use_domain(29);
  start_hub();
  Seat& seat = add_seat("14A");
  ASSERT_TRUE(wait_until(
      [&] {
        const json status = hub_status();
        const json* s = seat_in(status, "14A");
        return s != nullptr && s->value("heard", false);
      },
      kDiscoveryLimit))
      << agent_logs();

  hub_->signal(SIGKILL);
  ASSERT_TRUE(wait_until([&] { return !hub_->running(); }, 5s));
  const json estop = ask(seat.socket, {{"cmd", "estop"}});
  ASSERT_EQ(estop["ok"], true) << estop.dump();
  json box;
  ASSERT_TRUE(wait_until(
      [&] {
        box = json::parse(read_file(seat.outbox), nullptr, false);
        return box.is_object() && box["records"].size() == 1;
      },
      5s))
      << read_file(seat.outbox) << agent_logs();
  const std::string record_id = box["records"][0]["record_id"];
  EXPECT_NE(box["records"][0]["summary"].get<std::string>().find("emergency_stop"),
            std::string::npos)
      << box.dump(2);

  // The agent restarts while the hub is still down: the record survives in the outbox.
  const int stopped = seat.agent->stop(5000ms);
  ASSERT_TRUE(WIFEXITED(stopped)) << seat.agent->output();
  start_agent(seat);
  std::this_thread::sleep_for(1500ms);  // it re-publishes to nobody

  start_hub();  // same database
  json history;
  ASSERT_TRUE(wait_until(
      [&] {
        history = ctl_json({"history", "14A", "--db", db_});
        return history.is_array() && !history.empty();
      },
      kDiscoveryLimit))
      << history.dump() << hub_->output() << agent_logs();
  // The hub's ack empties the outbox; later resends (none) or duplicates are not stored again.
  history = expect_delivered_once(seat, "14A", record_id);
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history[0]["kind"], "fault") << history.dump(2);
  EXPECT_EQ(history.size(), 1U) << history.dump(2);
}

TEST_F(AgentDds, ASeatStartedAfterTheLockoutGetsItAtOnce) {
  use_domain(30);
  start_hub();
  const Run on = ctl({"lockout", "on", "--reason", "turbulence", "--json"});
  ASSERT_EQ(on.code, 0) << on.output;
  const std::uint32_t seq = json::parse(on.output)["seq"].get<std::uint32_t>();

  Seat& seat = add_seat("3C");
  const auto started = Clock::now();
  json a;
  ASSERT_TRUE(wait_until(
      [&] {
        a = status_of(seat.socket);
        return a.contains("lockout") && a["lockout"]["known"] == true &&
               a["lockout"]["seq"] == seq && a["lockout"]["active"] == true;
      },
      10s))
      << a.dump(2) << agent_logs();
  const auto known_ms = std::chrono::duration_cast<milliseconds>(Clock::now() - started).count();
  std::printf("late joiner knew lockout seq %u %lld ms after its control socket appeared\n", seq,
              static_cast<long long>(known_ms));
  EXPECT_LT(known_ms, 3000) << "well before the hub-silence timeout";
  EXPECT_EQ(a["lockout"]["reason"], "turbulence");
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        return s.is_object() && all_seats(s, seq, "locked") &&
               s["lockout"]["all_compliant"] == true;
      },
      10s))
      << s.dump(2) << agent_logs();
}

TEST_F(AgentDds, AZeroCheckStartedByTheHubIsStoredExactlyOnce) {
  use_domain_id(40 + static_cast<int>(::getpid() % 190));
  start_hub();
  Seat& seat =
      add_seat("15A", {"--empty"}, {{"zero_check", {{"settle_ms", 200}, {"measure_ms", 600}}}});
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        const json* one = seat_in(s, "15A");
        return one != nullptr && one->value("heard", false) && one->value("mode", "") == "auto";
      },
      kDiscoveryLimit))
      << s.dump(2) << agent_logs();
  ASSERT_TRUE(wait_until(
      [&] {
        const json a = status_of(seat.socket);
        return a.contains("metrics") && a["metrics"]["has_contact"] == false &&
               a["safety"]["state"] == "normal";
      },
      10s))
      << agent_logs();

  const Run maintain = ctl({"maintain", "15A", "zero"});
  ASSERT_EQ(maintain.code, 0) << maintain.output;
  ASSERT_TRUE(wait_until(
      [&] {
        s = hub_status();
        const json* one = seat_in(s, "15A");
        return one != nullptr && (*one)["last_command"].contains("ok");
      },
      10s))
      << s.dump(2) << agent_logs();
  const json& started = (*seat_in(s, "15A"))["last_command"];
  EXPECT_EQ(started["ok"], true) << started.dump();

  json history;
  ASSERT_TRUE(wait_until(
      [&] {
        history = ctl_json({"history", "15A", "--db", db_});
        return history.is_array() && !history.empty();
      },
      20s))
      << history.dump() << hub_->output() << agent_logs();
  ASSERT_EQ(history.size(), 1U) << history.dump(2);
  const json& record = history[0];
  EXPECT_EQ(record["kind"], "zero_check") << record.dump(2);
  EXPECT_EQ(record["passed"], true) << record.dump(2);
  const std::string record_id = record["record_id"];
  // The hub's ack empties the outbox; the record is not stored twice by the resends before it.
  history = expect_delivered_once(seat, "15A", record_id);
  EXPECT_EQ(history.size(), 1U) << history.dump(2);
  EXPECT_NE(agent_logs().find("zero-check record " + record_id + " queued"), std::string::npos)
      << agent_logs();
}

}  // namespace
