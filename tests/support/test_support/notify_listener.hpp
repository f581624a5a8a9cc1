// The service manager's end of systemd's notify protocol, for tests of the services under it
// (Type=notify, WatchdogSec): a datagram socket the test binds, a child started with
// NOTIFY_SOCKET and WATCHDOG_USEC pointing at it, and the checks every supervised service
// must pass. Every wait is bounded.
//
//   test_support::NotifyListener listener("@hub-notify-" + std::to_string(::getpid()));
//   auto hub = test_support::start_supervised(listener, {CABIN_HUB, ...});
//   ASSERT_TRUE(listener.wait_for("READY=1", 10s));
//   test_support::expect_keepalives_stop_while_stalled(*hub, listener);
#pragma once

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "test_support/child_process.hpp"

namespace test_support {

struct NotifyMessage {
  std::chrono::steady_clock::time_point at;
  std::string text;
};

// A datagram socket bound to a path, or to an abstract name ('@' first, systemd's notation).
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
  std::optional<NotifyMessage> next(std::chrono::milliseconds limit) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(limit.count())) <= 0) return std::nullopt;
    char buffer[4096];
    const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
    if (n < 0) return std::nullopt;
    return NotifyMessage{std::chrono::steady_clock::now(),
                         std::string(buffer, static_cast<std::size_t>(n))};
  }
  // Everything that arrives during the next `span`.
  std::vector<NotifyMessage> collect(std::chrono::milliseconds span) {
    std::vector<NotifyMessage> out;
    const auto end = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < end) {
      if (auto m = next(std::max(left(end), std::chrono::milliseconds(1)))) {
        out.push_back(std::move(*m));
      }
    }
    return out;
  }
  // The first message equal to text within limit (others are dropped).
  bool wait_for(const std::string& text, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      if (auto m = next(std::max(left(end), std::chrono::milliseconds(1))); m && m->text == text) {
        return true;
      }
    }
    return false;
  }

 private:
  static std::chrono::milliseconds left(std::chrono::steady_clock::time_point end) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(end -
                                                                 std::chrono::steady_clock::now());
  }
  std::string address_;
  int fd_ = -1;
};

inline int count(const std::vector<NotifyMessage>& messages, const std::string& text) {
  return static_cast<int>(std::count_if(messages.begin(), messages.end(),
                                        [&](const NotifyMessage& m) { return m.text == text; }));
}

inline std::string texts(const std::vector<NotifyMessage>& messages) {
  std::string out;
  for (const NotifyMessage& m : messages) out += "[" + m.text + "] ";
  return out;
}

// A child started as systemd starts a Type=notify service with WatchdogSec: the environment is
// the child's only. watchdog_pid: $WATCHDOG_PID, or nullptr for none (the watchdog is the
// child's own).
inline std::unique_ptr<ChildProcess> start_supervised(const NotifyListener& listener,
                                                      std::vector<std::string> argv,
                                                      const char* watchdog_usec = "1000000",
                                                      const char* watchdog_pid = nullptr) {
  ::setenv("NOTIFY_SOCKET", listener.address().c_str(), 1);
  ::setenv("WATCHDOG_USEC", watchdog_usec, 1);
  if (watchdog_pid != nullptr) ::setenv("WATCHDOG_PID", watchdog_pid, 1);
  auto child = std::make_unique<ChildProcess>(std::move(argv));
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  ::unsetenv("WATCHDOG_PID");
  return child;
}

// 'T' once the kernel has stopped the process (SIGSTOP delivered), bounded.
inline bool wait_stopped(pid_t pid) {
  return wait_until(
      [&] {
        std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
        std::string line;
        std::getline(stat, line);
        const std::size_t paren = line.rfind(')');
        return paren != std::string::npos && paren + 2 < line.size() && line[paren + 2] == 'T';
      },
      std::chrono::seconds(2), std::chrono::milliseconds(10));
}

// For a ready child under WatchdogSec=1s: keep-alives at half the period, never faster (counted,
// not timed between arrivals: a test descheduled on a loaded machine reads two at once; the lower
// bound allows a slow, shared machine); none while the process is stopped, which is what
// systemd's watchdog sees of a hang; again once it runs.
inline void expect_keepalives_stop_while_stalled(ChildProcess& child, NotifyListener& listener) {
  using namespace std::chrono_literals;
  const std::vector<NotifyMessage> running = listener.collect(3000ms);
  const int keepalives = count(running, "WATCHDOG=1");
  EXPECT_GE(keepalives, 3) << texts(running) << child.output();
  EXPECT_LE(keepalives, 7) << texts(running);
  child.signal(SIGSTOP);
  ASSERT_TRUE(wait_stopped(child.pid()));
  (void)listener.collect(50ms);  // sent before the stop took hold
  const std::vector<NotifyMessage> stalled = listener.collect(2000ms);
  EXPECT_TRUE(stalled.empty()) << texts(stalled);
  child.signal(SIGCONT);
  EXPECT_TRUE(listener.wait_for("WATCHDOG=1", 5s)) << child.output();
}

// SIGTERM: a clean exit, with STOPPING=1 told first.
inline void expect_stopping_at_sigterm(ChildProcess& child, NotifyListener& listener) {
  using namespace std::chrono_literals;
  const int status = child.stop(5000ms);
  ASSERT_TRUE(WIFEXITED(status)) << child.output();
  EXPECT_EQ(WEXITSTATUS(status), 0) << child.output();
  EXPECT_TRUE(listener.wait_for("STOPPING=1", 1s)) << child.output();
}

}  // namespace test_support
