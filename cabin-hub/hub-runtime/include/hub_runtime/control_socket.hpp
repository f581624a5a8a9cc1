// The hub's control socket: a Unix domain stream socket on the hub's host, one JSON object per
// line each way (JSON Lines), one answer line per request line, in order. cabin-ctl is the
// client. Local only: nothing crosses the cabin network, and file permissions (0660, the hub's
// group) decide who may talk to it. Protocol: docs/cabin-hub.md.
//
//   cabin_hub::ControlServer server("/tmp/cabin-hub-0.sock",
//       [](const std::string& line) { return answer(line); });   // throws if in use
//   cabin_hub::ControlReply r =
//       cabin_hub::control_request("/tmp/cabin-hub-0.sock", R"({"cmd":"status"})", 5000);
//   if (r.status == cabin_hub::ControlStatus::kNotRunning) ...
//
// The server runs the handler on its own thread, one connection at a time (requests are short);
// a client that sends nothing for 5 s is dropped. At start it refuses a path where another hub
// answers, and removes a stale socket file (a hub that was killed).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

namespace cabin_hub {

std::string default_control_socket(int domain_id);  // "/tmp/cabin-hub-<domain>.sock"

class ControlServer {
 public:
  using Handler = std::function<std::string(const std::string& line)>;
  ControlServer(std::string path, Handler handler);  // throws std::runtime_error
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  const std::string& path() const { return path_; }

 private:
  void run();
  void serve(int fd);
  std::string path_;
  Handler handler_;
  int listen_fd_ = -1;
  int wake_[2] = {-1, -1};  // self-pipe: the destructor wakes the thread
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

enum class ControlStatus : std::uint8_t {
  kOk,          // line holds the answer
  kNotRunning,  // no socket at the path, or nobody accepts on it
  kTimeout,     // connected, but no answer in time
  kFailed,      // anything else (error says what)
};

struct ControlReply {
  ControlStatus status = ControlStatus::kFailed;
  std::string line{};   // the answer, without the newline
  std::string error{};  // why not, when not kOk
};

ControlReply control_request(const std::string& path, const std::string& line, int timeout_ms);

}  // namespace cabin_hub
