// The local CabinLink: control and status on this machine, for the technician, tests and
// monitoring scripts, beside the DDS link to the cabin hub (docs/seat-agent.md "Control socket",
// "Status file").
//   - a Unix domain socket (SOCK_STREAM): one JSON request per line (agent_request.hpp), one
//     JSON response per line (agent_json.hpp), up to 16 clients at a time, each dropped after
//     5 s without progress (a silent client, half a line, answers not read), so none delays
//     another; each request is checked against the caller's credentials (SO_PEERCRED, the
//     permission policy) and its deadline before it runs, and logged with both;
//   - a status file rewritten atomically (temporary file + rename) every status period, so
//     `cat /tmp/seat-agent-12C.status.json` never shows half a file.
//
//   seat_agent::LocalCabinLink local(io, "/run/seat-agent/12C.sock", "/tmp/x.status.json", log,
//                                    common::PermissionPolicy(::geteuid()));
//   local.start(runtime);     // throws std::runtime_error if the socket cannot be bound
//   local.publish(status, recording);
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <functional>
#include <list>
#include <memory>
#include <optional>
#include <string>

#include "cabin_link/agent_cabin_link.hpp"
#include "common/local_control.hpp"

namespace seat_agent {

class LocalCabinLink final : public CabinLink {
 public:
  using Log =
      std::function<void(EventLevel, std::string, std::vector<std::pair<std::string, FieldValue>>)>;
  LocalCabinLink(boost::asio::io_context& io, std::string socket_path, std::string status_file,
                 Log log, common::PermissionPolicy policy);
  ~LocalCabinLink() override;

  std::string_view name() const override { return "local"; }
  void start(AgentPort& agent) override;
  void publish(const AgentStatus& status, const RecordingInfo& recording) override;
  void stop() override;

  // One request line -> one response line (without the newline): read and screened
  // (agent_request.hpp), then run by the agent. Public for tests.
  std::string handle_line(const std::string& line,
                          const std::optional<common::PeerCredentials>& peer);

 private:
  class Session;
  void accept();

  boost::asio::io_context& io_;
  std::string socket_path_;
  std::string status_file_;
  Log log_;
  common::PermissionPolicy policy_;
  AgentPort* agent_ = nullptr;
  std::unique_ptr<boost::asio::local::stream_protocol::acceptor> acceptor_;
  std::list<std::weak_ptr<Session>> sessions_;
  bool bound_ = false;
  bool status_error_logged_ = false;
};

}  // namespace seat_agent
