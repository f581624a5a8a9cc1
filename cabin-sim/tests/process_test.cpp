// cabin_sim::Process as the cabin starts its processes: a child's scheduling (niceness, or
// SCHED_FIFO with RLIMIT_RTTIME as a watchdog) is what the kernel then reports, a real-time
// child that spins is stopped rather than left to take the machine, and a child that died says
// why (its exit code or signal, and its last log lines).
#include "cabin_sim/process.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include "common/exit_status.hpp"
#include "test_support/child_process.hpp"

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

// Bounded: until the child has exited, at most 5 s.
bool wait_for_exit(cabin_sim::Process& child) {
  return test_support::wait_until([&] { return !child.running(); }, 5s, 10ms);
}

// Bounded: until the log holds the text, at most 5 s.
bool wait_for_log(const std::string& log, const std::string& text) {
  return test_support::wait_until(
      [&] { return test_support::read_file(log).find(text) != std::string::npos; }, 5s, 10ms);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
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

// The CPU split the lockout benchmark reports (cpu_per_toggle_ms): a process's main thread apart
// from its other threads, from the kernel's per-thread schedstat.
TEST(ThreadCpuClock, SplitsAProcessesCpuIntoItsMainThreadAndTheOthers) {
  const auto thread_cpu_ns = [] {
    timespec t{};
    ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
  };
  // Bounded: this thread's CPU clock up by spin_ns, or 5 s of wall time.
  const auto spin = [&](std::int64_t spin_ns) {
    const std::int64_t start = thread_cpu_ns();
    const auto deadline = std::chrono::steady_clock::now() + 5s;
    while (thread_cpu_ns() - start < spin_ns && std::chrono::steady_clock::now() < deadline) {
    }
    return thread_cpu_ns() - start;
  };
  constexpr std::int64_t kSpinNs = 30'000'000;
  std::atomic<int> step{0};
  std::int64_t helper_spun_ns = 0;
  std::thread helper([&] {
    for (int i = 0; i < 5000 && step.load() == 0; ++i) std::this_thread::sleep_for(1ms);
    helper_spun_ns = spin(kSpinNs);
    step.store(2);
    // Alive until read: an ended thread's schedstat cannot be read any more.
    for (int i = 0; i < 5000 && step.load() != 3; ++i) std::this_thread::sleep_for(1ms);
  });
  cabin_sim::ThreadCpuClock clock(::getpid());  // the helper exists: it is counted
  EXPECT_GE(clock.threads(), 2U);
  const cabin_sim::ThreadCpuClock::Reading before = clock.read();
  const std::int64_t main_spun_ns = spin(kSpinNs);
  step.store(1);
  for (int i = 0; i < 5000 && step.load() != 2; ++i) std::this_thread::sleep_for(1ms);
  const cabin_sim::ThreadCpuClock::Reading after = clock.read();
  step.store(3);
  helper.join();
  ASSERT_GE(main_spun_ns, kSpinNs);
  ASSERT_GE(helper_spun_ns, kSpinNs);
  EXPECT_GE(after.main_ns - before.main_ns, main_spun_ns);
  EXPECT_GE(after.others_ns - before.others_ns, helper_spun_ns);
  // The helper's spin is not the main thread's: the main thread slept through it.
  EXPECT_LT(after.main_ns - before.main_ns, main_spun_ns + helper_spun_ns);
}

TEST(ThreadCpuClock, AProcessThatIsGoneReadsZero) {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  cabin_sim::ThreadCpuClock clock(pid);
  EXPECT_EQ(clock.threads(), 0U);
  EXPECT_EQ(clock.read().main_ns, 0);
  EXPECT_EQ(clock.read().others_ns, 0);
}

TEST(ThreadCpuClock, ReadsTheFirstFieldOfASchedstatLineOnly) {
  EXPECT_EQ(cabin_sim::schedstat_run_ns("4504978 6562 2\n"), 4504978);
  EXPECT_EQ(cabin_sim::schedstat_run_ns("0 0 0"), 0);
  EXPECT_FALSE(cabin_sim::schedstat_run_ns(""));
  EXPECT_FALSE(cabin_sim::schedstat_run_ns("abc 1 2"));
  EXPECT_FALSE(cabin_sim::schedstat_run_ns("-5 1 2"));
  EXPECT_FALSE(cabin_sim::schedstat_run_ns("12x 1 2"));
}

// The start-up failure nobody could explain: the message gave the agent's first log line only.
TEST(ProcessDeath, SaysTheExitCodeAndTheLastLogLines) {
  const std::string log = log_path("exit3");
  {
    cabin_sim::Process child({"/bin/sh", "-c", "echo started; echo why >&2; exit 3"}, log);
    ASSERT_TRUE(wait_for_exit(child));
    EXPECT_FALSE(child.stop_requested());
    EXPECT_EQ(child.exit_reason(), "exited with code 3");
    const std::string report = child.death_report();
    EXPECT_TRUE(contains(
        report, "exited with code 3; the last 2 lines of " + log + ":\n    started\n    why"))
        << report;
  }
  std::remove(log.c_str());
}

TEST(ProcessDeath, SaysWhichSignalKilledIt) {
  const std::string log = log_path("killed");
  {
    cabin_sim::Process child({"/bin/sh", "-c", "echo up; exec sleep 30"}, log);
    ASSERT_TRUE(wait_for_log(log, "up"));
    EXPECT_EQ(child.exit_reason(), "still running");
    child.signal(SIGKILL);
    ASSERT_TRUE(wait_for_exit(child));
    const std::string report = child.death_report();
    EXPECT_TRUE(contains(report, "killed by signal 9 (SIGKILL)")) << report;
    EXPECT_TRUE(contains(report, "the last line of " + log + ":\n    up")) << report;
  }
  std::remove(log.c_str());
}

TEST(ProcessDeath, ShowsOnlyTheLastTenLines) {
  const std::string log = log_path("long");
  {
    cabin_sim::Process child(
        {"/bin/sh", "-c", "i=1; while [ $i -le 25 ]; do echo line $i; i=$((i+1)); done; exit 1"},
        log);
    ASSERT_TRUE(wait_for_exit(child));
    const std::string report = child.death_report();
    EXPECT_TRUE(contains(report, "exited with code 1; the last 10 lines of")) << report;
    EXPECT_TRUE(contains(report, "\n    line 16\n")) << report;
    EXPECT_TRUE(report.ends_with("\n    line 25")) << report;
    EXPECT_FALSE(contains(report, "line 15")) << report;
  }
  std::remove(log.c_str());
}

TEST(ProcessDeath, SaysWhenItsLogIsEmpty) {
  const std::string log = log_path("silent");
  {
    cabin_sim::Process child({"/bin/sh", "-c", "exit 4"}, log);
    ASSERT_TRUE(wait_for_exit(child));
    EXPECT_EQ(child.death_report(), "exited with code 4; its log " + log + " is empty");
  }
  std::remove(log.c_str());
}

// A child that ignores SIGTERM is killed after the grace, and that is said.
TEST(ProcessDeath, AStopThatNeededSigkillIsKnown) {
  const std::string log = log_path("stubborn");
  {
    cabin_sim::Process child({"/bin/sh", "-c", "trap '' TERM; echo stubborn; exec sleep 30"}, log);
    ASSERT_TRUE(wait_for_log(log, "stubborn"));  // the trap is set
    const int status = child.stop(200ms);
    EXPECT_TRUE(child.stop_requested());
    EXPECT_TRUE(child.killed_after_grace());
    EXPECT_EQ(common::describe_wait_status(status), "killed by signal 9 (SIGKILL)");
  }
  std::remove(log.c_str());
}

TEST(ProcessDeath, AStopThatSigtermEndedNeedsNoSigkill) {
  const std::string log = log_path("polite");
  {
    cabin_sim::Process child({"/bin/sleep", "30"}, log);
    ASSERT_TRUE(wait_for_exec(child.pid(), "sleep"));
    const int status = child.stop(3s);
    EXPECT_FALSE(child.killed_after_grace());
    EXPECT_EQ(common::describe_wait_status(status), "killed by signal 15 (SIGTERM)");
  }
  std::remove(log.c_str());
}

TEST(ProcessDeath, TakesTheLastLinesOfAText) {
  using cabin_sim::last_lines;
  using Lines = std::vector<std::string>;
  EXPECT_EQ(last_lines("", 10), Lines{});
  EXPECT_EQ(last_lines("a\nb\nc\n", 2), (Lines{"b", "c"}));
  EXPECT_EQ(last_lines("a\nb\nc", 10), (Lines{"a", "b", "c"}));  // the last without a newline
  EXPECT_EQ(last_lines("a\n\nb\n", 10), (Lines{"a", "", "b"}));
  EXPECT_EQ(last_lines("\n", 10), (Lines{""}));
  EXPECT_EQ(last_lines("a\nb\n", 0), Lines{});
}
