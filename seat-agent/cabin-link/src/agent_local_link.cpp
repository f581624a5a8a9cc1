#include "cabin_link/agent_local_link.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <boost/asio/read_until.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "cabin_link/agent_json.hpp"
#include "cabin_link/agent_request.hpp"
#include "common/files.hpp"

namespace seat_agent {
namespace asio = boost::asio;
using stream = asio::local::stream_protocol;

namespace {
// A request line longer than this is not one of ours.
constexpr std::size_t kMaxRequestBytes = 64 * 1024;
// Clients served at once (a technician, a test, a monitoring script).
constexpr std::size_t kMaxSessions = 16;
// A client that makes no progress this long (sends nothing, half a line, does not read its
// answer) is dropped: it holds one of the places above, nothing else.
constexpr auto kClientIdle = std::chrono::milliseconds(5000);

// True if something accepts connections on path (another agent for the same seat).
bool someone_listens(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
  const bool listening =
      ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0;
  ::close(fd);
  return listening;
}
}  // namespace

class LocalCabinLink::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(stream::socket socket, LocalCabinLink& owner)
      : socket_(std::move(socket)),
        owner_(owner),
        buffer_(kMaxRequestBytes),
        idle_(socket_.get_executor()),
        peer_(common::peer_credentials(socket_.native_handle())) {}

  void start() {
    watch_idle();
    read();
  }
  void close() {
    boost::system::error_code ignored;
    idle_.cancel();
    socket_.close(ignored);
  }

 private:
  // Re-armed on every read or write that completes; when it fires, the client made no progress.
  void watch_idle() {
    idle_.expires_after(kClientIdle);
    idle_.async_wait([weak = weak_from_this()](const boost::system::error_code& ec) {
      if (ec) return;  // re-armed or closed
      if (auto self = weak.lock()) {
        boost::system::error_code ignored;
        self->socket_.close(ignored);
      }
    });
  }

  void read() {
    asio::async_read_until(
        socket_, buffer_, '\n',
        [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
          if (!ec) self->watch_idle();
          if (ec == asio::error::not_found) {
            self->reply(R"({"ok":false,"error":"request line too long"})", true);
            return;
          }
          if (ec) return;  // client gone (or we closed it)
          std::string line(
              asio::buffers_begin(self->buffer_.data()),
              asio::buffers_begin(self->buffer_.data()) + static_cast<std::ptrdiff_t>(n));
          self->buffer_.consume(n);
          while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
          if (line.empty()) {
            self->read();
            return;
          }
          self->reply(self->owner_.handle_line(line, self->peer_), false);
        });
  }

  void reply(std::string text, bool then_close) {
    out_ = std::move(text) + "\n";
    asio::async_write(
        socket_, asio::buffer(out_),
        [self = shared_from_this(), then_close](const boost::system::error_code& ec, std::size_t) {
          if (ec || then_close) {
            self->close();
            return;
          }
          self->watch_idle();
          self->read();
        });
  }

  stream::socket socket_;
  LocalCabinLink& owner_;
  asio::streambuf buffer_;
  std::string out_;
  asio::steady_timer idle_;
  std::optional<common::PeerCredentials> peer_;
};

LocalCabinLink::LocalCabinLink(asio::io_context& io, std::string socket_path,
                               std::string status_file, Log log, common::PermissionPolicy policy)
    : io_(io),
      socket_path_(std::move(socket_path)),
      status_file_(std::move(status_file)),
      log_(std::move(log)),
      policy_(std::move(policy)) {}

LocalCabinLink::~LocalCabinLink() { stop(); }

void LocalCabinLink::start(AgentPort& agent) {
  agent_ = &agent;
  struct stat info {};
  if (::lstat(socket_path_.c_str(), &info) == 0) {
    if (!S_ISSOCK(info.st_mode)) {
      throw std::runtime_error(socket_path_ + ": exists and is not a socket; not replacing it");
    }
    if (someone_listens(socket_path_)) {
      throw std::runtime_error(socket_path_ +
                               ": another process (a seat-agent for this seat?) listens there");
    }
    ::unlink(socket_path_.c_str());  // left behind by an agent that did not stop cleanly
  }
  acceptor_ = std::make_unique<stream::acceptor>(io_);
  boost::system::error_code ec;
  acceptor_->open(stream(), ec);
  if (!ec) acceptor_->bind(stream::endpoint(socket_path_), ec);
  if (!ec) acceptor_->listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error(socket_path_ + ": cannot listen for control: " + ec.message());
  }
  bound_ = true;
  accept();
}

void LocalCabinLink::accept() {
  acceptor_->async_accept([this](const boost::system::error_code& ec, stream::socket socket) {
    if (ec) return;  // closed by stop()
    sessions_.remove_if([](const std::weak_ptr<Session>& s) { return s.expired(); });
    if (sessions_.size() >= kMaxSessions) {
      static const std::string busy =
          "{\"ok\":false,\"error\":\"busy\",\"message\":\"too many control clients; try "
          "again\"}\n";
      boost::system::error_code ignored;
      asio::write(socket, asio::buffer(busy), ignored);
      socket.close(ignored);
    } else {
      auto session = std::make_shared<Session>(std::move(socket), *this);
      sessions_.push_back(session);
      session->start();
    }
    accept();
  });
}

std::string LocalCabinLink::handle_line(const std::string& line,
                                        const std::optional<common::PeerCredentials>& peer) {
  auto parsed = parse_request_line(line);
  if (const auto* answer = std::get_if<std::string>(&parsed)) return *answer;
  const RequestLine& request = std::get<RequestLine>(parsed);
  const AgentRequest& r = request.request;
  // Who asked, beside the label the client gave: what the log keeps of every request.
  std::vector<std::pair<std::string, FieldValue>> who;
  who.emplace_back("cmd", std::string(to_string(r.kind)));
  if (const auto actor = request.document.find("actor");
      actor != request.document.end() && actor->is_string()) {
    who.emplace_back("actor", actor->get<std::string>());
  }
  if (peer) {
    who.emplace_back("uid", static_cast<std::int64_t>(peer->uid));
    who.emplace_back("gid", static_cast<std::int64_t>(peer->gid));
    who.emplace_back("pid", static_cast<std::int64_t>(peer->pid));
  }
  if (auto refused = refusal(request, peer, policy_, common::wall_clock_ms())) {
    if (!refused->event.empty() && log_) {
      who.emplace_back("message", refused->message);
      log_(EventLevel::kWarn, refused->event, std::move(who));
    }
    return refused->answer;
  }
  const AgentReply reply = agent_ != nullptr
                               ? agent_->handle(r, "local")
                               : AgentReply{CommandResult::failure("agent not started"), {}, {}};
  if (r.kind != AgentRequest::Kind::kStatus && log_) {
    who.emplace_back("result", reply.result.ok ? std::string("ok") : reply.result.error);
    log_(reply.result.ok ? EventLevel::kInfo : EventLevel::kWarn, "control", std::move(who));
  }
  nlohmann::ordered_json out = reply_to_json(reply);
  if (const auto id = request.document.find("id"); id != request.document.end()) out["id"] = *id;
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void LocalCabinLink::publish(const AgentStatus& status, const RecordingInfo& recording) {
  if (status_file_.empty()) return;
  // Temporary file + rename: `cat` never shows half a file.
  const std::optional<std::string> error = common::write_file_atomically(
      status_file_, status_to_json(status, recording).dump(2) + "\n", common::Sync::kNo);
  if (error && !status_error_logged_ && log_) {
    log_(EventLevel::kWarn, "status_file", {{"message", *error}});
  }
  status_error_logged_ = error.has_value();
}

void LocalCabinLink::stop() {
  if (acceptor_) {
    boost::system::error_code ignored;
    acceptor_->close(ignored);
  }
  for (auto& weak : sessions_) {
    if (auto session = weak.lock()) session->close();
  }
  sessions_.clear();
  if (bound_) {
    ::unlink(socket_path_.c_str());
    bound_ = false;
  }
  agent_ = nullptr;
}

}  // namespace seat_agent
