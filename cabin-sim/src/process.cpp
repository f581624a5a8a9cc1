#include "cabin_sim/process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cabin_sim {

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
    if (scheduling.niceness > 0) (void)::setpriority(PRIO_PROCESS, 0, scheduling.niceness);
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
  if (status_) return *status_;
  if (!running()) return status_.value_or(0);
  ::kill(pid_, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    if (!running()) return *status_;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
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
  std::ifstream in(log_path_, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  return all.size() <= max_bytes ? all : all.substr(all.size() - max_bytes);
}

std::optional<Usage> read_usage(pid_t pid) {
  const std::string base = "/proc/" + std::to_string(pid);
  std::ifstream stat(base + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return std::nullopt;
  // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
  const auto close_paren = text.rfind(')');
  if (close_paren == std::string::npos) return std::nullopt;
  std::istringstream fields(text.substr(close_paren + 2));
  std::vector<std::string> f;
  for (std::string w; fields >> w;) f.push_back(w);
  if (f.size() < 13) return std::nullopt;
  Usage u;
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  u.cpu_s = (std::stod(f[11]) + std::stod(f[12])) / ticks;  // fields 14, 15 (1-based)
  std::ifstream rollup(base + "/smaps_rollup");
  for (std::string line; std::getline(rollup, line);) {
    std::istringstream words(line);
    std::string key;
    double kb = 0;
    words >> key >> kb;
    if (key == "Rss:") u.rss_mb = kb / 1024.0;
    if (key == "Pss:") u.pss_mb = kb / 1024.0;
  }
  return u;
}

std::optional<std::int64_t> schedstat_run_ns(std::string_view text) {
  std::int64_t ns = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), ns);
  if (ec != std::errc() || end == text.data() || ns < 0) return std::nullopt;
  if (end != text.data() + text.size() && *end != ' ' && *end != '\n') return std::nullopt;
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
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const auto close_paren = text.rfind(')');
  return close_paren == std::string::npos || text.size() < close_paren + 3 ||
         text[close_paren + 2] != 'Z';
}

}  // namespace cabin_sim
