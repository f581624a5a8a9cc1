#include "common/service_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>
#include <utility>

#include "common/numbers.hpp"

namespace common {

std::optional<std::chrono::microseconds> watchdog_period(const char* usec_text,
                                                         const char* pid_text, pid_t self) {
  if (usec_text == nullptr) return std::nullopt;
  const std::optional<std::uint64_t> usec = parse_number<std::uint64_t>(usec_text);
  if (!usec || *usec == 0) return std::nullopt;
  if (pid_text != nullptr && *pid_text != '\0') {
    const std::optional<pid_t> pid = parse_number<pid_t>(pid_text);
    if (!pid || *pid != self) return std::nullopt;
  }
  return std::chrono::microseconds(static_cast<std::chrono::microseconds::rep>(*usec));
}

std::optional<std::string_view> NotifyPolicy::ready() {
  if (ready_sent_) return std::nullopt;
  ready_sent_ = true;
  return "READY=1";
}

std::optional<std::string_view> NotifyPolicy::tick(Clock::time_point now) {
  const std::optional<Clock::duration> interval = keepalive_interval();
  if (!interval || stopping_sent_) return std::nullopt;
  if (last_keepalive_ && now - *last_keepalive_ < *interval) return std::nullopt;
  last_keepalive_ = now;
  return "WATCHDOG=1";
}

std::optional<std::string_view> NotifyPolicy::stopping() {
  if (stopping_sent_) return std::nullopt;
  stopping_sent_ = true;
  return "STOPPING=1";
}

std::optional<NotifyPolicy::Clock::duration> NotifyPolicy::keepalive_interval() const {
  if (!watchdog_) return std::nullopt;
  return std::chrono::duration_cast<Clock::duration>(*watchdog_) / 2;
}

NotifySocket::NotifySocket(std::string address) : address_(std::move(address)) {
  if (!address_.empty()) fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
}

NotifySocket::~NotifySocket() {
  if (fd_ >= 0) ::close(fd_);
}

NotifySocket::NotifySocket(NotifySocket&& other) noexcept
    : address_(std::move(other.address_)), fd_(std::exchange(other.fd_, -1)) {
  other.address_.clear();
}

std::optional<std::string> NotifySocket::send(std::string_view message) {
  if (address_.empty()) return std::nullopt;
  const auto failed = [&](const char* what, int err) {
    return std::string(what) + " " + address_ + ": " +
           std::error_code(err, std::generic_category()).message();
  };
  if (fd_ < 0) return failed("socket for", errno);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (address_.size() >= sizeof addr.sun_path) return failed("sendto", ENAMETOOLONG);
  std::memcpy(addr.sun_path, address_.data(), address_.size());
  if (address_[0] == '@') addr.sun_path[0] = '\0';  // abstract: the length bounds the name
  const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + address_.size() +
                                          (address_[0] == '@' ? 0 : 1));
  // MSG_DONTWAIT: a service manager that stopped reading must not stall the loop it watches.
  if (::sendto(fd_, message.data(), message.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
               reinterpret_cast<const sockaddr*>(&addr), len) < 0) {
    return failed("sendto", errno);
  }
  return std::nullopt;
}

ServiceNotifier::ServiceNotifier(NotifySocket socket, NotifyPolicy policy,
                                 std::function<void(const std::string&)> on_error)
    : socket_(std::move(socket)), policy_(policy), on_error_(std::move(on_error)) {}

ServiceNotifier ServiceNotifier::from_environment(
    std::function<void(const std::string&)> on_error) {
  const char* address = std::getenv("NOTIFY_SOCKET");
  return ServiceNotifier(NotifySocket(address != nullptr ? address : ""),
                         NotifyPolicy(watchdog_period(std::getenv("WATCHDOG_USEC"),
                                                      std::getenv("WATCHDOG_PID"), ::getpid())),
                         std::move(on_error));
}

void ServiceNotifier::ready() { send(policy_.ready()); }
void ServiceNotifier::tick(Clock::time_point now) { send(policy_.tick(now)); }
void ServiceNotifier::stopping() { send(policy_.stopping()); }

void ServiceNotifier::send(std::optional<std::string_view> message) {
  if (!message || !socket_.enabled()) return;
  if (std::optional<std::string> error = socket_.send(*message); error && !error_told_) {
    error_told_ = true;
    if (on_error_) on_error_(*error);
  }
}

}  // namespace common
