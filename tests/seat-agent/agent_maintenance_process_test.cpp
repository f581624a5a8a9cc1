// Maintenance end to end on ptys: seat-board-sim (v1, empty seat) with its calibration rig on a
// second pty (--rig-pty), seat-agent with maintenance.rig_device on it and short timings;
// seat-agent-ctl starts the procedures. And a "rig" that never answers. Every wait is bounded;
// every child is stopped by its PID; temporary files are removed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <termios.h>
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
using agent_test::status_of;
using nlohmann::json;
using test_support::ChildProcess;
using test_support::run_tool;

// A pseudo-terminal nobody answers on: the test holds the master and never writes.
class SilentPty {
 public:
  SilentPty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
      throw std::runtime_error("posix_openpt failed");
    }
    path_ = ::ptsname(master_);
    termios t{};
    ::tcgetattr(master_, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(master_, TCSANOW, &t);
  }
  ~SilentPty() { ::close(master_); }
  const std::string& path() const { return path_; }

 private:
  int master_ = -1;
  std::string path_;
};

struct MaintainedSeat {
  explicit MaintainedSeat(const std::string& rig_device, bool serve_rig)
      : link(test_support::unique_tmp_path("maint-test-pty")),
        rig_link(test_support::unique_tmp_path("maint-test-rig")),
        socket(test_support::unique_tmp_path("maint-test") + ".sock"),
        status_file(test_support::unique_tmp_path("maint-test") + ".status.json"),
        config(test_support::unique_tmp_path("maint-test") + ".json"),
        calibration(test_support::unique_tmp_path("maint-test") + ".calibration.json") {
    std::vector<std::string> sim_argv{SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link",
                                      link,           "--rate",     "25", "--empty"};
    if (serve_rig) {
      sim_argv.push_back("--rig-pty");
      sim_argv.push_back(rig_link);
    }
    std::ofstream(config) << json{{"lockout", {{"initially", "unlocked"}}},
                                  {"maintenance",
                                   {{"rig_device", serve_rig ? rig_link : rig_device},
                                    {"rig_timeout_ms", 1500},
                                    {"calibration_out", calibration},
                                    {"zero_check", {{"settle_ms", 200}, {"measure_ms", 600}}},
                                    {"normalization", {{"settle_ms", 400}, {"measure_ms", 400}}}}}}
                                 .dump();
    sim = std::make_unique<ChildProcess>(sim_argv);
    EXPECT_TRUE(test_support::wait_for_path(link, 5s)) << sim->output();
    if (serve_rig) {
      EXPECT_TRUE(test_support::wait_for_path(rig_link, 5s)) << sim->output();
    }
    agent = std::make_unique<ChildProcess>(std::vector<std::string>{
        SEAT_AGENT, "--seat-id", "12C", "--device", link, "--protocol", "v1", "--config", config,
        "--control-socket", socket, "--status-file", status_file});
    EXPECT_TRUE(test_support::wait_for_path(socket, 5s)) << agent->output();
  }
  ~MaintainedSeat() {
    agent->stop();
    sim->stop();
    for (const std::string& p :
         {status_file, status_file + ".tmp", socket, config, calibration, calibration + ".tmp"}) {
      std::remove(p.c_str());
    }
  }
  bool ready() {
    return wait_until(
        [&] {
          const json s = status_of(socket);
          return s.contains("safety") && s["safety"]["state"] == "normal" &&
                 s["frames"]["processed"].get<int>() >= 10 && s["metrics"]["has_contact"] == false;
        },
        8s);
  }
  std::string ctl(std::vector<std::string> args, int* code) {
    std::vector<std::string> argv{SEAT_AGENT_CTL, "--socket", socket};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    *code = run_tool(argv, &out);
    return out;
  }
  // Waits (bounded) for the n-th maintenance record; returns status.maintenance.
  json record(std::uint64_t n, std::chrono::milliseconds limit) {
    json m;
    wait_until(
        [&] {
          const json s = status_of(socket);
          if (!s.contains("maintenance")) return false;
          m = s["maintenance"];
          return m["records"].get<std::uint64_t>() >= n && m["running"] == false;
        },
        limit);
    return m;
  }

  std::string link, rig_link, socket, status_file, config, calibration;
  std::unique_ptr<ChildProcess> sim, agent;
};

TEST(SeatAgentMaintenanceProcess, zero_check_and_normalization_on_the_simulated_rig) {
  MaintainedSeat seat("", true);
  ASSERT_TRUE(seat.ready()) << status_of(seat.socket).dump(2) << seat.agent->output();
  int code = -1;
  std::string out = seat.ctl({"maintain", "zero_check"}, &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("zero_check started"), std::string::npos) << out;
  json m = seat.record(1, 10s);
  ASSERT_EQ(m["records"], 1) << m.dump(2) << seat.agent->output();
  EXPECT_EQ(m["last"]["kind"], "zero_check");
  EXPECT_EQ(m["last"]["passed"], true) << m.dump(2);

  out = seat.ctl({"maintain", "normalize"}, &code);
  ASSERT_EQ(code, 0) << out;
  // While it runs the seat is in maintenance: the air-springs vented, the rig asked for loads.
  const json running = status_of(seat.socket);
  EXPECT_EQ(running["maintenance"]["running"], true) << running.dump(2);
  EXPECT_EQ(running["maintenance"]["kind"], "normalize");
  m = seat.record(2, 30s);
  ASSERT_EQ(m["records"], 2) << m.dump(2) << seat.agent->output() << seat.sim->output();
  EXPECT_EQ(m["last"]["kind"], "normalize");
  EXPECT_EQ(m["last"]["passed"], true) << m.dump(2) << seat.agent->output();
  // The new calibration is saved where configured, as a calibration-set file.
  const json cal = json::parse(read_file(seat.calibration), nullptr, false);
  ASSERT_TRUE(cal.is_object()) << read_file(seat.calibration) << seat.agent->output();
  EXPECT_EQ(cal["id"], "normalized seat 12C");
  const std::string log = seat.agent->output();
  EXPECT_NE(log.find(R"("event":"calibration")"), std::string::npos) << log;
  EXPECT_NE(log.find(R"("action":"record","kind":"normalize","passed":true)"), std::string::npos)
      << log;
  // The simulated rig answered each load once it was reached, and released it at the end.
  const std::string sim_log = seat.sim->output();
  EXPECT_NE(sim_log.find("calibration rig on"), std::string::npos) << sim_log;
}

TEST(SeatAgentMaintenanceProcess, a_rig_that_does_not_answer_fails_the_procedure_with_the_reason) {
  SilentPty silent;
  MaintainedSeat seat(silent.path(), false);
  ASSERT_TRUE(seat.ready()) << status_of(seat.socket).dump(2) << seat.agent->output();
  int code = -1;
  std::string out = seat.ctl({"maintain", "normalize"}, &code);
  ASSERT_EQ(code, 0) << out;
  const json m = seat.record(1, 10s);
  ASSERT_EQ(m["records"], 1) << m.dump(2) << seat.agent->output();
  EXPECT_EQ(m["last"]["passed"], false);
  const std::string summary = m["last"]["summary"].get<std::string>();
  EXPECT_NE(summary.find("normalize aborted: rig not answering on " + silent.path()),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("no answer to 'LOAD UNIFORM 0.500' within 1500 ms"), std::string::npos)
      << summary;
  // The agent goes on: the seat is usable and a zero check still runs.
  out = seat.ctl({"maintain", "zero_check"}, &code);
  EXPECT_EQ(code, 0) << out;
  const json z = seat.record(2, 10s);
  EXPECT_EQ(z["last"]["passed"], true) << z.dump(2);
}

TEST(SeatAgentMaintenanceProcess, without_a_rig_only_the_zero_check_runs) {
  MaintainedSeat seat("", false);
  ASSERT_TRUE(seat.ready()) << seat.agent->output();
  int code = -1;
  const std::string out = seat.ctl({"maintain", "recalibrate"}, &code);
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("no rig configured (maintenance.rig_device)"), std::string::npos) << out;
}

}  // namespace
