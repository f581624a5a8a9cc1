// An HTTPS server for JSON services, on Boost.Beast and OpenSSL: TLS 1.3 only, the client's
// certificate verified against a CA (mutual TLS) and its subject CN handed to the handler with
// each request. Generic: the handler decides what a request means (the fleet's is
// fleet/ground_service.hpp).
//
//   auto server = fleet::HttpsServer::start(options, [](const fleet::HttpsRequest& r) {
//     return fleet::HttpsResponse{.status = 200, .body = "{}"};
//   });
//   if (!server.ok()) die(server.error().message);
//   (*server)->port();   // the bound port (options.port 0: one the system chose)
//
// Threads: `threads` run the connections; the handler is called on them, possibly at once, and
// may block (a database call): a connection waits for its own handler only. A client that sends
// nothing for idle_timeout, or a body past max_body_bytes, is disconnected. A failed handshake
// (no certificate, one from another CA) is logged and ends that connection only.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "fleet/https_types.hpp"
#include "fleet/result.hpp"

namespace fleet {

using HttpsHandler = std::function<HttpsResponse(const HttpsRequest&)>;

struct HttpsServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 0;  // 0: any free port
  TlsFiles tls{};
  // false: any client, with or without a certificate, is served (peer_common_name empty): only to
  // show what the verification stops. Never in service.
  bool verify_client = true;
  int threads = 4;
  std::size_t max_body_bytes = 64u << 20;
  std::chrono::milliseconds idle_timeout{30000};
  std::function<void(std::string_view)> log{};  // one line per event; empty: silent
};

class HttpsServer {
 public:
  // Loads the TLS files (kInvalidArgument naming the file), binds and starts the threads.
  static Result<std::unique_ptr<HttpsServer>> start(const HttpsServerOptions& options,
                                                    HttpsHandler handler);
  virtual ~HttpsServer() = default;
  virtual std::uint16_t port() const = 0;
  // Whether one of the threads takes new work within limit: false when every thread is stuck
  // (in a handler waiting on a database that does not answer, say). The watchdog's question.
  virtual bool answers_within(std::chrono::milliseconds limit) = 0;
  // Stops accepting, closes the connections and joins the threads; also done on destruction.
  virtual void stop() = 0;
};

}  // namespace fleet
