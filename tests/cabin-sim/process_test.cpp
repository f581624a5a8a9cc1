// cabin_sim::Process as the cabin starts its processes: a child's scheduling (niceness, or
// SCHED_FIFO with RLIMIT_RTTIME as a watchdog) is what the kernel then reports, and a real-time
// child that spins is stopped rather than left to take the machine.
#include "cabin_sim/process.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

#include "../support/child_process.hpp"

using namespace std::chrono_literals;

namespace {

// Whether this process may use SCHED_FIFO at all (root or CAP_SYS_NICE): asked of a fork.
bool realtime_permitted() {
  const pid_t pid = ::fork();
  if (pid == 0) {
    sched_param param{};
    param.sched_priority = 1;
    ::_exit(::sched_setscheduler(0, SCHED_FIFO, &param) == 0 ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Bounded: until the child has exec'd (its name is the program's), at most 5 s.
bool wait_for_exec(pid_t pid, const std::string& name) {
  return test_support::wait_until(
      [&] {
        return test_support::read_file("/proc/" + std::to_string(pid) + "/comm") == name + "\n";
      },
      5s, 10ms);
}

std::string log_path(const std::string& stem) {
  return "/tmp/cabin-process-test-" + std::to_string(::getpid()) + "-" + stem + ".log";
}

}  // namespace

TEST(Process, RunsAChildAtTheFifoPriorityAskedOrSaysWhyNot) {
  const std::string log = log_path("fifo");
  {
    cabin_sim::Process child({"/bin/sleep", "10"}, log, false,
                             cabin_sim::Scheduling{.fifo_priority = 3});
    ASSERT_TRUE(wait_for_exec(child.pid(), "sleep"));
    if (realtime_permitted()) {
      EXPECT_EQ(cabin_sim::fifo_priority_of(child.pid()), 3);
      // The watchdog: 1 s of real-time CPU without blocking, then SIGXCPU; 2 s, SIGKILL.
      const std::string limits =
          test_support::read_file("/proc/" + std::to_string(child.pid()) + "/limits");
      EXPECT_NE(limits.find("Max realtime timeout      1000000              2000000"),
                std::string::npos)
          << limits;
    } else {
      EXPECT_EQ(cabin_sim::fifo_priority_of(child.pid()), 0);
      EXPECT_NE(child.log_tail(400).find("SCHED_FIFO refused"), std::string::npos);
    }
    child.stop(3s);
    EXPECT_EQ(cabin_sim::fifo_priority_of(child.pid()), std::nullopt);  // reaped: gone
  }
  std::remove(log.c_str());
}

TEST(Process, ANicedChildRunsAtNormalPriorityBelowItsParent) {
  const std::string log = log_path("nice");
  {
    cabin_sim::Process child({"/bin/sleep", "10"}, log, false,
                             cabin_sim::Scheduling{.niceness = 10});
    ASSERT_TRUE(wait_for_exec(child.pid(), "sleep"));
    EXPECT_EQ(cabin_sim::fifo_priority_of(child.pid()), 0);
    errno = 0;
    EXPECT_EQ(::getpriority(PRIO_PROCESS, static_cast<id_t>(child.pid())),
              ::getpriority(PRIO_PROCESS, 0) + 10);
    child.stop(3s);
  }
  std::remove(log.c_str());
}

// A real-time process that never blocks again is what would freeze a 2-core cabin machine: its
// RLIMIT_RTTIME stops it (SIGXCPU after 1 s of CPU). Where SCHED_FIFO is refused the spin runs at
// normal priority, nothing stops it, and the test stops it itself.
TEST(Process, ARealTimeChildThatSpinsIsStoppedByItsWatchdog) {
  const std::string log = log_path("spin");
  {
    cabin_sim::Process child({"/bin/sh", "-c", "while :; do :; done"}, log, false,
                             cabin_sim::Scheduling{.fifo_priority = 1});
    const bool permitted = realtime_permitted();
    const bool exited = test_support::wait_until([&] { return !child.running(); }, 10s, 100ms);
    if (permitted) {
      ASSERT_TRUE(exited) << "a spinning SCHED_FIFO child outlived its RLIMIT_RTTIME";
      ASSERT_TRUE(child.exit_status().has_value());
      EXPECT_TRUE(WIFSIGNALED(*child.exit_status()));
      const int signal_number = WTERMSIG(*child.exit_status());
      EXPECT_TRUE(signal_number == SIGXCPU || signal_number == SIGKILL) << signal_number;
    } else {
      EXPECT_FALSE(exited);
      child.stop(1s);
    }
  }
  std::remove(log.c_str());
}
