// The TLS setup the HTTPS server and client share: TLS 1.3 only, this side's certificate and key,
// the CA the peer must chain to; and the peer's subject CN once verified.
#pragma once

#include <openssl/ssl.h>

#include <boost/asio/ssl/context.hpp>
#include <string>

#include "fleet/https_types.hpp"
#include "fleet/result.hpp"

namespace fleet::tls {

// Loads `files` into `context` (kInvalidArgument naming the file that does not load). An empty
// certificate_path loads no certificate of this side (a client without one).
Status configure(boost::asio::ssl::context& context, const TlsFiles& files);

// The subject CN of the peer's certificate, verified by the handshake; empty when the peer sent
// none or its subject has no CN or more than one.
std::string peer_common_name(SSL* ssl);

}  // namespace fleet::tls
