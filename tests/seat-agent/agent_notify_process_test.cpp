// seat-agent under a service manager's notify protocol, the way systemd runs it (Type=notify,
// WatchdogSec): the test is the manager. It binds its own notify socket, starts the real agent
// with NOTIFY_SOCKET and WATCHDOG_USEC, and a seat-board-sim on a pty, then checks READY=1 comes
// with the first frame and not before, keep-alives come at half the watchdog period from the
// agent's loop (none while the process is stopped, so a hung loop is seen), and STOPPING=1 at
// SIGTERM. Every wait is bounded; children are stopped by their PID.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "test_support/child_process.hpp"
#include "test_support/notify_listener.hpp"

namespace {

using namespace std::chrono_literals;
using test_support::ChildProcess;
using test_support::count;
using test_support::NotifyListener;
using test_support::NotifyMessage;
using test_support::texts;

// The agent started under the listener's socket; the environment is the child's only.
std::unique_ptr<ChildProcess> start_agent(const NotifyListener& listener, const std::string& link,
                                          const std::string& socket, const char* watchdog_usec,
                                          const char* watchdog_pid) {
  return test_support::start_supervised(
      listener,
      {SEAT_AGENT, "--seat-id", "12C", "--device", link, "--protocol", "v1", "--control-socket",
       socket, "--status-file", ""},
      watchdog_usec, watchdog_pid);
}

std::unique_ptr<ChildProcess> start_board(const std::string& link) {
  auto sim = std::make_unique<ChildProcess>(std::vector<std::string>{
      SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link, "--rate", "25"});
  EXPECT_TRUE(test_support::wait_for_path(link, 5s)) << sim->output();
  return sim;
}

TEST(SeatAgentNotify, ReadyAtTheFirstFrameKeepAlivesFromTheLoopStoppingAtSigterm) {
  NotifyListener listener("@seat-notify-test-" + std::to_string(::getpid()));
  const std::string link = test_support::unique_tmp_path("notify-test-pty");
  const std::string socket = test_support::unique_tmp_path("notify-test") + ".sock";
  // WatchdogSec=1s: a keep-alive every 500 ms.
  auto agent = start_agent(listener, link, socket, "1000000", nullptr);

  // No board yet: the loop runs (keep-alives) but the agent is not ready.
  const std::vector<NotifyMessage> before = listener.collect(1500ms);
  ASSERT_TRUE(agent->running()) << agent->output();
  EXPECT_EQ(count(before, "READY=1"), 0) << texts(before);
  EXPECT_GE(count(before, "WATCHDOG=1"), 2) << texts(before) << agent->output();

  auto sim = start_board(link);
  ASSERT_TRUE(listener.wait_for("READY=1", 10s)) << agent->output();

  test_support::expect_keepalives_stop_while_stalled(*agent, listener);
  test_support::expect_stopping_at_sigterm(*agent, listener);
  sim->stop();
  std::remove(socket.c_str());
}

TEST(SeatAgentNotify, APathSocketAndAWatchdogForAnotherProcessGetReadyButNoKeepAlives) {
  NotifyListener listener(test_support::unique_tmp_path("notify-test") + ".notify");
  const std::string link = test_support::unique_tmp_path("notify-test-pty");
  const std::string socket = test_support::unique_tmp_path("notify-test") + ".sock";
  auto sim = start_board(link);
  // WATCHDOG_PID names another process (pid 1): the watchdog is not this agent's.
  auto agent = start_agent(listener, link, socket, "1000000", "1");
  ASSERT_TRUE(listener.wait_for("READY=1", 10s)) << agent->output();
  const std::vector<NotifyMessage> after = listener.collect(1500ms);
  EXPECT_EQ(count(after, "WATCHDOG=1"), 0) << texts(after);
  agent->stop(5000ms);
  sim->stop();
  std::remove(socket.c_str());
}

}  // namespace
