// Real seat-agents and the real cabin-hub on loopback DDS: each seat-agent with
// its own seat-board-sim (v1, 25 Hz) on a pty, cabin-ctl as the crew. Each test on its own
// domain id (tests/support/test_support/test_domain.hpp, offsets 28..32 and 35; the maintenance
// test 40 + pid % 190, inside 0..232); every wait is bounded; every child is stopped by its PID;
// temporary files are removed.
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

#include "test_support/agent_socket.hpp"
#include "test_support/child_process.hpp"
#include "test_support/live_cabin.hpp"
#include "test_support/test_domain.hpp"

namespace {

using test_support::read_file;

using namespace std::chrono_literals;
using agent_test::ask;
using agent_test::status_of;
using nlohmann::json;
using std::chrono::milliseconds;
using test_support::ChildProcess;
using Clock = std::chrono::steady_clock;

using test_support::kDiscoveryLimit;
using test_support::kStartLimit;
using test_support::poll_until;
using test_support::Seat;

class AgentDds : public test_support::LiveCabin {};

TEST_F(AgentDds, ThreeSeatAgentsAcknowledgeTheHubsLockoutAndResumeAfterIt) {
  use_domain(28);
  start_hub();
  for (const char* id : {"12A", "12B", "12C"}) add_seat(id);
  json s;
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
      [&] {
        const json status = hub_status();
        const json* s = seat_in(status, "14A");
        return s != nullptr && s->value("heard", false);
      },
      kDiscoveryLimit))
      << agent_logs();

  hub_->signal(SIGKILL);
  ASSERT_TRUE(poll_until([&] { return !hub_->running(); }, 5s));
  const json estop = ask(seat.socket, {{"cmd", "estop"}});
  ASSERT_EQ(estop["ok"], true) << estop.dump();
  json box;
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  // No bound on known_ms: a seq the seat could only have had from the hub, and known before the
  // 10 s wait ran out, is the behaviour; how fast is the system benchmark's to measure.
  EXPECT_EQ(a["lockout"]["reason"], "turbulence");
  json s;
  ASSERT_TRUE(poll_until(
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
  ASSERT_NO_FATAL_FAILURE(wait_ready_for_maintenance(seat));
  json s;

  const Run maintain = ctl({"maintain", "15A", "zero_check"});
  ASSERT_EQ(maintain.code, 0) << maintain.output;
  ASSERT_TRUE(poll_until(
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
  ASSERT_TRUE(poll_until(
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
  EXPECT_NE(agent_logs().find("zero_check record " + record_id + " queued"), std::string::npos)
      << agent_logs();
}

// A passed normalization's calibration set reaches the hub exactly once, and a
// replaced seat computer (a new agent for the same seat, no calibration file of its own) gets it
// back and measures with it; a seat with its own file keeps it.
TEST_F(AgentDds, ANormalizedSetIsStoredOnceAndAReplacedSeatComputerGetsItBack) {
  use_domain(31);
  start_hub();
  const std::string rig = tmp("agent-dds-rig-12C");
  const std::string cal_a = tmp("agent-dds-12C-a", ".calibration.json");
  files_.push_back(cal_a + ".tmp");
  // The deployed configuration: load what maintenance saves. The file is not there yet.
  Seat& first = add_seat("12C", {"--empty", "--rig-pty", rig}, rig_maintenance(rig, cal_a),
                         {{"calibration", cal_a}});
  ASSERT_NO_FATAL_FAILURE(wait_ready_for_maintenance(first));
  EXPECT_EQ(status_of(first.socket)["calibration"]["source"], "factory");

  const Run maintain = ctl({"maintain", "12C", "normalize"});
  ASSERT_EQ(maintain.code, 0) << maintain.output;
  json versions;
  ASSERT_TRUE(poll_until(
      [&] {
        versions = calibration_versions("12C");
        return versions.is_array() && !versions.empty();
      },
      40s))
      << versions.dump() << hub_->output() << agent_logs();
  ASSERT_EQ(versions.size(), 1U) << versions.dump(2);
  const std::string set_id = versions[0]["set_id"];
  EXPECT_EQ(versions[0]["version"], 1);
  EXPECT_EQ(versions[0]["mat"], "thesis-g5000-backrest");
  ASSERT_GT(set_id.size(), 4U);
  EXPECT_EQ(set_id.substr(set_id.size() - 4), "-cal");
  const std::string record_id = set_id.substr(0, set_id.size() - 4);
  // Acknowledged (the outbox empties), and the resends before the ack stored nothing twice.
  ASSERT_TRUE(outbox_empty(first, 10s)) << read_file(first.outbox) << agent_logs();
  const json history = expect_delivered_once(first, "12C", record_id);
  EXPECT_EQ(calibration_versions("12C").size(), 1U);
  for (const json& r : history) {
    if (r["record_id"] == record_id) {
      EXPECT_EQ(r["kind"], "normalize") << r.dump(2);
    }
  }
  const json own = status_of(first.socket)["calibration"];
  EXPECT_EQ(own["source"], "maintenance") << own.dump();
  EXPECT_EQ(own["id"], "normalized seat 12C") << own.dump();
  const json saved_a = json::parse(read_file(cal_a), nullptr, false);
  ASSERT_TRUE(saved_a.is_object()) << agent_logs();
  const Run stored = ctl({"calibration", "12C", "--version", "1", "--db", db_});
  ASSERT_EQ(stored.code, 0) << stored.output;
  const json stored_set = json::parse(stored.output, nullptr, false);
  EXPECT_EQ(stored_set, saved_a) << "the hub stores what the seat saved";

  // The seat computer is replaced: a new agent, nothing of the old one's files, on the same seat.
  ASSERT_TRUE(WIFEXITED(first.agent->stop(5000ms))) << first.agent->output();
  const std::string cal_b = tmp("agent-dds-12C-b", ".calibration.json");
  files_.push_back(cal_b + ".tmp");
  Seat& second = replace_agent(first, {{"calibration_out", cal_b}}, {{"calibration", cal_b}});
  const auto started = Clock::now();
  json c;
  ASSERT_TRUE(poll_until(
      [&] {
        c = status_of(second.socket)["calibration"];
        return c.is_object() && c["source"] == "hub";
      },
      15s))
      << c.dump() << hub_->output() << second.agent->output();
  std::printf("replaced seat computer on the hub's calibration set %lld ms after its socket\n",
              static_cast<long long>(
                  std::chrono::duration_cast<milliseconds>(Clock::now() - started).count()));
  EXPECT_EQ(c["set_id"], set_id) << c.dump();
  EXPECT_EQ(c["hub_version"], 1) << c.dump();
  EXPECT_EQ(c["id"], "normalized seat 12C") << c.dump();
  ASSERT_TRUE(
      poll_until([&] { return json::parse(read_file(cal_b), nullptr, false).is_object(); }, 5s))
      << second.agent->output();
  EXPECT_EQ(json::parse(read_file(cal_b)), stored_set)
      << "saved as the stored set, value for value";
  EXPECT_NE(second.agent->output().find("restored from the hub: calibration set " + set_id),
            std::string::npos)
      << second.agent->output();
  const json counters = hub_status()["counters"];
  EXPECT_GE(counters.value("calibrations_restored", 0), 1) << counters.dump();
  EXPECT_EQ(calibration_versions("12C").size(), 1U) << "a restored set is not sent back";

  // A seat computer with a calibration file of its own keeps it: the hub's copy never replaces
  // it (and it does not even ask).
  ASSERT_TRUE(WIFEXITED(second.agent->stop(5000ms))) << second.agent->output();
  const std::string cal_c = tmp("agent-dds-12C-c", ".calibration.json");
  json bench = saved_a;
  bench["id"] = "bench set 12C";
  std::ofstream(cal_c) << bench.dump(2);
  Seat& third = replace_agent(first, {{"calibration_out", cal_c}}, {{"calibration", cal_c}});
  ASSERT_TRUE(poll_until(
      [&] {
        c = status_of(third.socket)["calibration"];
        return c.is_object() && c["source"] == "file";
      },
      10s))
      << c.dump() << third.agent->output();
  std::this_thread::sleep_for(2000ms);
  c = status_of(third.socket)["calibration"];
  EXPECT_EQ(c["source"], "file") << c.dump();
  EXPECT_EQ(c["id"], "bench set 12C") << c.dump();
  EXPECT_EQ(third.agent->output().find("asking the hub"), std::string::npos)
      << third.agent->output();
}

TEST_F(AgentDds, ASetMadeWhileTheHubIsDownIsStoredOnceWhenItReturns) {
  use_domain(32);
  start_hub();
  const std::string rig = tmp("agent-dds-rig-14C");
  const std::string cal = tmp("agent-dds-14C", ".calibration.json");
  files_.push_back(cal + ".tmp");
  // A long hub silence: the seat stays unlocked (the hub's last word) while the hub is down, so
  // the technician can still run the procedure.
  Seat& seat = add_seat("14C", {"--empty", "--rig-pty", rig}, rig_maintenance(rig, cal),
                        {{"calibration", cal}, {"cabin", {{"hub_silence_ms", 60000}}}});
  ASSERT_NO_FATAL_FAILURE(wait_ready_for_maintenance(seat));

  hub_->signal(SIGKILL);
  ASSERT_TRUE(poll_until([&] { return !hub_->running(); }, 5s));
  const json started = ask(seat.socket, {{"cmd", "maintain"}, {"kind", "normalize"}});
  ASSERT_EQ(started["ok"], true) << started.dump() << agent_logs();
  json box;
  ASSERT_TRUE(poll_until(
      [&] {
        box = json::parse(read_file(seat.outbox), nullptr, false);
        return box.is_object() && box["calibration_sets"].size() == 1;
      },
      30s))
      << read_file(seat.outbox) << agent_logs();
  const std::string set_id = box["calibration_sets"][0]["set_id"];
  const std::string record_id = box["calibration_sets"][0]["record_id"];
  EXPECT_EQ(set_id, record_id + "-cal");

  // The agent restarts while the hub is still down: the set survives in the outbox, and the
  // agent now loads its own calibration file (so it asks the hub for nothing).
  ASSERT_TRUE(WIFEXITED(seat.agent->stop(5000ms))) << seat.agent->output();
  start_agent(seat);
  ASSERT_TRUE(poll_until(
      [&] { return seat.agent->output().find("1 calibration set(s)") != std::string::npos; }, 10s))
      << seat.agent->output();
  std::this_thread::sleep_for(1500ms);  // it re-publishes to nobody

  start_hub();  // same database
  json versions;
  ASSERT_TRUE(poll_until(
      [&] {
        versions = calibration_versions("14C");
        return versions.is_array() && !versions.empty();
      },
      kDiscoveryLimit))
      << versions.dump() << hub_->output() << agent_logs();
  ASSERT_TRUE(outbox_empty(seat, 10s)) << read_file(seat.outbox) << agent_logs();
  (void)expect_delivered_once(seat, "14C", record_id);
  versions = calibration_versions("14C");
  ASSERT_EQ(versions.size(), 1U) << versions.dump(2);
  EXPECT_EQ(versions[0]["set_id"], set_id);
  EXPECT_EQ(json::parse(ctl({"calibration", "14C", "--version", "1", "--db", db_}).output),
            json::parse(read_file(cal)))
      << "the set the seat saved while the hub was down";
  const json a = status_of(seat.socket)["calibration"];
  EXPECT_EQ(a["source"], "file") << a.dump();
  const json counters = hub_status()["counters"];
  EXPECT_EQ(counters.value("calibrations_stored", -1), 1) << counters.dump();
  EXPECT_EQ(counters.value("calibration_requests", -1), 0)
      << "a seat with its own calibration does not ask";
}

// A seat unit is the hardware: moved to another seat, it brings its calibration set with it, and
// the unit that takes its old place does not inherit a set measured on another mat.
TEST_F(AgentDds, AMovedSeatUnitBringsItsCalibrationSetAndItsHistory) {
  use_domain(35);
  start_hub();
  const std::string rig = tmp("agent-dds-rig-unit");
  const std::string cal_a = tmp("agent-dds-unit-a", ".calibration.json");
  files_.push_back(cal_a + ".tmp");
  const json unit_a = {{"unit_serial", "SU-2231-0001"}};
  json config_a = unit_a;
  config_a["calibration"] = cal_a;
  Seat& first =
      add_seat("12C", {"--empty", "--rig-pty", rig}, rig_maintenance(rig, cal_a), config_a);
  ASSERT_NO_FATAL_FAILURE(wait_ready_for_maintenance(first));
  ASSERT_EQ(ctl({"maintain", "12C", "normalize"}).code, 0);
  json versions;
  ASSERT_TRUE(poll_until(
      [&] {
        versions = calibration_versions("12C");
        return versions.is_array() && !versions.empty();
      },
      40s))
      << versions.dump() << hub_->output() << agent_logs();
  EXPECT_EQ(versions[0]["unit"], "SU-2231-0001") << versions.dump(2);
  const std::string set_id = versions[0]["set_id"];
  json units = ctl_json({"units", "--db", db_});
  ASSERT_EQ(units.size(), 1U) << units.dump();
  EXPECT_EQ(units[0]["seat"], "12C");
  EXPECT_EQ(units[0]["unit"], "SU-2231-0001");

  // The unit (boards and mat) is moved to 14A, under a new seat computer with nothing of its own.
  ASSERT_TRUE(WIFEXITED(first.agent->stop(5000ms))) << first.agent->output();
  const std::string cal_b = tmp("agent-dds-unit-b", ".calibration.json");
  files_.push_back(cal_b + ".tmp");
  json config_b = unit_a;
  config_b["calibration"] = cal_b;
  Seat& moved = new_agent_files("14A", rig_maintenance(rig, cal_b), config_b);
  moved.link = first.link;
  moved.sim = first.sim;
  start_agent(moved);
  json c;
  ASSERT_TRUE(poll_until(
      [&] {
        c = status_of(moved.socket)["calibration"];
        return c.is_object() && c["source"] == "hub";
      },
      20s))
      << c.dump() << hub_->output() << moved.agent->output();
  EXPECT_EQ(c["set_id"], set_id) << "measured at 12C, on this unit";

  // A new unit takes 12C: the set stored there was measured on the other unit's mat.
  Seat& fresh = add_seat("12C", {"--empty"}, nullptr, {{"unit_serial", "SU-2231-0002"}});
  ASSERT_TRUE(poll_until(
      [&] {
        return fresh.agent->output().find("no calibration set stored for unit SU-2231-0002") !=
               std::string::npos;
      },
      20s))
      << fresh.agent->output() << hub_->output();
  EXPECT_EQ(status_of(fresh.socket)["calibration"]["source"], "factory");

  units = ctl_json({"units", "--db", db_});
  ASSERT_EQ(units.size(), 2U) << units.dump();
  EXPECT_EQ(units[0]["seat"], "12C");
  EXPECT_EQ(units[0]["unit"], "SU-2231-0002");
  EXPECT_EQ(units[1]["seat"], "14A");
  EXPECT_EQ(units[1]["unit"], "SU-2231-0001");
  const json history = ctl_json({"units", "--unit", "SU-2231-0001", "--db", db_});
  ASSERT_EQ(history.size(), 2U) << history.dump();
  EXPECT_EQ(history[0]["seat"], "12C");
  EXPECT_FALSE(history[0]["to_ms"].is_null()) << "ended when the unit was heard at 14A";
  EXPECT_EQ(history[1]["seat"], "14A");
  EXPECT_TRUE(history[1]["to_ms"].is_null());
  EXPECT_EQ(ctl({"units", "--unit", "SU-9", "--db", db_}).code, 2) << "an unknown unit";
}

}  // namespace
