// The hub's control socket with real sockets and the server's own thread: answers in order, many
// clients from several threads, a stale socket file, a path another server holds, a handler
// slower than the client's deadline, the caller's credentials, stalled clients that delay nobody,
// the connection limit. Label threaded: it also runs under ThreadSanitizer.
#include "hub_runtime/control_socket.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "test_support/as_user.hpp"

namespace {

using cabin_hub::control_request;
using cabin_hub::ControlServer;
using cabin_hub::ControlStatus;
using Peer = std::optional<common::PeerCredentials>;

using test_support::connect_unix;

std::string socket_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("hub-ctl-" + std::to_string(::getpid()) + "-" + name + ".sock"))
      .string();
}

TEST(ControlSocket, AnswersEachRequestLineWithTheHandlersLine) {
  const std::string path = socket_path("echo");
  ControlServer server(path, [](const std::string& line, const Peer&) { return "seen " + line; });
  const auto reply = control_request(path, R"({"cmd":"status"})", 5000);
  ASSERT_EQ(reply.status, ControlStatus::kOk) << reply.error;
  EXPECT_EQ(reply.line, R"(seen {"cmd":"status"})");
}

TEST(ControlSocket, ServesClientsFromSeveralThreadsEachTheirOwnAnswer) {
  const std::string path = socket_path("many");
  std::atomic<int> handled{0};
  ControlServer server(path, [&](const std::string& line, const Peer&) {
    ++handled;
    return "ok " + line;
  });
  constexpr int kThreads = 4;
  constexpr int kRequestsEach = 25;
  std::atomic<int> wrong{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < kThreads; ++t) {
    clients.emplace_back([&, t] {
      for (int i = 0; i < kRequestsEach; ++i) {
        const std::string line = std::to_string(t) + "-" + std::to_string(i);
        const auto reply = control_request(path, line, 5000);
        if (reply.status != ControlStatus::kOk || reply.line != "ok " + line) ++wrong;
      }
    });
  }
  for (auto& c : clients) c.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_EQ(handled.load(), kThreads * kRequestsEach);
}

TEST(ControlSocket, NobodyAtThePathIsNotRunningNotAnError) {
  const auto reply = control_request(socket_path("absent"), "{}", 1000);
  EXPECT_EQ(reply.status, ControlStatus::kNotRunning);
}

TEST(ControlSocket, AStaleSocketFileOfAKilledHubIsReplaced) {
  const std::string path = socket_path("stale");
  {  // a socket file nobody listens on, as a hub killed with SIGKILL leaves behind
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.copy(address.sun_path, sizeof address.sun_path - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
    ::close(fd);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  ControlServer server(path, [](const std::string&, const Peer&) { return "fresh"; });
  EXPECT_EQ(control_request(path, "{}", 5000).line, "fresh");
}

TEST(ControlSocket, APathAnotherServerAnswersOnIsRefused) {
  const std::string path = socket_path("taken");
  ControlServer first(path, [](const std::string&, const Peer&) { return "first"; });
  EXPECT_THROW(ControlServer(path, [](const std::string&, const Peer&) { return "second"; }),
               std::runtime_error);
  EXPECT_EQ(control_request(path, "{}", 5000).line, "first");
}

TEST(ControlSocket, AHandlerSlowerThanTheClientsDeadlineIsATimeout) {
  const std::string path = socket_path("slow");
  ControlServer server(path, [](const std::string&, const Peer&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    return "late";
  });
  const auto reply = control_request(path, "{}", 100);
  EXPECT_EQ(reply.status, ControlStatus::kTimeout);
  EXPECT_NE(reply.error.find("within 100 ms"), std::string::npos) << reply.error;
}

TEST(ControlSocket, TheHandlerIsToldWhoAsksAsTheKernelSawIt) {
  const std::string path = socket_path("peer");
  ControlServer server(path, [](const std::string&, const Peer& peer) {
    return peer ? "uid " + std::to_string(peer->uid) + " gid " + std::to_string(peer->gid)
                : std::string("unknown");
  });
  ASSERT_EQ(::chmod(path.c_str(), 0666), 0);  // let nobody connect
  EXPECT_EQ(control_request(path, "{}", 5000).line,
            "uid " + std::to_string(::getuid()) + " gid " + std::to_string(::getgid()));
  if (::geteuid() != 0) GTEST_SKIP() << "changing user needs root";
  EXPECT_EQ(test_support::request_as({65534, 65534, {}}, path, "{}"), "uid 65534 gid 65534");
}

TEST(ControlSocket, StalledClientsDelayNobodyElse) {
  const std::string path = socket_path("stalled");
  ControlServer server(path, [](const std::string& line, const Peer&) { return "ok " + line; });
  const int silent = connect_unix(path);  // connects and sends nothing
  const int half = connect_unix(path);    // sends half a line
  ASSERT_GE(silent, 0);
  ASSERT_GE(half, 0);
  ASSERT_EQ(::send(half, "{\"cmd\":", 7, MSG_NOSIGNAL), 7);
  const int deaf = connect_unix(path);  // sends requests and never reads the answers
  ASSERT_GE(deaf, 0);
  std::string requests;
  for (int i = 0; i < 2000; ++i) requests += R"({"pad":")" + std::string(200, 'x') + "\"}\n";
  (void)!::send(deaf, requests.data(), requests.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  // Well within the server's 5 s idle limit: the old one-at-a-time server would still be
  // waiting on the first of them.
  const auto reply = control_request(path, "{}", 2000);
  EXPECT_EQ(reply.status, ControlStatus::kOk) << reply.error;
  EXPECT_EQ(reply.line, "ok {}");
  ::close(silent);
  ::close(half);
  ::close(deaf);
}

TEST(ControlSocket, BeyondTheConnectionLimitAClientIsRefusedWithALine) {
  const std::string path = socket_path("limit");
  ControlServer server(path, [](const std::string& line, const Peer&) { return "ok " + line; });
  std::vector<int> held;
  for (std::size_t i = 0; i < cabin_hub::kMaxControlClients; ++i)
    held.push_back(connect_unix(path));
  // Each held connection counts once the server has accepted it; a request on each makes sure.
  for (const int fd : held) {
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::send(fd, "{}\n", 3, MSG_NOSIGNAL), 3);
    char buffer[64];
    ASSERT_GT(::recv(fd, buffer, sizeof buffer, 0), 0);
  }
  const auto refused = control_request(path, "{}", 5000);
  ASSERT_EQ(refused.status, ControlStatus::kOk) << refused.error;
  EXPECT_NE(refused.line.find(R"("error":"busy")"), std::string::npos) << refused.line;
  ::close(held.back());
  held.pop_back();
  bool served = false;  // the freed place is taken once the server has seen the close
  for (int i = 0; i < 50 && !served; ++i) {
    served = control_request(path, "{}", 2000).line == "ok {}";
    if (!served) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(served);
  for (const int fd : held) ::close(fd);
}

TEST(ControlSocket, AClientThatSendsNothingIsDroppedAfterTheIdleLimit) {
  const std::string path = socket_path("idle");
  ControlServer server(path, [](const std::string&, const Peer&) { return "x"; });
  const int fd = connect_unix(path);
  ASSERT_GE(fd, 0);
  pollfd pfd{fd, POLLIN, 0};
  ASSERT_EQ(::poll(&pfd, 1, cabin_hub::kControlIdleMs + 3000), 1);  // the server hung up
  char byte = 0;
  EXPECT_EQ(::recv(fd, &byte, 1, 0), 0);
  ::close(fd);
}

}  // namespace
