// What the HTTPS server and client adapters share: the TLS files of one side (its certificate,
// its key, the CA it trusts for the other side) and a request and response as values. Generic:
// nothing here knows about batches (fleet/https_server.hpp, fleet/https_client.hpp).
#pragma once

#include <string>

namespace fleet {

struct TlsFiles {
  std::string certificate_path{};  // PEM: this side's certificate
  std::string private_key_path{};  // PEM: its key
  std::string peer_ca_path{};      // PEM: the CA the other side's certificate must chain to
};

struct HttpsRequest {
  std::string method{};  // "GET", "POST", ...
  std::string target{};  // "/v1/batches", with its query string
  std::string body{};
  // The subject CN of the client's verified certificate; empty without one (verify_client off).
  std::string peer_common_name{};
  std::string peer_address{};  // "127.0.0.1:40312", for logs
};

struct HttpsResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body{};
};

}  // namespace fleet
