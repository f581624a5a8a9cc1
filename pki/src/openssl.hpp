// OpenSSL objects owned by unique_ptr, and OpenSSL's error queue in words. Private to seat_pki.
#pragma once

#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>

#include <memory>
#include <string>
#include <string_view>

#include "pki/validity.hpp"

namespace pki::ossl {

template <auto Free>
struct Deleter {
  template <typename T>
  void operator()(T* p) const {
    Free(p);
  }
};

using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using Name = std::unique_ptr<X509_NAME, Deleter<X509_NAME_free>>;

// The oldest error on OpenSSL's queue as text (the queue is cleared), or "unknown error".
std::string take_error();
// Throws PkiError("<what>: <OpenSSL's error>").
[[noreturn]] void fail(const std::string& what);

// A read-only memory BIO over `text` (which must outlive it).
Bio memory_reader(std::string_view text);
Bio memory_writer();
std::string contents(BIO* memory);

// The first certificate / private key in PEM text; nullptr when there is none.
Cert read_cert(std::string_view pem);
Key read_key(std::string_view pem);
std::string cert_pem(X509* cert);
std::string key_pem(EVP_PKEY* key);

// A store trusting every certificate in the PEM text, as Fast DDS 2.9 loads a CA file (its
// FileProvider::load_ca); nullptr when it holds no certificate.
Store read_store(std::string_view pem);

// Subject in RFC 2253, as Fast DDS 2.9 prints a certificate's subject to compare it with a
// permissions grant's subject_name: "CN=seat-1A,O=cabin".
std::string rfc2253(const X509_NAME* name);

TimePoint to_time_point(const ASN1_TIME* t);

}  // namespace pki::ossl
