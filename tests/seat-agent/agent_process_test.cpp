// seat-agent as a process against seat-board-sim on a pseudo-terminal: frames flow, local control
// over the socket (seat-agent-ctl and a direct client), the board's echo, a clean stop on
// SIGTERM, unplug and replug. Every wait is bounded; every child is stopped by its PID.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "test_support/agent_socket.hpp"
#include "test_support/as_user.hpp"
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

// A private recordings directory and a configuration file naming it (and whatever else the test
// gives), removed at the end.
struct AgentConfigFile {
  explicit AgentConfigFile(json extra = json::object())
      : dir(test_support::unique_tmp_path("agent-test-rec")),
        path(test_support::unique_tmp_path("agent-test-config") + ".json") {
    std::filesystem::create_directory(dir);
    json config = {{"recording", {{"directory", dir}}}};
    config.merge_patch(extra);
    std::ofstream(path) << config.dump();
  }
  ~AgentConfigFile() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::remove(path.c_str());
  }
  std::vector<std::string> args() const { return {"--config", path}; }
  std::string dir, path;
};

TEST(SeatAgentProcess, recording_on_request_and_errors_in_the_response) {
  const AgentConfigFile config;
  SeatUnderTest seat("v1", {}, config.args());
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  json r = ask(seat.socket, {{"cmd", "record"}, {"path", "run.jsonl"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  std::this_thread::sleep_for(500ms);
  r = ask(seat.socket, {{"cmd", "record-stop"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  const std::string text = read_file(config.dir + "/run.jsonl");
  EXPECT_GE(std::count(text.begin(), text.end(), '\n'), 5);  // header + frames
  EXPECT_EQ(status_of(seat.socket)["recording"]["stopped"], "record-stop");
  // An absolute path directly inside the directory is the same as its name.
  r = ask(seat.socket, {{"cmd", "record"}, {"path", config.dir + "/second.jsonl"}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(ask(seat.socket, {{"cmd", "record-stop"}})["ok"], true);
  r = ask(seat.socket, {{"cmd", "fly"}});
  EXPECT_EQ(r["ok"], false);
  r = ask(seat.socket, {{"cmd", "lockout"}, {"active", "yes"}});
  EXPECT_EQ(r["error"], "lockout: \"active\" must be true or false");
  // Still running and serving.
  EXPECT_EQ(status_of(seat.socket)["link"]["state"], "connected");
}

TEST(SeatAgentProcess, record_refuses_every_path_that_leaves_the_recordings_directory) {
  const AgentConfigFile config;
  const std::string outside = test_support::unique_tmp_path("agent-test-outside");
  std::filesystem::create_directory(outside);
  // A symlink in the directory to a file outside it, and to a directory outside it.
  std::filesystem::create_symlink(outside + "/victim.jsonl", config.dir + "/link.jsonl");
  std::filesystem::create_directory_symlink(outside, config.dir + "/subdir");
  { std::ofstream(config.dir + "/existing.jsonl") << "keep me\n"; }
  SeatUnderTest seat("v1", {}, config.args());
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  for (const std::string& path :
       {outside + "/abs.jsonl", std::string("../escape.jsonl"), std::string("subdir/x.jsonl"),
        config.dir + "/../escape2.jsonl", config.dir + "/subdir/x.jsonl", std::string("link.jsonl"),
        std::string(".."), std::string("existing.jsonl"), std::string("/etc/passwd")}) {
    const json r = ask(seat.socket, {{"cmd", "record"}, {"path", path}});
    EXPECT_EQ(r["ok"], false) << path << ": " << r.dump();
    EXPECT_EQ(status_of(seat.socket)["recording"]["active"], false) << path;
  }
  std::error_code ec;
  EXPECT_TRUE(std::filesystem::is_empty(outside, ec)) << "a recording escaped into " << outside;
  EXPECT_FALSE(
      std::filesystem::exists(std::filesystem::path(config.dir).parent_path() / "escape.jsonl"));
  EXPECT_EQ(read_file(config.dir + "/existing.jsonl"), "keep me\n");
  EXPECT_EQ(read_file("/etc/passwd").find("frame"), std::string::npos);
  std::filesystem::remove_all(outside, ec);
}

TEST(SeatAgentProcess, a_recording_stops_at_its_size_cap_and_status_says_so) {
  constexpr std::uint64_t kCap = 8192;
  const AgentConfigFile config(json{{"recording", {{"max_bytes", kCap}}}});
  SeatUnderTest seat("v1", {}, config.args());
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  ASSERT_EQ(ask(seat.socket, {{"cmd", "record"}, {"path", "capped.jsonl"}})["ok"], true);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s["recording"]["active"] == false;
      },
      10s))
      << s.dump(2);
  EXPECT_NE(s["recording"]["stopped"].get<std::string>().find("size cap"), std::string::npos)
      << s["recording"].dump();
  EXPECT_EQ(s["recording"]["max_bytes"], kCap);
  const std::string text = read_file(config.dir + "/capped.jsonl");
  EXPECT_LE(text.size(), kCap);
  EXPECT_GE(std::count(text.begin(), text.end(), '\n'), 2);  // header + frames, whole lines
  EXPECT_EQ(text.back(), '\n');
  EXPECT_NE(seat.agent->output().find("size cap reached"), std::string::npos);
}

// The requests below come from a child process that has become nobody (uid 65534, group nogroup);
// the tests run as root, whom the agent lets do everything.
TEST(SeatAgentProcess, another_user_may_read_but_not_command_and_is_logged_with_its_uid) {
  if (::geteuid() != 0) GTEST_SKIP() << "changing user needs root";
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  ASSERT_EQ(::chmod(seat.socket.c_str(), 0666), 0);  // the file no longer keeps nobody out
  const test_support::TestUser nobody{65534, 65534, {}};
  json r = json::parse(test_support::request_as(nobody, seat.socket, R"({"cmd":"status"})"),
                       nullptr, false);
  EXPECT_EQ(r["ok"], true) << r.dump();
  r = json::parse(
      test_support::request_as(nobody, seat.socket,
                               R"({"cmd":"lockout","active":false,"actor":"crew:FA9"})"),
      nullptr, false);
  EXPECT_EQ(r["ok"], false) << r.dump();
  EXPECT_EQ(r["error"], "forbidden") << r.dump();
  EXPECT_NE(r["message"].get<std::string>().find("crew level"), std::string::npos) << r.dump();
  r = json::parse(
      test_support::request_as(nobody, seat.socket, R"({"cmd":"maintain","kind":"zero_check"})"),
      nullptr, false);
  EXPECT_EQ(r["error"], "forbidden") << r.dump();
  // Nothing happened: the lockout is as it was (unknown, held locked).
  EXPECT_EQ(status_of(seat.socket)["lockout"]["known"], false);
  // The same request from root works, and the log has both with who asked.
  EXPECT_EQ(ask(seat.socket, {{"cmd", "lockout"}, {"active", false}, {"actor", "crew:FA2"}})["ok"],
            true);
  const std::string log = seat.agent->output();
  EXPECT_NE(log.find(R"("event":"control_forbidden")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("actor":"crew:FA9","uid":65534,"gid":65534)"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("actor":"crew:FA2","uid":0,"gid":0)"), std::string::npos) << log;
}

TEST(SeatAgentProcess, a_crew_group_may_command_the_lockout_but_not_maintenance) {
  if (::geteuid() != 0) GTEST_SKIP() << "changing user needs root";
  const group* nogroup = ::getgrnam("nogroup");
  ASSERT_NE(nogroup, nullptr);
  const AgentConfigFile config(json{{"control", {{"crew_groups", {"nogroup"}}}}});
  SeatUnderTest seat("v1", {}, config.args());
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  ASSERT_EQ(::chmod(seat.socket.c_str(), 0666), 0);
  const test_support::TestUser crew{65534, nogroup->gr_gid, {}};
  json r = json::parse(
      test_support::request_as(crew, seat.socket, R"({"cmd":"lockout","active":false})"), nullptr,
      false);
  EXPECT_EQ(r["ok"], true) << r.dump();
  r = json::parse(test_support::request_as(crew, seat.socket, R"({"cmd":"reset"})"), nullptr,
                  false);
  EXPECT_EQ(r["error"], "forbidden") << r.dump();
  EXPECT_NE(r["message"].get<std::string>().find("maintenance level"), std::string::npos);
}

TEST(SeatAgentProcess, an_unknown_group_in_the_config_stops_the_agent_with_the_key) {
  const AgentConfigFile config(json{{"control", {{"maintenance_groups", {"no-such-group-xyz"}}}}});
  std::string out;
  const int code = run_tool({SEAT_AGENT, "--seat-id", "12C", "--device", "/dev/null", "--config",
                             config.path, "--check-config"},
                            &out);
  EXPECT_NE(code, 0) << out;
  EXPECT_NE(out.find("control.maintenance_groups[0]"), std::string::npos) << out;
  EXPECT_NE(out.find("no-such-group-xyz"), std::string::npos) << out;
}

TEST(SeatAgentProcess, a_request_past_its_deadline_is_not_executed) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  const std::int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  json r = ask(seat.socket, {{"cmd", "lockout"}, {"active", false}, {"deadline_ms", now - 1000}});
  EXPECT_EQ(r["ok"], false) << r.dump();
  EXPECT_EQ(r["error"], "deadline_exceeded") << r.dump();
  EXPECT_EQ(status_of(seat.socket)["lockout"]["known"], false);  // not released
  r = ask(seat.socket, {{"cmd", "lockout"}, {"active", false}, {"deadline_ms", now + 60'000}});
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(status_of(seat.socket)["lockout"]["known"], true);
  EXPECT_NE(seat.agent->output().find(R"("event":"control_deadline_exceeded")"), std::string::npos);
}

TEST(SeatAgentProcess, stalled_clients_delay_nobody_and_the_seventeenth_is_refused) {
  SeatUnderTest seat("v1");
  ASSERT_TRUE(seat.frames_flowing()) << seat.agent->output();
  std::vector<int> held;
  held.push_back(test_support::connect_unix(seat.socket));  // sends nothing
  held.push_back(test_support::connect_unix(seat.socket));  // half a line
  ASSERT_EQ(::send(held.back(), "{\"cmd\":", 7, MSG_NOSIGNAL), 7);
  held.push_back(test_support::connect_unix(seat.socket));  // asks and never reads
  std::string many;
  for (int i = 0; i < 200; ++i) many += "{\"cmd\":\"status\"}\n";
  (void)!::send(held.back(), many.data(), many.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  // Another client is answered at once, well within the agent's 5 s idle limit.
  std::string out;
  EXPECT_EQ(
      run_tool({SEAT_AGENT_CTL, "--socket", seat.socket, "--timeout-ms", "2000", "status"}, &out),
      0)
      << out;
  // Up to 16 at once: fill the rest, and one more is refused with a line.
  while (held.size() < 16) held.push_back(test_support::connect_unix(seat.socket));
  for (const int fd : held) ASSERT_GE(fd, 0);
  std::this_thread::sleep_for(200ms);  // the agent accepts them on its loop
  const json r = ask(seat.socket, {{"cmd", "status"}});
  EXPECT_EQ(r["error"], "busy") << r.dump();
  for (const int fd : held) ::close(fd);
  EXPECT_TRUE(wait_until([&] { return ask(seat.socket, {{"cmd", "status"}})["ok"] == true; }, 5s));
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
