// A TCP proxy on loopback that cuts the link: it forwards byte for byte between the client and
// the server and, once `cut_after_bytes` bytes (both ways together, across connections) have
// passed, closes both sides at that exact byte. Or it loses a reply: once `lose_reply_after_up`
// bytes went up, whatever comes down is dropped (what goes up still passes) until the server
// closes, and then the client's side is closed, as when a reply is lost on its way. One
// connection at a time, on a thread of its own. For the tests and fleet-sim: a fault to inject,
// not part of the link.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace fleet {

class CutProxy {
 public:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

  explicit CutProxy(std::uint16_t server_port) : server_port_(server_port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a = loopback(0);
    if (listen_fd_ < 0 || ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listen_fd_, 16) != 0) {
      throw std::runtime_error("CutProxy: cannot listen on loopback");
    }
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { run(); });
  }
  ~CutProxy() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  CutProxy(const CutProxy&) = delete;
  CutProxy& operator=(const CutProxy&) = delete;

  std::uint16_t port() const { return port_; }

  // The next cut: after this many more bytes (kNever: none).
  void cut_after(std::int64_t bytes) {
    std::lock_guard lock(mutex_);
    budget_ = bytes;
    lose_after_up_ = kNever;
  }
  void lose_reply_after_up(std::int64_t up_bytes) {
    std::lock_guard lock(mutex_);
    budget_ = kNever;
    lose_after_up_ = up_bytes;
  }
  std::int64_t bytes_up() const { return up_; }
  std::int64_t bytes_down() const { return down_; }
  int cuts() const { return cuts_; }
  void reset_counts() {
    up_ = 0;
    down_ = 0;
  }

 private:
  static sockaddr_in loopback(std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
  }

  void run() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const int client = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (client < 0) continue;
      const int server = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
      sockaddr_in a = loopback(server_port_);
      if (::connect(server, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(server);
        ::close(client);
        continue;
      }
      pump(client, server);
    }
  }

  // Forwards until either side closes, the cut, or stop; every wait is 50 ms, re-checked.
  void pump(int client, int server) {
    char buffer[4096];
    bool losing = false;  // the reply is being lost: nothing more goes down
    while (!stop_) {
      pollfd p[2] = {{client, POLLIN, 0}, {server, POLLIN, 0}};
      if (::poll(p, 2, 50) <= 0) continue;
      for (int side = 0; side < 2; ++side) {
        if (!(p[side].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const bool up = side == 0;
        std::int64_t allowed = sizeof buffer;
        {
          std::lock_guard lock(mutex_);
          allowed = std::min<std::int64_t>(allowed, budget_);
          if (!up && !losing && lose_after_up_ != kNever && up_ >= lose_after_up_) {
            lose_after_up_ = kNever;
            losing = true;
            ++cuts_;
          }
          if (allowed == 0) {
            budget_ = kNever;
            ++cuts_;
          }
        }
        if (allowed == 0) {
          ::shutdown(client, SHUT_RDWR);
          ::close(client);
          ::close(server);
          return;
        }
        const ssize_t n = ::read(up ? client : server, buffer, static_cast<std::size_t>(allowed));
        if (n <= 0) {
          ::close(client);
          ::close(server);
          return;
        }
        if (up || !losing) {
          if (!write_all(up ? server : client, buffer, static_cast<std::size_t>(n))) {
            ::close(client);
            ::close(server);
            return;
          }
        }
        (up ? up_ : down_) += n;
        std::lock_guard lock(mutex_);
        if (budget_ != kNever) budget_ -= n;
      }
    }
    ::close(client);
    ::close(server);
  }

  static bool write_all(int fd, const char* data, std::size_t size) {
    while (size > 0) {
      const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
      if (n <= 0) return false;
      data += n;
      size -= static_cast<std::size_t>(n);
    }
    return true;
  }

  std::uint16_t server_port_;
  std::uint16_t port_ = 0;
  int listen_fd_ = -1;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::int64_t budget_ = kNever;
  std::int64_t lose_after_up_ = kNever;
  std::atomic<std::int64_t> up_{0};
  std::atomic<std::int64_t> down_{0};
  std::atomic<int> cuts_{0};
};

}  // namespace fleet
