// The hub's control socket: a Unix domain stream socket on the hub's host, one JSON object per
// line each way (JSON Lines), one answer line per request line, in order. cabin-ctl is the
// client. Local only: nothing crosses the cabin network; file permissions (0660, the hub's
// group, in a 0750 directory) decide who may connect, and the handler, given the caller's
// credentials from the kernel, what they may do. Protocol: docs/cabin-hub.md.
//
//   cabin_hub::ControlServer server("/run/cabin-hub/cabin-hub-0.sock",
//       [](const std::string& line, const std::optional<common::PeerCredentials>& peer) {
//         return answer(line, peer); });                           // throws if in use
//   cabin_hub::ControlReply r =
//       cabin_hub::control_request("/tmp/cabin-hub-0.sock", R"({"cmd":"status"})", 5000);
//   if (r.status == cabin_hub::ControlStatus::kNotRunning) ...
//
// The server's one thread multiplexes up to kMaxControlClients connections with poll, so a client
// that sends nothing, half a line, or does not read its answers delays nobody else; one that
// makes no progress for 5 s is dropped, and one beyond the limit gets a refusal line. The handler
// runs on that thread, one request at a time: it must be quick or bounded (the hub's waits for
// its loop at most 5 s). At start the server refuses a path where another hub answers, and
// removes a stale socket file (a hub that was killed).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/local_control.hpp"

namespace cabin_hub {

// The directory of the default socket: made at start if missing (0750), refused if looser.
inline constexpr const char* kDefaultControlDirectory = "/run/cabin-hub";
std::string default_control_socket(int domain_id);  // "/run/cabin-hub/cabin-hub-<domain>.sock"

inline constexpr std::size_t kMaxControlClients = 16;  // connections served at once
inline constexpr int kControlIdleMs = 5000;            // no progress this long: dropped

class ControlServer {
 public:
  using Handler = std::function<std::string(const std::string& line,
                                            const std::optional<common::PeerCredentials>& peer)>;
  ControlServer(std::string path, Handler handler);  // throws std::runtime_error
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;
  const std::string& path() const { return path_; }

 private:
  struct Client;
  void run();
  void accept_client(std::vector<Client>& clients);
  bool serve(Client& client, short revents);  // false: close it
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
