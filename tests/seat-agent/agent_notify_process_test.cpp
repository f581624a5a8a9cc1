// seat-agent under a service manager's notify protocol, the way systemd runs it (Type=notify,
// WatchdogSec): the test is the manager. It binds its own notify socket, starts the real agent
// with NOTIFY_SOCKET and WATCHDOG_USEC, and a seat-board-sim on a pty, then checks READY=1 comes
// with the first frame and not before, keep-alives come at half the watchdog period from the
// agent's loop (none while the process is stopped, so a hung loop is seen), and STOPPING=1 at
// SIGTERM. Every wait is bounded; children are stopped by their PID.
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "test_support/child_process.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using test_support::ChildProcess;

struct Message {
  Clock::time_point at;
  std::string text;
};

// The manager's end: a datagram socket bound to a path, or to an abstract name ('@' first).
class NotifyListener {
 public:
  explicit NotifyListener(std::string address) : address_(std::move(address)) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, address_.data(), address_.size());
    const bool abstract = address_[0] == '@';
    if (abstract) addr.sun_path[0] = '\0';
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size() +
                                            (abstract ? 0 : 1));
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
      ADD_FAILURE() << "bind " << address_ << ": " << std::strerror(errno);
    }
  }
  ~NotifyListener() {
    ::close(fd_);
    if (address_[0] != '@') ::unlink(address_.c_str());
  }
  NotifyListener(const NotifyListener&) = delete;
  NotifyListener& operator=(const NotifyListener&) = delete;

  const std::string& address() const { return address_; }

  // The next message within limit, if any.
  std::optional<Message> next(std::chrono::milliseconds limit) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(limit.count())) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    return Message{Clock::now(), std::string(buffer, static_cast<std::size_t>(n))};
  }
  // Everything that arrives during the next `span`.
  std::vector<Message> collect(std::chrono::milliseconds span) {
    std::vector<Message> out;
    const auto end = Clock::now() + span;
    while (Clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      if (auto m = next(std::max(left, 1ms))) out.push_back(std::move(*m));
    }
    return out;
  }
  // The first message equal to text within limit (others are dropped).
  bool wait_for(const std::string& text, std::chrono::milliseconds limit) {
    const auto end = Clock::now() + limit;
    while (Clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
      if (auto m = next(std::max(left, 1ms)); m && m->text == text) return true;
    }
    return false;
  }

 private:
  std::string address_;
  int fd_ = -1;
};

int count(const std::vector<Message>& messages, const std::string& text) {
  int n = 0;
  for (const Message& m : messages) n += m.text == text ? 1 : 0;
  return n;
}

std::string texts(const std::vector<Message>& messages) {
  std::string out;
  for (const Message& m : messages) out += "[" + m.text + "] ";
  return out;
}

// 'T' once the kernel has stopped the process (SIGSTOP delivered), bounded.
bool wait_stopped(pid_t pid) {
  return test_support::wait_until(
      [&] {
        std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
        std::string line;
        std::getline(stat, line);
        const std::size_t paren = line.rfind(')');
        return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'T';
      },
      2s, 10ms);
}

// The agent started under the listener's socket; the environment is the child's only.
std::unique_ptr<ChildProcess> start_agent(const NotifyListener& listener, const std::string& link,
                                          const std::string& socket, const char* watchdog_usec,
                                          const char* watchdog_pid) {
  ::setenv("NOTIFY_SOCKET", listener.address().c_str(), 1);
  ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
  if (watchdog_pid != nullptr) ::setenv("WATCHDOG_PID", watchdog_pid, 1);
  auto agent = std::make_unique<ChildProcess>(
      std::vector<std::string>{SEAT_AGENT, "--seat-id", "12C", "--device", link, "--protocol", "v1",
                               "--control-socket", socket, "--status-file", ""});
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  return agent;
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
  const std::vector<Message> before = listener.collect(1500ms);
  ASSERT_TRUE(agent->running()) << agent->output();
  EXPECT_EQ(count(before, "READY=1"), 0) << texts(before);
  EXPECT_GE(count(before, "WATCHDOG=1"), 2) << texts(before) << agent->output();

  auto sim = start_board(link);
  ASSERT_TRUE(listener.wait_for("READY=1", 10s)) << agent->output();

  // At half the period, never faster. The lower bound allows a slow, shared machine.
  const std::vector<Message> running = listener.collect(3000ms);
  const int keepalives = count(running, "WATCHDOG=1");
  EXPECT_GE(keepalives, 3) << texts(running);
  EXPECT_LE(keepalives, 7) << texts(running);
  for (std::size_t i = 1; i < running.size(); ++i) {
    EXPECT_GE(running[i].at - running[i - 1].at, 250ms) << texts(running);
  }

  // A stopped loop sends nothing: what systemd's watchdog sees of a hang.
  agent->signal(SIGSTOP);
  ASSERT_TRUE(wait_stopped(agent->pid()));
  (void)listener.collect(50ms);  // sent before the stop took hold
  const std::vector<Message> stalled = listener.collect(2000ms);
  EXPECT_TRUE(stalled.empty()) << texts(stalled);
  agent->signal(SIGCONT);
  EXPECT_TRUE(listener.wait_for("WATCHDOG=1", 2s)) << agent->output();

  const int status = agent->stop(5000ms);
  ASSERT_TRUE(WIFEXITED(status)) << agent->output();
  EXPECT_EQ(WEXITSTATUS(status), 0) << agent->output();
  EXPECT_TRUE(listener.wait_for("STOPPING=1", 1s)) << agent->output();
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
  const std::vector<Message> after = listener.collect(1500ms);
  EXPECT_EQ(count(after, "WATCHDOG=1"), 0) << texts(after);
  agent->stop(5000ms);
  sim->stop();
  std::remove(socket.c_str());
}

}  // namespace
