#include "hub_runtime/control_socket.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace cabin_hub {
namespace {

constexpr int kClientIdleMs = 5000;           // a connected client that sends nothing is dropped
constexpr std::size_t kMaxLineBytes = 65536;  // a longer request line is refused
constexpr mode_t kSocketMode = 0660;

using Clock = std::chrono::steady_clock;

bool fill_address(const std::string& path, sockaddr_un& addr) {
  std::memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof addr.sun_path) return false;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return true;
}

std::string errno_text(int err) { return std::error_code(err, std::generic_category()).message(); }

// Writes all of text; false on error.
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

std::string default_control_socket(int domain_id) {
  return "/tmp/cabin-hub-" + std::to_string(domain_id) + ".sock";
}

ControlServer::ControlServer(std::string path, Handler handler)
    : path_(std::move(path)), handler_(std::move(handler)) {
  sockaddr_un addr{};
  if (!fill_address(path_, addr)) {
    throw std::runtime_error("control socket path '" + path_ + "' is empty or longer than " +
                             std::to_string(sizeof addr.sun_path - 1) + " bytes");
  }
  // Someone answering there is another hub; a file nobody answers on is left by a killed one.
  if (ControlReply probe = control_request(path_, "", 200);
      probe.status != ControlStatus::kNotRunning) {
    throw std::runtime_error("control socket " + path_ + " is in use by a running process");
  }
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      throw std::runtime_error("control socket path " + path_ + " exists and is not a socket");
    }
    ::unlink(path_.c_str());
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) throw std::runtime_error("socket(AF_UNIX): " + errno_text(errno));
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::chmod(path_.c_str(), kSocketMode) != 0 || ::listen(listen_fd_, 16) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    throw std::runtime_error("control socket " + path_ + ": " + errno_text(err));
  }
  if (::pipe2(wake_, O_CLOEXEC) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    ::unlink(path_.c_str());
    throw std::runtime_error("pipe: " + errno_text(err));
  }
  thread_ = std::thread([this] { run(); });
}

ControlServer::~ControlServer() {
  stop_ = true;
  const char byte = 1;
  (void)!::write(wake_[1], &byte, 1);
  if (thread_.joinable()) thread_.join();
  ::close(listen_fd_);
  ::close(wake_[0]);
  ::close(wake_[1]);
  ::unlink(path_.c_str());
}

void ControlServer::run() {
  while (!stop_) {
    pollfd fds[2] = {{listen_fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if ((fds[1].revents & POLLIN) != 0) return;
    if ((fds[0].revents & POLLIN) == 0) continue;
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    serve(fd);
    ::close(fd);
  }
}

void ControlServer::serve(int fd) {
  std::string buffer;
  char chunk[4096];
  while (!stop_) {
    pollfd fds[2] = {{fd, POLLIN, 0}, {wake_[0], POLLIN, 0}};
    const int ready = ::poll(fds, 2, kClientIdleMs);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0 || (fds[1].revents & POLLIN) != 0) return;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    buffer.append(chunk, static_cast<std::size_t>(n));
    std::size_t eol = 0;
    while ((eol = buffer.find('\n')) != std::string::npos) {
      const std::string line = buffer.substr(0, eol);
      buffer.erase(0, eol + 1);
      if (line.empty()) continue;
      if (!write_all(fd, handler_(line) + "\n")) return;
    }
    if (buffer.size() > kMaxLineBytes) {
      (void)write_all(fd, R"({"ok":false,"error":"bad_request","message":"request too long"})"
                          "\n");
      return;
    }
  }
}

ControlReply control_request(const std::string& path, const std::string& line, int timeout_ms) {
  ControlReply reply;
  sockaddr_un addr{};
  if (!fill_address(path, addr)) {
    reply.error = "control socket path '" + path + "' is empty or too long";
    return reply;
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    reply.error = "socket(AF_UNIX): " + errno_text(errno);
    return reply;
  }
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    reply.status = err == ENOENT || err == ECONNREFUSED || err == ENOTSOCK
                       ? ControlStatus::kNotRunning
                       : ControlStatus::kFailed;
    reply.error = "cannot connect to " + path + ": " + errno_text(err);
    return reply;
  }
  if (line.empty()) {  // a probe: connecting was the question
    ::close(fd);
    reply.status = ControlStatus::kOk;
    return reply;
  }
  if (!write_all(fd, line + "\n")) {
    reply.error = "cannot send to " + path + ": " + errno_text(errno);
    ::close(fd);
    return reply;
  }
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string buffer;
  char chunk[4096];
  while (true) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      reply.status = ControlStatus::kTimeout;
      reply.error = "no answer from " + path + " within " + std::to_string(timeout_ms) + " ms";
      break;
    }
    pollfd pfd{fd, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(left));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) continue;
    const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      reply.status = ControlStatus::kNotRunning;
      reply.error = "the hub at " + path + " closed the connection without answering";
      break;
    }
    buffer.append(chunk, static_cast<std::size_t>(n));
    if (const auto eol = buffer.find('\n'); eol != std::string::npos) {
      reply.status = ControlStatus::kOk;
      reply.line = buffer.substr(0, eol);
      break;
    }
  }
  ::close(fd);
  return reply;
}

}  // namespace cabin_hub
