// An HTTPS client for JSON services, on Boost.Beast and OpenSSL: TLS 1.3, its own certificate
// presented (mutual TLS), the server's verified against a CA and its name. One connection per
// request, every step bounded by `timeout`: a request either gets a whole response or an error,
// and a dropped link at any byte is kUnreachable, never a hang.
//
//   fleet::HttpsClient client({.host = "127.0.0.1", .port = 8443, .server_name = "fleet.ground",
//                              .tls = {"aircraft.pem", "aircraft.key", "ground-ca.pem"}});
//   auto response = client.request("POST", "/v1/batches", body);
//   if (!response.ok()) retry_later(response.error().message);
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "fleet/https_types.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct HttpsClientOptions {
  std::string host = "127.0.0.1";  // an address or a name to resolve
  std::uint16_t port = 0;
  std::string server_name{};  // the name the server's certificate must carry (CN or DNS SAN)
  TlsFiles tls{};             // certificate_path may be empty: no client certificate
  std::chrono::milliseconds timeout{10000};  // per step: connect, handshake, write, read
};

class HttpsClient {
 public:
  explicit HttpsClient(HttpsClientOptions options) : options_(std::move(options)) {}

  // A response of any status; an error when no whole response came: kUnreachable (refused,
  // reset, timed out, cut), kRefused (the TLS handshake failed: a certificate not accepted),
  // kInvalidArgument (the TLS files do not load).
  Result<HttpsResponse> request(std::string_view method, std::string_view target,
                                std::string_view body = {});

  const HttpsClientOptions& options() const { return options_; }

 private:
  HttpsClientOptions options_;
};

}  // namespace fleet
