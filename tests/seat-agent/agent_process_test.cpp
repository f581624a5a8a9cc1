// seat-agent as a process against seat-board-sim on a pseudo-terminal: frames flow, local control
// over the socket (seat-agent-ctl and a direct client), the board's echo, a clean stop on
// SIGTERM, unplug and replug. Every wait is bounded; every child is stopped by its PID.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "test_support/agent_socket.hpp"
#include "test_support/child_process.hpp"

namespace {

using test_support::read_file;
using test_support::wait_until;

using namespace std::chrono_literals;
using agent_test::ask;
using agent_test::status_of;
using nlohmann::json;
using test_support::ChildProcess;
using test_support::run_tool;

// A board simulator and an agent on its pty, with private socket and status paths.
struct SeatUnderTest {
  explicit SeatUnderTest(const std::string& protocol, std::vector<std::string> sim_extra = {},
                         std::vector<std::string> agent_extra = {})
      : link(test_support::unique_tmp_path("agent-test-pty")),
        socket(test_support::unique_tmp_path("agent-test") + ".sock"),
        status_file(test_support::unique_tmp_path("agent-test") + ".status.json") {
    std::vector<std::string> sim_argv{SEAT_BOARD_SIM, "--protocol", protocol, "--pty-link",
                                      link,           "--rate",     "25"};
    sim_argv.insert(sim_argv.end(), sim_extra.begin(), sim_extra.end());
    sim = std::make_unique<ChildProcess>(sim_argv);
    EXPECT_TRUE(test_support::wait_for_path(link, 5s)) << sim->output();
    std::vector<std::string> agent_argv{SEAT_AGENT, "--seat-id",     "12C",      "--device",
                                        link,       "--protocol",    protocol,   "--control-socket",
                                        socket,     "--status-file", status_file};
    agent_argv.insert(agent_argv.end(), agent_extra.begin(), agent_extra.end());
    agent = std::make_unique<ChildProcess>(agent_argv);
    EXPECT_TRUE(test_support::wait_for_path(socket, 5s)) << agent->output();
  }
  ~SeatUnderTest() {
    agent->stop();
    sim->stop();
    std::remove(status_file.c_str());
    std::remove((status_file + ".tmp").c_str());
    std::remove(socket.c_str());
  }
  bool frames_flowing(std::chrono::milliseconds limit = 5s) {
    return wait_until(
        [&] {
          const json s = status_of(socket);
          return s.contains("link") && s["link"]["state"] == "connected" &&
                 s["frames"]["processed"].get<int>() >= 10;
        },
        limit);
  }
  std::string ctl(std::vector<std::string> args, int* code = nullptr) {
    std::vector<std::string> argv{SEAT_AGENT_CTL, "--socket", socket};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    const int rc = run_tool(argv, &out);
    if (code != nullptr) *code = rc;
    return out;
  }

  std::string link, socket, status_file;
  std::unique_ptr<ChildProcess> sim, agent;
};

TEST(SeatAgentProcess, v1_frames_flow_manual_level_fills_and_sigterm_leaves_the_board_safe) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  json s = status_of(seat.socket);
  EXPECT_EQ(s["decoder"]["dropped_total"], 0);
  EXPECT_EQ(s["safety"]["state"], "lockout");  // no lockout known yet: locked
  EXPECT_EQ(s["board"]["compressor_volts"], 0);

  int code = -1;
  seat.ctl({"lockout", "off"}, &code);
  EXPECT_EQ(code, 0);
  const std::string out = seat.ctl({"mode", "manual", "--level", "6"}, &code);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("\"ok\":true"), std::string::npos) << out;
  // The board's own status echo shows the compressor running into both air-springs.
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s.contains("board") && s["board"].is_object() &&
               s["board"]["compressor_volts"].get<int>() > 0 &&
               (s["board"]["valves"].get<int>() & 0x07) == 0x07;
      },
      5s))
      << s.dump(2);
  EXPECT_EQ(s["safety"]["state"], "normal");
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["pneumatics"]["gauge_kpa"][0].get<double>() > 0.3;
      },
      5s))
      << s.dump(2);
  // The status file is there for a technician to cat.
  const json file = json::parse(read_file(seat.status_file), nullptr, false);
  ASSERT_TRUE(file.is_object());
  EXPECT_EQ(file["seat"], "12C");

  const int status = seat.agent->stop(5000ms);
  ASSERT_TRUE(WIFEXITED(status)) << seat.agent->output();
  EXPECT_EQ(WEXITSTATUS(status), 0) << seat.agent->output();
  const std::string log = seat.agent->output();
  EXPECT_NE(
      log.find(
          R"("event":"stopped","cause":"the board applied the safe command","confirmed":true)"),
      std::string::npos)
      << log;
  // The last status the agent wrote: the board echoes the agent's last command, and it is safe.
  const json last = json::parse(read_file(seat.status_file), nullptr, false);
  ASSERT_TRUE(last.is_object());
  EXPECT_EQ(last["stopping"], true);
  EXPECT_EQ(last["board"]["applied_command_seq"], last["command"]["seq"]);
  EXPECT_EQ(last["board"]["valves"], 0);
  EXPECT_EQ(last["board"]["compressor_volts"], 0);
  EXPECT_FALSE(test_support::wait_for_path(seat.socket, 10ms));  // socket removed
  // Read the board side afterwards: valves closed, compressor off.
  std::string dump;
  ASSERT_EQ(run_tool({SEAT_LINK, "dump", "--device", seat.link, "--protocol", "v1", "--frames", "2",
                      "--json"},
                     &dump),
            0)
      << dump;
  // The tool's stderr (link state lines) is in the same log: take the first JSON line.
  const std::size_t at = dump.find("\n{");
  ASSERT_NE(at, std::string::npos) << dump;
  const json frame =
      json::parse(dump.substr(at + 1, dump.find('\n', at + 1) - at - 1), nullptr, false);
  ASSERT_TRUE(frame.contains("status")) << dump;
  EXPECT_EQ(frame["status"]["valves"], 0);
  EXPECT_EQ(frame["status"]["compressor_volts"], 0);
}

TEST(SeatAgentProcess, thesis_at_115200_baud_frames_flow_and_manual_inflates) {
  SeatUnderTest seat("thesis", {"--baud", "115200"}, {"--baud", "115200"});
  ASSERT_TRUE(seat.frames_flowing(8s)) << seat.agent->output();
  json s = status_of(seat.socket);
  EXPECT_EQ(s["decoder"]["dropped_total"], 0) << s.dump(2);
  EXPECT_TRUE(s["board"].is_null());
  EXPECT_TRUE(s["pneumatics"]["supply_v"].is_null());
  EXPECT_EQ(ask(seat.socket, {{"cmd", "lockout"}, {"active", false}})["ok"], true);
  EXPECT_EQ(ask(seat.socket, {{"cmd", "mode"}, {"mode", "manual"}, {"level", 8}})["ok"], true);
  // The sim's air-springs follow MC2's valves: the gauge rises.
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["pneumatics"]["gauge_kpa"][0].get<double>() > 0.3;
      },
      8s))
      << s.dump(2);
  const int status = seat.agent->stop(5000ms);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NE(seat.agent->output().find(R"("confirmed":true)"), std::string::npos)
      << seat.agent->output();
}

TEST(SeatAgentProcess, unplug_makes_the_data_stale_and_replug_recovers) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  seat.sim->signal(SIGUSR1);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["link"]["state"] == "disconnected" && s["safety"]["state"] == "stale_data";
      },
      5s))
      << s.dump(2);
  seat.sim->signal(SIGUSR2);
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["link"]["state"] == "connected" && s["safety"]["state"] == "lockout";
      },
      8s))
      << s.dump(2) << seat.agent->output();
  EXPECT_GE(s["link"]["opens"].get<int>(), 2);
  const std::string log = seat.agent->output();
  EXPECT_NE(log.find(R"("event":"link","from":"connected","to":"disconnected")"), std::string::npos)
      << log;
}

TEST(SeatAgentProcess, recording_on_request_and_errors_in_the_response) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  const std::string path = test_support::unique_tmp_path("agent-test-rec") + ".jsonl";
  json r = ask(seat.socket, {{"cmd", "record"}, {"path", path}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  std::this_thread::sleep_for(500ms);
  r = ask(seat.socket, {{"cmd", "record-stop"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  const std::string text = read_file(path);
  std::remove(path.c_str());
  EXPECT_GE(std::count(text.begin(), text.end(), '\n'), 5);  // header + frames
  r = ask(seat.socket, {{"cmd", "record"}, {"path", "/nonexistent/dir/x.jsonl"}});
  EXPECT_EQ(r["ok"], false);
  EXPECT_NE(r["error"].get<std::string>().find("/nonexistent/dir/x.jsonl"), std::string::npos);
  r = ask(seat.socket, {{"cmd", "fly"}});
  EXPECT_EQ(r["ok"], false);
  r = ask(seat.socket, {{"cmd", "lockout"}, {"active", "yes"}});
  EXPECT_EQ(r["error"], "lockout: \"active\" must be true or false");
  // Still running and serving.
  EXPECT_EQ(status_of(seat.socket)["link"]["state"], "connected");
}

TEST(SeatAgentProcess, lockout_on_is_acknowledged_with_its_seq) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  int code = -1;
  seat.ctl({"lockout", "on", "--reason", "turbulence", "--seq", "42"}, &code);
  EXPECT_EQ(code, 0);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["lockout"]["acked_seq"] == 42 && s["lockout"]["compliant"] == true;
      },
      3s))
      << s.dump(2);
  EXPECT_EQ(s["lockout"]["reason"], "turbulence");
  const std::string table = seat.ctl({"status", "--table"}, &code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(table.find("lockout     known true  active true  reason turbulence"), std::string::npos)
      << table;
}

TEST(SeatAgentCtl, a_missing_socket_is_explained) {
  std::string out;
  EXPECT_EQ(run_tool({SEAT_AGENT_CTL, "--socket", "/tmp/no-such-agent.sock", "status"}, &out), 2);
  EXPECT_NE(out.find("no control socket at /tmp/no-such-agent.sock (is seat-agent running"),
            std::string::npos)
      << out;
}

TEST(SeatAgentCli, a_bad_configuration_exits_1_with_the_message) {
  const std::string path = test_support::unique_tmp_path("agent-test-config") + ".json";
  std::ofstream(path) << R"({"safety": {"overvoltage_v": 30}})";
  std::string out;
  EXPECT_EQ(
      run_tool({SEAT_AGENT, "--seat-id", "12C", "--device", "/tmp/x", "--config", path}, &out), 1);
  std::remove(path.c_str());
  EXPECT_NE(
      out.find("seat-agent: " + path + ": safety.overvoltage_v: 30 is above the 24 V maximum"),
      std::string::npos)
      << out;
  EXPECT_EQ(run_tool({SEAT_AGENT, "--seat-id", "12c", "--device", "/tmp/x"}, &out), 1);
  EXPECT_NE(out.find("seat_id: \"12c\" is not a seat id"), std::string::npos) << out;
}

}  // namespace
