#include "fleet/https_server.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <exception>
#include <future>
#include <optional>
#include <thread>
#include <vector>

#include "tls_context.hpp"

namespace fleet {

namespace {

namespace net = boost::asio;
namespace ssl = net::ssl;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

struct Shared {
  HttpsServerOptions options;
  HttpsHandler handler;
  ssl::context tls{ssl::context::tls_server};

  void log(const std::string& line) const {
    if (options.log) options.log(line);
  }
};

// One client connection: handshake, then requests until the client closes or idles out.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const Shared& shared)
      : stream_(std::move(socket), const_cast<ssl::context&>(shared.tls)), shared_(shared) {
    beast::error_code ec;
    const auto peer = beast::get_lowest_layer(stream_).socket().remote_endpoint(ec);
    if (!ec) peer_address_ = peer.address().to_string() + ":" + std::to_string(peer.port());
  }

  void run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->handshake(); });
  }

 private:
  void handshake() {
    beast::get_lowest_layer(stream_).expires_after(shared_.options.idle_timeout);
    stream_.async_handshake(
        ssl::stream_base::server,
        [self = shared_from_this()](beast::error_code ec) { self->on_handshake(ec); });
  }

  void on_handshake(beast::error_code ec) {
    if (ec) {
      shared_.log("refused " + peer_address_ + ": TLS handshake: " + ec.message());
      return;
    }
    peer_name_ = tls::peer_common_name(stream_.native_handle());
    read();
  }

  void read() {
    parser_.emplace();
    parser_->body_limit(shared_.options.max_body_bytes);
    beast::get_lowest_layer(stream_).expires_after(shared_.options.idle_timeout);
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream) return shutdown();
    if (ec) {
      // A client gone between requests is normal; one gone mid-request is worth a line.
      if (ec != net::error::eof && ec != ssl::error::stream_truncated) {
        shared_.log("dropped " + peer_address_ + ": " + ec.message());
      } else if (buffer_.size() > 0 || parser_->got_some()) {
        shared_.log("dropped " + peer_address_ + ": the link ended inside a request");
      }
      return;
    }
    auto request = parser_->release();
    HttpsRequest in{.method = std::string(request.method_string()),
                    .target = std::string(request.target()),
                    .body = std::move(request.body()),
                    .peer_common_name = peer_name_,
                    .peer_address = peer_address_};
    HttpsResponse out;
    try {
      out = shared_.handler(in);
    } catch (const std::exception& e) {
      shared_.log("handler failed on " + in.method + " " + in.target + ": " + e.what());
      out = HttpsResponse{.status = 500, .body = R"({"error":"internal"})"};
    }
    response_ = {};
    response_.version(11);
    response_.result(static_cast<unsigned>(out.status));
    response_.set(http::field::content_type, out.content_type);
    response_.body() = std::move(out.body);
    response_.keep_alive(request.keep_alive());
    response_.prepare_payload();
    beast::get_lowest_layer(stream_).expires_after(shared_.options.idle_timeout);
    http::async_write(stream_, response_,
                      [self = shared_from_this()](beast::error_code write_ec, std::size_t) {
                        if (write_ec) return;  // the client is gone; it will resend
                        if (self->response_.keep_alive()) return self->read();
                        self->shutdown();
                      });
  }

  void shutdown() {
    beast::get_lowest_layer(stream_).expires_after(std::chrono::seconds(2));
    stream_.async_shutdown([self = shared_from_this()](beast::error_code) {});
  }

  beast::ssl_stream<beast::tcp_stream> stream_;
  const Shared& shared_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  http::response<http::string_body> response_;
  std::string peer_name_;
  std::string peer_address_ = "?";
};

class Server final : public HttpsServer {
 public:
  Server(HttpsServerOptions options, HttpsHandler handler) : acceptor_(net::make_strand(io_)) {
    shared_.options = std::move(options);
    shared_.handler = std::move(handler);
  }
  ~Server() override { stop(); }

  Status open() {
    if (auto s = tls::configure(shared_.tls, shared_.options.tls); !s.ok()) return s;
    shared_.tls.set_verify_mode(shared_.options.verify_client
                                    ? ssl::verify_peer | ssl::verify_fail_if_no_peer_cert
                                    : ssl::verify_none);
    beast::error_code ec;
    const auto address = net::ip::make_address(shared_.options.bind_address, ec);
    if (ec) {
      return Error{ErrorCode::kInvalidArgument,
                   "bind address '" + shared_.options.bind_address + "': " + ec.message()};
    }
    const tcp::endpoint endpoint(address, shared_.options.port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      return Error{ErrorCode::kUnreachable, "listen on " + shared_.options.bind_address + ":" +
                                                std::to_string(shared_.options.port) + ": " +
                                                ec.message()};
    }
    port_ = acceptor_.local_endpoint().port();
    accept();
    const int threads = std::max(1, shared_.options.threads);
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { io_.run(); });
    return {};
  }

  std::uint16_t port() const override { return port_; }

  bool answers_within(std::chrono::milliseconds limit) override {
    if (stopped_) return false;
    auto turned = std::make_shared<std::promise<void>>();
    std::future<void> done = turned->get_future();
    net::post(io_, [turned] { turned->set_value(); });
    return done.wait_for(limit) == std::future_status::ready;
  }

  void stop() override {
    if (stopped_) return;
    stopped_ = true;
    io_.stop();
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

 private:
  void accept() {
    acceptor_.async_accept(net::make_strand(io_), [this](beast::error_code ec, tcp::socket s) {
      if (!ec) {
        beast::error_code ignored;  // small writes in a row (handshake, reply): no Nagle delay
        s.set_option(tcp::no_delay(true), ignored);
        std::make_shared<Session>(std::move(s), shared_)->run();
      }
      if (acceptor_.is_open()) accept();
    });
  }

  Shared shared_;  // outlives io_, whose destruction ends the sessions that use it
  net::io_context io_;
  tcp::acceptor acceptor_;
  std::vector<std::thread> threads_;
  std::uint16_t port_ = 0;
  bool stopped_ = false;
};

}  // namespace

Result<std::unique_ptr<HttpsServer>> HttpsServer::start(const HttpsServerOptions& options,
                                                        HttpsHandler handler) {
  auto server = std::make_unique<Server>(options, std::move(handler));
  if (auto s = server->open(); !s.ok()) return s.error();
  return std::unique_ptr<HttpsServer>(std::move(server));
}

}  // namespace fleet
