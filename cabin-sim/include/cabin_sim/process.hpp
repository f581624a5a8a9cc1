// The cabin's processes, started and stopped by PID: fork + exec with the child's stdout and
// stderr in a log file, optionally a pipe to its stdin, and PR_SET_PDEATHSIG so a killed
// cabin-sim takes its children with it. Plus what /proc says about a process's CPU and memory.
// The I/O edge of cabin-sim; errors are exceptions (std::runtime_error), as in the other
// adapters.
//
//   cabin_sim::Process hub({"cabin-hub", "--db", db}, "/tmp/run/hub.log");
//   hub.signal(SIGKILL);   // a crash
//   int status = hub.stop(std::chrono::seconds(5));  // SIGTERM, then SIGKILL after the grace
//   hub.death_report();  // "killed by signal 9 (SIGKILL); the last 10 lines of /tmp/run/hub.log:
//   ..."
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cabin_sim {

// How a child is scheduled, set in the child before exec so every thread it starts inherits it:
// what a service manager's Nice= and CPUSchedulingPolicy=fifo do for a unit on board.
struct Scheduling {
  int niceness = 0;       // > 0: this much below the parent's CPU priority (setpriority)
  int fifo_priority = 0;  // 1..99: SCHED_FIFO, with RLIMIT_RTTIME as a watchdog (kRtLimit*);
                          // refused (no CAP_SYS_NICE): normal priority, said in its log
};
// A real-time child that runs this long without blocking is stopped: SIGXCPU at the soft limit,
// SIGKILL at the hard one. A spinning process must not take a 2-core machine with it.
inline constexpr long kRtLimitSoftUs = 1'000'000;
inline constexpr long kRtLimitHardUs = 2'000'000;

// How many of a dead child's last log lines its report shows: its last words, usually the reason.
inline constexpr std::size_t kLastLogLines = 10;

class Process {
 public:
  Process(std::vector<std::string> argv, std::string log_path, bool stdin_pipe = false,
          Scheduling scheduling = {});
  ~Process();  // stops it (SIGTERM, 3 s grace, SIGKILL)
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& log_path() const { return log_path_; }
  const std::vector<std::string>& argv() const { return argv_; }
  bool running();  // reaps it when it has exited
  std::optional<int> exit_status() const { return status_; }
  void signal(int signal_number);
  // SIGTERM, wait up to grace, then SIGKILL; returns the wait status (already reaped: that one).
  int stop(std::chrono::milliseconds grace);
  // Whether stop() was called: an exit before that was the child's own doing.
  bool stop_requested() const { return stop_requested_; }
  // Whether stop() had to send SIGKILL: the child did not end within the grace after SIGTERM.
  bool killed_after_grace() const { return killed_after_grace_; }
  // "exited with code 3", "killed by signal 9 (SIGKILL)", or "still running".
  std::string exit_reason();
  // Why it ended and its last log lines, for a message:
  //   exited with code 3; the last 2 lines of /tmp/run/agent.log:
  //       started
  //       why
  std::string death_report(std::size_t lines = kLastLogLines);
  // One line to its stdin (adds the newline); false when the pipe is closed.
  bool write_line(const std::string& line);
  std::string log_tail(std::size_t max_bytes) const;

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  std::optional<int> status_;
  bool stop_requested_ = false;
  bool killed_after_grace_ = false;
};

// The last `count` lines of a text, without their line ends; a last line without one counts.
std::vector<std::string> last_lines(std::string_view text, std::size_t count);

struct Usage {
  double cpu_s = 0;  // user + system since the process started
  double rss_mb = 0;
  double pss_mb = 0;  // proportional set size (/proc/PID/smaps_rollup): shared pages split
};
// nullopt when the process is gone or /proc is not readable.
std::optional<Usage> read_usage(pid_t pid);

// The CPU time a process's threads have had, in nanoseconds, its main thread (a seat agent's
// control loop, the hub's loop) apart from the others (Fast DDS's). From
// /proc/PID/task/TID/schedstat: /proc/PID/stat counts 10 ms ticks, and a lockout takes a few ms.
// Each thread's file is opened once, so a reading costs one pread per thread and can be taken
// just before and after a lockout toggle. A thread started afterwards is not counted; one that
// has ended keeps its last figure.
class ThreadCpuClock {
 public:
  struct Reading {
    std::int64_t main_ns = 0;
    std::int64_t others_ns = 0;
  };
  explicit ThreadCpuClock(pid_t pid);  // no threads (the process is gone): reads 0
  ~ThreadCpuClock();
  ThreadCpuClock(const ThreadCpuClock&) = delete;
  ThreadCpuClock& operator=(const ThreadCpuClock&) = delete;

  Reading read();
  std::size_t threads() const { return threads_.size(); }

 private:
  struct Thread {
    int fd = -1;
    bool main = false;
    std::int64_t last_ns = 0;
  };
  std::vector<Thread> threads_;
};
// The first field of a schedstat line: time on a CPU, ns. nullopt if the text is not one.
std::optional<std::int64_t> schedstat_run_ns(std::string_view text);

// True if a process with this PID exists (and is not a zombie of ours).
bool process_alive(pid_t pid);

// Its SCHED_FIFO priority, 0 when it runs at normal priority; nullopt when it is gone.
std::optional<int> fifo_priority_of(pid_t pid);

}  // namespace cabin_sim
