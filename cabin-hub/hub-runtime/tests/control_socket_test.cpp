// The hub's control socket with real sockets and the server's own thread: answers in order, many
// clients from several threads, a stale socket file, a path another server holds, a handler
// slower than the client's deadline. Label threaded: it also runs under ThreadSanitizer.
#include "hub_runtime/control_socket.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace {

using cabin_hub::control_request;
using cabin_hub::ControlServer;
using cabin_hub::ControlStatus;

std::string socket_path(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("hub-ctl-" + std::to_string(::getpid()) + "-" + name + ".sock"))
      .string();
}

TEST(ControlSocket, AnswersEachRequestLineWithTheHandlersLine) {
  const std::string path = socket_path("echo");
  ControlServer server(path, [](const std::string& line) { return "seen " + line; });
  const auto reply = control_request(path, R"({"cmd":"status"})", 5000);
  ASSERT_EQ(reply.status, ControlStatus::kOk) << reply.error;
  EXPECT_EQ(reply.line, R"(seen {"cmd":"status"})");
}

TEST(ControlSocket, ServesClientsFromSeveralThreadsEachTheirOwnAnswer) {
  const std::string path = socket_path("many");
  std::atomic<int> handled{0};
  ControlServer server(path, [&](const std::string& line) {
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
  ControlServer server(path, [](const std::string&) { return "fresh"; });
  EXPECT_EQ(control_request(path, "{}", 5000).line, "fresh");
}

TEST(ControlSocket, APathAnotherServerAnswersOnIsRefused) {
  const std::string path = socket_path("taken");
  ControlServer first(path, [](const std::string&) { return "first"; });
  EXPECT_THROW(ControlServer(path, [](const std::string&) { return "second"; }),
               std::runtime_error);
  EXPECT_EQ(control_request(path, "{}", 5000).line, "first");
}

TEST(ControlSocket, AHandlerSlowerThanTheClientsDeadlineIsATimeout) {
  const std::string path = socket_path("slow");
  ControlServer server(path, [](const std::string&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    return "late";
  });
  const auto reply = control_request(path, "{}", 100);
  EXPECT_EQ(reply.status, ControlStatus::kTimeout);
  EXPECT_NE(reply.error.find("within 100 ms"), std::string::npos) << reply.error;
}

}  // namespace
