// A seat-agent's control socket as the tests talk to it: one JSON request line, one JSON
// response line (docs/seat-agent.md). Returns an empty object when no agent answers, so a test
// can poll for an agent that is still starting.
#pragma once

#include <sys/socket.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace agent_test {

inline nlohmann::json ask(const std::string& socket_path, const nlohmann::json& request) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", socket_path.c_str());
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return nlohmann::json::object();
  }
  timeval timeout{2, 0};  // bounded: a hung agent fails the test instead of hanging it
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  const std::string line = request.dump() + "\n";
  (void)!::send(fd, line.data(), line.size(), MSG_NOSIGNAL);
  std::string reply;
  char buffer[8192];
  while (reply.find('\n') == std::string::npos) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    reply.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (reply.find('\n') == std::string::npos) return nlohmann::json::object();
  return nlohmann::json::parse(reply.substr(0, reply.find('\n')), nullptr, false);
}

// The "status" object of a status request; empty when no agent answers.
inline nlohmann::json status_of(const std::string& socket_path) {
  const nlohmann::json reply = ask(socket_path, {{"cmd", "status"}});
  return reply.is_object() && reply.contains("status") ? reply["status"] : nlohmann::json::object();
}

}  // namespace agent_test
