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
#include <optional>
#include <stdexcept>
#include <system_error>
#include <vector>

namespace cabin_hub {
namespace {

constexpr std::size_t kMaxLineBytes = 65536;  // a longer request line is refused
constexpr mode_t kSocketMode = 0660;
constexpr const char* kBusyLine =
    R"({"ok":false,"error":"busy","message":"too many control clients; try again"})"
    "\n";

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
  return std::string(kDefaultControlDirectory) + "/cabin-hub-" + std::to_string(domain_id) +
         ".sock";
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

// One connection: what it sent that is not a whole line yet, the answers it has not read yet, and
// when it last made progress.
struct ControlServer::Client {
  int fd = -1;
  std::optional<common::PeerCredentials> peer;
  std::string in;
  std::string out;
  Clock::time_point last_progress;
  bool close_after_out = false;
};

void ControlServer::run() {
  std::vector<Client> clients;
  std::vector<pollfd> fds;
  while (!stop_) {
    fds.clear();
    fds.push_back({wake_[0], POLLIN, 0});
    fds.push_back({listen_fd_, POLLIN, 0});
    for (const Client& c : clients) {
      // A client with answers it has not read is not read from: it cannot pile up more.
      fds.push_back({c.fd, static_cast<short>(c.out.empty() ? POLLIN : POLLOUT), 0});
    }
    const int ready = ::poll(fds.data(), fds.size(), kControlIdleMs / 5);
    if (ready < 0 && errno != EINTR) break;
    if (ready > 0 && (fds[0].revents & POLLIN) != 0) break;
    const auto now = Clock::now();
    std::vector<Client> kept;
    for (std::size_t i = 0; i < clients.size(); ++i) {
      Client& c = clients[i];
      const short revents = ready > 0 ? fds[i + 2].revents : 0;
      bool keep = revents == 0 || serve(c, revents);
      if (keep && revents == 0 &&
          now - c.last_progress > std::chrono::milliseconds(kControlIdleMs)) {
        keep = false;  // idle, half a line, or not reading its answers
      }
      if (keep) {
        kept.push_back(std::move(c));
      } else {
        ::close(c.fd);
      }
    }
    clients = std::move(kept);
    if (ready > 0 && (fds[1].revents & POLLIN) != 0) accept_client(clients);
  }
  for (const Client& c : clients) ::close(c.fd);
}

void ControlServer::accept_client(std::vector<Client>& clients) {
  const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
  if (fd < 0) return;
  if (clients.size() >= kMaxControlClients) {
    (void)!::send(fd, kBusyLine, std::strlen(kBusyLine), MSG_NOSIGNAL | MSG_DONTWAIT);
    ::close(fd);
    return;
  }
  clients.push_back(Client{fd, common::peer_credentials(fd), {}, {}, Clock::now(), false});
}

bool ControlServer::serve(Client& c, short revents) {
  if ((revents & POLLOUT) != 0) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) return errno == EAGAIN || errno == EINTR;
    c.out.erase(0, static_cast<std::size_t>(n));
    c.last_progress = Clock::now();
    return !(c.out.empty() && c.close_after_out);
  }
  if ((revents & (POLLIN | POLLHUP | POLLERR)) == 0) return true;
  char chunk[4096];
  const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, MSG_DONTWAIT);
  if (n < 0) return errno == EAGAIN || errno == EINTR;
  if (n == 0) return false;
  c.in.append(chunk, static_cast<std::size_t>(n));
  c.last_progress = Clock::now();
  std::size_t eol = 0;
  while ((eol = c.in.find('\n')) != std::string::npos) {
    const std::string line = c.in.substr(0, eol);
    c.in.erase(0, eol + 1);
    if (!line.empty()) c.out += handler_(line, c.peer) + "\n";
  }
  if (c.in.size() > kMaxLineBytes) {
    c.out += R"({"ok":false,"error":"bad_request","message":"request too long"})"
             "\n";
    c.close_after_out = true;
  }
  // Answer at once when the client reads; what does not fit waits for POLLOUT.
  if (!c.out.empty()) {
    const ssize_t sent = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (sent > 0) c.out.erase(0, static_cast<std::size_t>(sent));
    if (sent < 0 && errno != EAGAIN && errno != EINTR) return false;
  }
  return !(c.out.empty() && c.close_after_out);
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
  // A hub that refuses the connection (busy) answers and closes at once, maybe before the request
  // is sent: then the send fails with EPIPE and the answer is still there to read.
  const bool sent = write_all(fd, line + "\n");
  const int send_errno = errno;
  if (!sent && send_errno != EPIPE) {
    reply.error = "cannot send to " + path + ": " + errno_text(send_errno);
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
      reply.error = sent ? "the hub at " + path + " closed the connection without answering"
                         : "cannot send to " + path + ": " + errno_text(send_errno);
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
