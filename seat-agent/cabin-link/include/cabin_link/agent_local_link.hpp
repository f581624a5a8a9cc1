// The local CabinLink: control and status on this machine, for the technician, tests and
// monitoring scripts, beside the DDS link to the cabin hub (docs/seat-agent.md "Control socket",
// "Status file").
//   - a Unix domain socket (SOCK_STREAM): one JSON request per line, one JSON response per line
//     (agent_json.hpp), several clients at a time;
//   - a status file rewritten atomically (temporary file + rename) every status period, so
//     `cat /tmp/seat-agent-12C.status.json` never shows half a file.
//
//   seat_agent::LocalCabinLink local(io, "/tmp/seat-agent-12C.sock", "/tmp/x.status.json", log);
//   local.start(runtime);     // throws std::runtime_error if the socket cannot be bound
//   local.publish(status, recording);
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <functional>
#include <list>
#include <memory>
#include <string>

#include "cabin_link/agent_cabin_link.hpp"

namespace seat_agent {

class LocalCabinLink final : public CabinLink {
 public:
  using Log = std::function<void(EventLevel, std::string, std::string)>;  // level, event, text
  LocalCabinLink(boost::asio::io_context& io, std::string socket_path, std::string status_file,
                 Log log);
  ~LocalCabinLink() override;

  std::string_view name() const override { return "local"; }
  void start(AgentPort& agent) override;
  void publish(const AgentStatus& status, const RecordingInfo& recording) override;
  void stop() override;

  // One request line -> one response line (without the newline). Public for tests.
  std::string handle_line(const std::string& line);

 private:
  class Session;
  void accept();

  boost::asio::io_context& io_;
  std::string socket_path_;
  std::string status_file_;
  Log log_;
  AgentPort* agent_ = nullptr;
  std::unique_ptr<boost::asio::local::stream_protocol::acceptor> acceptor_;
  std::list<std::weak_ptr<Session>> sessions_;
  bool bound_ = false;
  bool status_error_logged_ = false;
};

}  // namespace seat_agent
