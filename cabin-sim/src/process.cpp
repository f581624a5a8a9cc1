#include "cabin_sim/process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <utility>

#include "common/exit_status.hpp"
#include "common/files.hpp"
#include "common/numbers.hpp"

namespace cabin_sim {
namespace {

std::string_view first_line(std::string_view text) { return text.substr(0, text.find('\n')); }

// The words of a line, split at spaces and tabs.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while ((at = line.find_first_not_of(" \t", at)) != std::string_view::npos) {
    const std::size_t end = line.find_first_of(" \t", at);
    out.push_back(line.substr(at, end == std::string_view::npos ? end : end - at));
    at = end;
  }
  return out;
}

// The fields of /proc/PID/stat after the parenthesised command name (which may hold spaces).
std::optional<std::vector<std::string_view>> stat_fields(std::string_view stat) {
  const std::string_view text = first_line(stat);
  const auto close_paren = text.rfind(')');
  if (close_paren == std::string_view::npos || text.size() < close_paren + 2) return std::nullopt;
  return words(text.substr(close_paren + 2));
}

}  // namespace

Process::Process(std::vector<std::string> argv, std::string log_path, bool stdin_pipe,
                 Scheduling scheduling)
    : argv_(std::move(argv)), log_path_(std::move(log_path)) {
  if (argv_.empty()) throw std::runtime_error("Process: empty command line");
  const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    throw std::runtime_error("cannot create " + log_path_ + ": " + std::strerror(errno));
  }
  int pipe_fds[2] = {-1, -1};
  if (stdin_pipe && ::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  std::vector<char*> args;
  for (std::string& a : argv_) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid_ == 0) {
    // Child: only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the parent died before prctl took effect
    ::setpgid(0, 0);  // Ctrl-C in the terminal reaches cabin-sim only; it stops the cabin
    // Below the parent, whatever the parent's own niceness (cabin-sim itself may run niced).
    if (scheduling.niceness > 0) {
      (void)::setpriority(PRIO_PROCESS, 0, ::getpriority(PRIO_PROCESS, 0) + scheduling.niceness);
    }
    const int in = stdin_pipe ? pipe_fds[0] : ::open("/dev/null", O_RDONLY);
    ::dup2(in, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    if (scheduling.fifo_priority > 0) {
      const rlimit rt_limit{kRtLimitSoftUs, kRtLimitHardUs};
      (void)::setrlimit(RLIMIT_RTTIME, &rt_limit);
      sched_param param{};
      param.sched_priority = scheduling.fifo_priority;
      if (::sched_setscheduler(0, SCHED_FIFO, &param) != 0) {
        const char refused[] =
            "cabin-sim: SCHED_FIFO refused (needs CAP_SYS_NICE): normal priority\n";
        (void)!::write(STDERR_FILENO, refused, sizeof refused - 1);
      }
    }
    ::execv(args[0], args.data());
    const char message[] = "cabin-sim: exec failed\n";
    (void)!::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::close(log_fd);
  if (stdin_pipe) {
    ::close(pipe_fds[0]);
    stdin_fd_ = pipe_fds[1];
  }
}

Process::~Process() {
  stop(std::chrono::milliseconds(3000));
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
}

bool Process::running() {
  if (status_) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = status;
    return false;
  }
  return r == 0;
}

void Process::signal(int signal_number) {
  if (running()) ::kill(pid_, signal_number);
}

int Process::stop(std::chrono::milliseconds grace) {
  stop_requested_ = true;
  if (status_) return *status_;
  if (!running()) return status_.value_or(0);
  ::kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) return *status_;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  killed_after_grace_ = true;
  int status = 0;
  ::waitpid(pid_, &status, 0);
  status_ = status;
  return status;
}

bool Process::write_line(const std::string& line) {
  if (stdin_fd_ < 0) return false;
  const std::string text = line + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(stdin_fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string Process::log_tail(std::size_t max_bytes) const {
  const std::string all = common::read_file(log_path_).value_or("");
  return all.size() <= max_bytes ? all : all.substr(all.size() - max_bytes);
}

std::string Process::exit_reason() {
  if (running()) return "still running";
  if (!status_) return "ended, its exit status unknown (not a child of this process any more)";
  return common::describe_wait_status(*status_);
}

std::string Process::death_report(std::size_t lines) {
  std::string out = exit_reason();
  const std::vector<std::string> tail =
      last_lines(common::read_file(log_path_).value_or(""), lines);
  if (tail.empty()) return out + "; its log " + log_path_ + " is empty";
  out += "; the last " +
         (tail.size() == 1 ? std::string("line") : std::to_string(tail.size()) + " lines") +
         " of " + log_path_ + ":";
  for (const std::string& line : tail) out += "\n    " + line;
  return out;
}

std::vector<std::string> last_lines(std::string_view text, std::size_t count) {
  std::vector<std::string> out;
  if (text.empty() || count == 0) return out;
  if (text.back() == '\n') text.remove_suffix(1);
  while (out.size() < count) {
    const std::size_t newline = text.rfind('\n');
    if (newline == std::string_view::npos) {
      out.emplace_back(text);
      break;
    }
    out.emplace_back(text.substr(newline + 1));
    text = text.substr(0, newline);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

std::optional<Usage> read_usage(pid_t pid) {
  const std::string base = "/proc/" + std::to_string(pid);
  const std::optional<std::string> stat = common::read_file(base + "/stat");
  if (!stat) return std::nullopt;
  const auto f = stat_fields(*stat);
  if (!f || f->size() < 13) return std::nullopt;
  // utime and stime, fields 14 and 15 (1-based) of the whole line, in clock ticks.
  const auto utime = common::parse_number<double>((*f)[11]);
  const auto stime = common::parse_number<double>((*f)[12]);
  if (!utime || !stime) return std::nullopt;
  Usage u;
  u.cpu_s = (*utime + *stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  const std::string rollup = common::read_file(base + "/smaps_rollup").value_or("");
  for (std::string_view rest = rollup; !rest.empty();) {
    const std::string_view line = first_line(rest);
    rest.remove_prefix(std::min(rest.size(), line.size() + 1));
    const std::vector<std::string_view> w = words(line);
    if (w.size() < 2) continue;
    const double kb = common::parse_number<double>(w[1]).value_or(0);
    if (w[0] == "Rss:") u.rss_mb = kb / 1024.0;
    if (w[0] == "Pss:") u.pss_mb = kb / 1024.0;
  }
  return u;
}

std::optional<std::int64_t> schedstat_run_ns(std::string_view text) {
  const std::optional<std::int64_t> ns =
      common::parse_number<std::int64_t>(text.substr(0, text.find_first_of(" \n")));
  if (!ns || *ns < 0) return std::nullopt;
  return ns;
}

ThreadCpuClock::ThreadCpuClock(pid_t pid) {
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  DIR* dir = ::opendir(tasks.c_str());
  if (dir == nullptr) return;
  while (const dirent* entry = ::readdir(dir)) {
    if (entry->d_name[0] == '.') continue;
    const std::string path = tasks + "/" + entry->d_name + "/schedstat";
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    threads_.push_back({fd, std::string_view(entry->d_name) == std::to_string(pid), 0});
  }
  ::closedir(dir);
  (void)read();
}

ThreadCpuClock::~ThreadCpuClock() {
  for (const Thread& t : threads_) ::close(t.fd);
}

ThreadCpuClock::Reading ThreadCpuClock::read() {
  Reading r;
  char text[96];
  for (Thread& t : threads_) {
    const ssize_t n = ::pread(t.fd, text, sizeof text - 1, 0);
    if (n > 0) {
      if (auto ns = schedstat_run_ns(std::string_view(text, static_cast<std::size_t>(n))))
        t.last_ns = *ns;
    }
    (t.main ? r.main_ns : r.others_ns) += t.last_ns;
  }
  return r;
}

std::optional<int> fifo_priority_of(pid_t pid) {
  const int policy = ::sched_getscheduler(pid);
  if (policy < 0) return std::nullopt;
  if ((policy & ~SCHED_RESET_ON_FORK) != SCHED_FIFO) return 0;
  sched_param param{};
  if (::sched_getparam(pid, &param) != 0) return std::nullopt;
  return param.sched_priority;
}

bool process_alive(pid_t pid) {
  if (pid <= 0) return false;
  if (::kill(pid, 0) != 0) return false;
  const std::optional<std::string> stat =
      common::read_file("/proc/" + std::to_string(pid) + "/stat");
  if (!stat || stat->empty()) return false;
  const std::string_view text = first_line(*stat);
  const auto close_paren = text.rfind(')');
  return close_paren == std::string_view::npos || text.size() < close_paren + 3 ||
         text[close_paren + 2] != 'Z';
}

}  // namespace cabin_sim
