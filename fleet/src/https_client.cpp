#include "fleet/https_client.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <optional>

#include "tls_context.hpp"

namespace fleet {

namespace {

namespace net = boost::asio;
namespace ssl = net::ssl;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = net::ip::tcp;

// The steps of one request as a chain of callbacks on a private io_context: run() returns when
// the chain ends, with the response or the first step that failed.
class Exchange {
 public:
  Exchange(const HttpsClientOptions& options, ssl::context& tls,
           http::request<http::string_body> req)
      : options_(options), resolver_(io_), stream_(io_, tls), request_(std::move(req)) {}

  Result<HttpsResponse> run() {
    const std::string& name = options_.server_name.empty() ? options_.host : options_.server_name;
    SSL* ssl = stream_.native_handle();
    // The server's certificate must carry this name; SNI tells a shared front end which one.
    if (SSL_set1_host(ssl, name.c_str()) != 1 ||
        SSL_set_tlsext_host_name(ssl, const_cast<char*>(name.c_str())) != 1) {
      return Error{ErrorCode::kInvalidArgument, where() + ": server name '" + name + "'"};
    }
    stream_.set_verify_mode(ssl::verify_peer);
    resolver_.async_resolve(options_.host, std::to_string(options_.port),
                            [this](beast::error_code ec, tcp::resolver::results_type results) {
                              if (ec) return fail("resolve", ec);
                              lowest().expires_after(options_.timeout);
                              lowest().async_connect(
                                  results, [this](beast::error_code e, const tcp::endpoint&) {
                                    if (e) return fail("connect", e);
                                    handshake();
                                  });
                            });
    io_.run();
    if (error_) return *error_;
    return HttpsResponse{.status = static_cast<int>(response_.result_int()),
                         .content_type = std::string(response_[http::field::content_type]),
                         .body = std::move(response_.body())};
  }

 private:
  beast::tcp_stream& lowest() { return beast::get_lowest_layer(stream_); }

  std::string where() const {
    return "https://" + options_.host + ":" + std::to_string(options_.port) +
           std::string(request_.target());
  }

  void handshake() {
    // The handshake's last flight and the request are small writes in a row: without this,
    // Nagle holds the second until the first is acknowledged.
    beast::error_code ignored;
    lowest().socket().set_option(tcp::no_delay(true), ignored);
    lowest().expires_after(options_.timeout);
    stream_.async_handshake(ssl::stream_base::client, [this](beast::error_code ec) {
      if (ec) return fail("TLS handshake", ec);
      lowest().expires_after(options_.timeout);
      http::async_write(stream_, request_, [this](beast::error_code e, std::size_t) {
        if (e) return fail("send", e);
        lowest().expires_after(options_.timeout);
        http::async_read(stream_, buffer_, response_, [this](beast::error_code r, std::size_t) {
          if (r) return fail("receive", r);
          lowest().close();  // one request per connection: nothing else will come
        });
      });
    });
  }

  void fail(const char* step, beast::error_code ec) {
    // An error from OpenSSL itself is a certificate or protocol refusal (ours of the server's
    // certificate, or the server's alert about ours, which TLS 1.3 delivers after the client's
    // handshake): sending again will not help. The rest is the link.
    const bool refused = ec.category() == net::error::get_ssl_category();
    std::string detail = ec.message();
    if (refused && SSL_get_verify_result(stream_.native_handle()) != X509_V_OK) {
      detail += " (" +
                std::string(
                    X509_verify_cert_error_string(SSL_get_verify_result(stream_.native_handle()))) +
                ")";
    }
    error_ = Error{refused ? ErrorCode::kRefused : ErrorCode::kUnreachable,
                   where() + ": " + step + ": " + detail};
    lowest().close();
  }

  const HttpsClientOptions& options_;
  net::io_context io_;
  tcp::resolver resolver_;
  beast::ssl_stream<beast::tcp_stream> stream_;
  http::request<http::string_body> request_;
  beast::flat_buffer buffer_;
  http::response<http::string_body> response_;
  std::optional<Error> error_;
};

}  // namespace

Result<HttpsResponse> HttpsClient::request(std::string_view method, std::string_view target,
                                           std::string_view body) {
  ssl::context tls(ssl::context::tls_client);
  if (auto s = tls::configure(tls, options_.tls); !s.ok()) return s.error();
  http::request<http::string_body> req{
      http::string_to_verb(boost::beast::string_view(method.data(), method.size())),
      boost::beast::string_view(target.data(), target.size()), 11};
  req.set(http::field::host, options_.server_name.empty() ? options_.host : options_.server_name);
  req.set(http::field::content_type, "application/json");
  req.keep_alive(false);
  req.body() = std::string(body);
  req.prepare_payload();
  Exchange exchange(options_, tls, std::move(req));
  return exchange.run();
}

}  // namespace fleet
