// Telling the service manager how the service is (systemd's notify protocol, Type=notify):
// READY=1 once it does its job, WATCHDOG=1 from its main loop while that loop turns, STOPPING=1
// when it begins to stop. A hung loop sends no keep-alive, and systemd (WatchdogSec) kills and
// restarts the service (docs/deployment.md "Supervision").
//
// Two parts: NotifyPolicy decides what is due, fed by a clock; NotifySocket sends datagrams to
// $NOTIFY_SOCKET. ServiceNotifier is the two together, what a runtime holds:
//
//   common::ServiceNotifier notify = common::ServiceNotifier::from_environment();
//   notify.ready(now);     // e.g. after the first valid board frame; once
//   notify.tick(now);      // every turn of the main loop: a keep-alive when one is due
//   notify.stopping();
//
// Without NOTIFY_SOCKET (not started by systemd, or a test) every call does nothing.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace common {

// The watchdog period systemd set (WatchdogSec, as $WATCHDOG_USEC) if it is meant for the process
// `self` ($WATCHDOG_PID unset or equal to it); nullopt when unset, zero, malformed or another's.
std::optional<std::chrono::microseconds> watchdog_period(const char* usec_text,
                                                         const char* pid_text, pid_t self);

// When to send what. Keep-alives go at half the watchdog period (what sd_watchdog_enabled(3)
// advises), so one late turn of the loop does not cost the service its life.
class NotifyPolicy {
 public:
  using Clock = std::chrono::steady_clock;

  explicit NotifyPolicy(std::optional<std::chrono::microseconds> watchdog) : watchdog_(watchdog) {}

  // "READY=1" the first time, nullopt after.
  std::optional<std::string_view> ready();
  // "WATCHDOG=1" when no keep-alive has gone for half the period (or none yet), else nullopt;
  // nullopt always without a watchdog and once stopping.
  std::optional<std::string_view> tick(Clock::time_point now);
  // "STOPPING=1" the first time, nullopt after.
  std::optional<std::string_view> stopping();

  std::optional<Clock::duration> keepalive_interval() const;

 private:
  std::optional<std::chrono::microseconds> watchdog_;
  std::optional<Clock::time_point> last_keepalive_;
  bool ready_sent_ = false;
  bool stopping_sent_ = false;
};

// Datagrams to the service manager's socket: a path, or an abstract name written with a leading
// '@' (systemd's notation for the leading NUL).
class NotifySocket {
 public:
  // Not connected when address is empty.
  explicit NotifySocket(std::string address);
  ~NotifySocket();
  NotifySocket(NotifySocket&& other) noexcept;
  NotifySocket& operator=(NotifySocket&&) = delete;
  NotifySocket(const NotifySocket&) = delete;
  NotifySocket& operator=(const NotifySocket&) = delete;

  bool enabled() const { return !address_.empty(); }
  // nullopt when sent (or disabled), else why not ("sendto @name: Connection refused").
  std::optional<std::string> send(std::string_view message);

 private:
  std::string address_;
  int fd_ = -1;
};

class ServiceNotifier {
 public:
  using Clock = NotifyPolicy::Clock;
  // on_error: told of the first message that could not be sent (later failures are quiet: a
  // broken socket would otherwise fill the log at the loop's rate).
  ServiceNotifier(NotifySocket socket, NotifyPolicy policy,
                  std::function<void(const std::string&)> on_error = {});
  // $NOTIFY_SOCKET, $WATCHDOG_USEC and $WATCHDOG_PID for this process.
  static ServiceNotifier from_environment(std::function<void(const std::string&)> on_error = {});

  void ready();
  void tick(Clock::time_point now);
  void stopping();
  std::optional<Clock::duration> keepalive_interval() const { return policy_.keepalive_interval(); }

 private:
  void send(std::optional<std::string_view> message);

  NotifySocket socket_;
  NotifyPolicy policy_;
  std::function<void(const std::string&)> on_error_;
  bool error_told_ = false;
};

}  // namespace common
