#include "tls_context.hpp"

#include <openssl/x509.h>
#include <unistd.h>

#include <functional>
#include <memory>

namespace fleet::tls {

namespace {

Status load(std::string_view what, const std::string& path,
            const std::function<void(boost::system::error_code&)>& load_it) {
  if (::access(path.c_str(), R_OK) != 0) {
    return Error{ErrorCode::kInvalidArgument,
                 std::string(what) + " " + path + ": cannot read the file"};
  }
  boost::system::error_code ec;
  load_it(ec);
  if (ec) {
    return Error{ErrorCode::kInvalidArgument,
                 std::string(what) + " " + path + ": does not load: " + ec.message()};
  }
  return {};
}

}  // namespace

Status configure(boost::asio::ssl::context& context, const TlsFiles& files) {
  namespace ssl = boost::asio::ssl;
  // TLS 1.3 only: no downgrade, and its handshake sends the client's certificate encrypted.
  if (SSL_CTX_set_min_proto_version(context.native_handle(), TLS1_3_VERSION) != 1) {
    return Error{ErrorCode::kInternal, "TLS: cannot require TLS 1.3"};
  }
  if (!files.certificate_path.empty()) {
    if (auto s =
            load("TLS certificate", files.certificate_path,
                 [&](auto& ec) { context.use_certificate_chain_file(files.certificate_path, ec); });
        !s.ok()) {
      return s;
    }
    if (auto s = load("TLS private key", files.private_key_path,
                      [&](auto& ec) {
                        context.use_private_key_file(files.private_key_path, ssl::context::pem, ec);
                      });
        !s.ok()) {
      return s;
    }
    if (SSL_CTX_check_private_key(context.native_handle()) != 1) {
      return Error{ErrorCode::kInvalidArgument, "TLS private key " + files.private_key_path +
                                                    " is not the key of " + files.certificate_path};
    }
  }
  return load("TLS CA", files.peer_ca_path,
              [&](auto& ec) { context.load_verify_file(files.peer_ca_path, ec); });
}

std::string peer_common_name(SSL* ssl) {
  std::unique_ptr<X509, decltype(&X509_free)> cert(SSL_get1_peer_certificate(ssl), &X509_free);
  if (!cert || SSL_get_verify_result(ssl) != X509_V_OK) return {};
  X509_NAME* subject = X509_get_subject_name(cert.get());
  const int at = X509_NAME_get_index_by_NID(subject, NID_commonName, -1);
  if (at < 0 || X509_NAME_get_index_by_NID(subject, NID_commonName, at) >= 0) return {};
  unsigned char* utf8 = nullptr;
  const int length =
      ASN1_STRING_to_UTF8(&utf8, X509_NAME_ENTRY_get_data(X509_NAME_get_entry(subject, at)));
  if (length < 0) return {};
  std::string name(reinterpret_cast<const char*>(utf8), static_cast<std::size_t>(length));
  OPENSSL_free(utf8);
  return name;
}

}  // namespace fleet::tls
