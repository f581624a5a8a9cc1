// A child process for integration tests: forked and exec'd, stopped by its PID (SIGTERM, then
// SIGKILL after a grace period), never left behind, even when the test itself is killed. Its
// stdout and stderr go to a file so a failing test can show them.
//
//   test_support::ChildProcess sim({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link});
//   sim.signal(SIGUSR1);
//   sim.stop();  // also done by the destructor
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace test_support {

class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> argv) : argv_(std::move(argv)) {
    log_path_ =
        "/tmp/seat-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++) + ".log";
    if (argv_.empty() || ::access(argv_[0].c_str(), X_OK) != 0) {
      throw std::runtime_error("cannot run '" + (argv_.empty() ? "" : argv_[0]) + "'");
    }
    const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot create " + log_path_);
    std::vector<char*> args;
    for (auto& arg : argv_) args.push_back(arg.data());
    args.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) {
      ::close(log_fd);
      throw std::runtime_error("fork for " + argv_[0] + " failed");
    }
    if (pid_ == 0) {
      // Only async-signal-safe calls until exec. A test killed by its timeout or by a sanitizer
      // takes its children with it (SIGTERM: a cabin-sim among them stops its own), so no
      // process of one test outlives it to load the next.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      const int in = ::open("/dev/null", O_RDONLY);
      ::dup2(in, STDIN_FILENO);
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
      ::execve(args[0], args.data(), environ);
      ::_exit(127);
    }
    ::close(log_fd);
  }
  ~ChildProcess() {
    stop();
    ::unlink(log_path_.c_str());  // tests start only their own processes and leave no files
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_status_ = status;
      pid_ = -1;
      return false;
    }
    return true;
  }
  void signal(int sig) const {
    if (pid_ > 0) ::kill(pid_, sig);
  }
  // SIGTERM, wait up to grace, then SIGKILL. Returns the wait status.
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000)) {
    if (pid_ <= 0) return exit_status_;
    ::kill(pid_, SIGCONT);  // a stopped process cannot handle SIGTERM
    ::kill(pid_, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + grace;
    while (std::chrono::steady_clock::now() < deadline) {
      if (!running()) return exit_status_;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &exit_status_, 0);
    pid_ = -1;
    return exit_status_;
  }
  std::string output() const {
    std::ifstream in(log_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

 private:
  static int& counter() {
    static int value = 0;
    return value;
  }
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  int exit_status_ = 0;
};

// Polls pred every poll until it holds or limit has passed (then one last look). Bounded.
template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit,
                std::chrono::milliseconds poll = std::chrono::milliseconds(50)) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(poll);
  }
  return pred();
}

// A whole file as text ("" when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Waits (bounded) until a path exists.
inline bool wait_for_path(const std::string& path, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::access(path.c_str(), F_OK) == 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// A command run to its end (bounded by limit): its exit code (-1 if killed or timed out) and
// its stdout and stderr together.
struct RunResult {
  int code = -1;
  std::string output;
};
inline RunResult run_to_end(std::vector<std::string> argv, std::chrono::milliseconds limit,
                            std::chrono::milliseconds poll = std::chrono::milliseconds(20)) {
  ChildProcess child(std::move(argv));
  RunResult r;
  if (!wait_until([&] { return !child.running(); }, limit, poll)) {
    child.stop();
    r.output = "(timed out) " + child.output();
    return r;
  }
  const int status = child.stop();
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = child.output();
  return r;
}

// run_to_end for a short-lived tool (10 s at most): its exit code, and its output if asked for.
inline int run_tool(std::vector<std::string> argv, std::string* output = nullptr) {
  RunResult r = run_to_end(std::move(argv), std::chrono::seconds(10));
  if (output != nullptr) *output = std::move(r.output);
  return r.code;
}

inline std::string unique_tmp_path(const std::string& stem) {
  static int n = 0;
  return "/tmp/" + stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++);
}

}  // namespace test_support
