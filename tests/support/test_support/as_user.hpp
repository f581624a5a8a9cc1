// Clients of the local control sockets for the tests: a raw connection that stalls, and one
// request on a local control socket from a child process that has dropped to another user
// (the tests run as root, whom every socket lets do everything): fork, setgroups + setresgid +
// setresuid, connect, send the line, read one answer line, hand it back through a pipe. The
// child does only system calls after the fork (safe in a threaded test), and is waited for by
// its PID within timeout.
//
//   const std::string answer = test_support::request_as(
//       {65534, 65534, {}}, socket_path, R"({"cmd":"lockout","on":true,"reason":"crew"})");
#pragma once

#include <grp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

namespace test_support {

struct TestUser {
  uid_t uid = 65534;  // nobody
  gid_t gid = 65534;  // nogroup
  std::vector<gid_t> groups{};
};

// A client connected to the Unix socket at path, doing nothing yet (a stalled client); -1 if none.
inline int connect_unix(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  path.copy(address.sun_path, sizeof address.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// The answer line (without its newline), or "" if none came within timeout_ms; "(setuid
// failed)" and the like if the child could not become user.
inline std::string request_as(const TestUser& user, const std::string& socket_path,
                              const std::string& line, int timeout_ms = 5000) {
  int out[2];
  if (::pipe(out) != 0) return "(pipe failed)";
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, socket_path.c_str(), sizeof address.sun_path - 1);
  const std::string request = line + "\n";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(out[0]);
    const auto say = [&](const char* text) {
      (void)!::write(out[1], text, std::strlen(text));
      ::_exit(1);
    };
    if (::setgroups(user.groups.size(), user.groups.data()) != 0) say("(setgroups failed)");
    if (::setresgid(user.gid, user.gid, user.gid) != 0) say("(setresgid failed)");
    if (::setresuid(user.uid, user.uid, user.uid) != 0) say("(setresuid failed)");
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
      say("(connect failed)");
    }
    if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
        static_cast<ssize_t>(request.size())) {
      say("(send failed)");
    }
    char buffer[4096];
    for (int i = 0; i < 64; ++i) {  // bounded: the parent's timeout kills us anyway
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      (void)!::write(out[1], buffer, static_cast<std::size_t>(n));
      if (std::memchr(buffer, '\n', static_cast<std::size_t>(n)) != nullptr) break;
    }
    ::_exit(0);
  }
  ::close(out[1]);
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (pid > 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) break;
    pollfd pfd{out[0], POLLIN, 0};
    if (::poll(&pfd, 1, static_cast<int>(left)) <= 0) break;
    char buffer[4096];
    const ssize_t n = ::read(out[0], buffer, sizeof buffer);
    if (n <= 0) break;
    answer.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(out[0]);
  if (pid > 0) {
    ::kill(pid, SIGKILL);  // gone already, or past its time
    ::waitpid(pid, nullptr, 0);
  }
  if (const auto eol = answer.find('\n'); eol != std::string::npos) answer.resize(eol);
  return answer;
}

}  // namespace test_support
