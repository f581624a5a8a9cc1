// A small HTTPS client for the panel's process tests: Boost.Beast over OpenSSL, verifying the
// panel's certificate against the test's own throwaway one, every read bounded by a socket
// timeout. One request per connection, or one live stream (server-sent events) read event by
// event.
//
//   panel_test::Https https(port, cert_file);
//   panel_test::Reply r = https.request("POST", "/login", R"({"user":"fa2",...})");
//   panel_test::EventStream events(port, cert_file, cookie);
//   std::optional<panel_test::Event> e = events.next(std::chrono::seconds(5));
#pragma once

#include <openssl/ssl.h>
#include <poll.h>
#include <sys/socket.h>

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast.hpp>
#include <boost/beast/ssl.hpp>
#include <chrono>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>

namespace panel_test {

namespace beast = boost::beast;
namespace http = beast::http;
namespace asio = boost::asio;
namespace ssl = asio::ssl;
using tcp = asio::ip::tcp;

struct Reply {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
  nlohmann::json json() const { return nlohmann::json::parse(body, nullptr, false); }
};

// A TLS connection to 127.0.0.1:port whose certificate must chain to cert_file.
class Connection {
 public:
  // receive_buffer_bytes > 0: the socket's receive buffer, set before connecting (a slow client).
  Connection(std::uint16_t port, const std::string& cert_file, int receive_buffer_bytes = 0)
      : tls_(ssl::context::tls_client) {
    tls_.load_verify_file(cert_file);
    tls_.set_verify_mode(ssl::verify_peer);
    stream_ = std::make_unique<beast::ssl_stream<beast::tcp_stream>>(ioc_, tls_);
    if (receive_buffer_bytes > 0) {
      auto& socket = beast::get_lowest_layer(*stream_).socket();
      socket.open(tcp::v4());
      socket.set_option(asio::socket_base::receive_buffer_size(receive_buffer_bytes));
    }
    beast::get_lowest_layer(*stream_).connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    set_timeout(std::chrono::seconds(10));
    stream_->handshake(ssl::stream_base::client);
  }
  void set_timeout(std::chrono::milliseconds limit) {
    timeval tv{};
    tv.tv_sec = static_cast<long>(limit.count() / 1000);
    tv.tv_usec = static_cast<long>((limit.count() % 1000) * 1000);
    const int fd = beast::get_lowest_layer(*stream_).socket().native_handle();
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  }
  beast::ssl_stream<beast::tcp_stream>& stream() { return *stream_; }

 private:
  asio::io_context ioc_;
  ssl::context tls_;
  std::unique_ptr<beast::ssl_stream<beast::tcp_stream>> stream_;
};

inline http::request<http::string_body> make_request(
    const std::string& method, const std::string& target, const std::string& body,
    const std::map<std::string, std::string>& headers) {
  http::request<http::string_body> req{http::string_to_verb(method), target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (method == "POST") req.set(http::field::content_type, "application/json");
  for (const auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  return req;
}

class Https {
 public:
  Https(std::uint16_t port, std::string cert_file) : port_(port), cert_(std::move(cert_file)) {}

  // headers: extra ones ("Cookie", "X-CSRF-Token", "Origin"); a header given as "" is left out.
  Reply request(const std::string& method, const std::string& target, const std::string& body = "",
                std::map<std::string, std::string> headers = {}) {
    Connection c(port_, cert_);
    std::erase_if(headers, [](const auto& h) { return h.second.empty(); });
    http::write(c.stream(), make_request(method, target, body, headers));
    beast::flat_buffer buffer;
    http::response_parser<http::string_body> parser;
    parser.body_limit(8 * 1024 * 1024);
    http::read(c.stream(), buffer, parser);
    const auto& res = parser.get();
    Reply r;
    r.status = static_cast<int>(res.result_int());
    r.body = res.body();
    for (const auto& h : res) r.headers[std::string(h.name_string())] = std::string(h.value());
    return r;
  }

 private:
  std::uint16_t port_;
  std::string cert_;
};

struct Event {
  std::string name;
  nlohmann::json data;
};

// GET /api/events with the session's cookie; next() returns the next named event.
class EventStream {
 public:
  EventStream(std::uint16_t port, const std::string& cert_file, const std::string& cookie,
              int receive_buffer_bytes = 0)
      : c_(port, cert_file, receive_buffer_bytes) {
    http::write(c_.stream(), make_request("GET", "/api/events", "", {{"Cookie", cookie}}));
  }
  // The stream's status line and headers, once read.
  const std::string& head() {
    while (head_.empty() && fill(std::chrono::seconds(5))) {
    }
    return head_;
  }
  const std::string& last_error() const { return last_error_; }
  std::optional<Event> next(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (int reads = 0; reads < 10'000; ++reads) {
      head();
      if (const std::size_t end = pending_.find("\n\n"); end != std::string::npos) {
        const std::string block = pending_.substr(0, end);
        pending_.erase(0, end + 2);
        Event e;
        std::string data;
        std::size_t pos = 0;
        while (pos < block.size()) {
          const std::size_t nl = std::min(block.find('\n', pos), block.size());
          const std::string line = block.substr(pos, nl - pos);
          pos = nl + 1;
          if (line.rfind("event: ", 0) == 0) e.name = line.substr(7);
          if (line.rfind("data: ", 0) == 0) data += line.substr(6);
        }
        if (e.name.empty()) continue;  // a keep-alive comment
        e.data = nlohmann::json::parse(data, nullptr, false);
        return e;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !fill(left)) return std::nullopt;
    }
    return std::nullopt;
  }

 private:
  // Asio's synchronous reads wait again after a socket timeout (EAGAIN), so the wait for data is
  // a poll of its own, unless TLS holds decrypted bytes already.
  bool fill(std::chrono::milliseconds limit) {
    if (SSL_pending(c_.stream().native_handle()) == 0) {
      pollfd p{beast::get_lowest_layer(c_.stream()).socket().native_handle(), POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(std::max<std::int64_t>(limit.count(), 1))) <= 0) {
        last_error_ = "no data in time";
        return false;
      }
    }
    char buf[16 * 1024];
    beast::error_code ec;
    const std::size_t n = c_.stream().read_some(asio::buffer(buf), ec);
    if (ec || n == 0) {
      last_error_ = ec.message();
      return false;
    }
    pending_.append(buf, n);
    if (head_.empty()) {
      const std::size_t end = pending_.find("\r\n\r\n");
      if (end == std::string::npos) return true;
      head_ = pending_.substr(0, end);
      pending_.erase(0, end + 4);
    }
    return true;
  }
  Connection c_;
  std::string last_error_;
  std::string head_;
  std::string pending_;
};

}  // namespace panel_test
