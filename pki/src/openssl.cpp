#include "openssl.hpp"

#include <openssl/err.h>
#include <openssl/pem.h>

#include <climits>
#include <ctime>

#include "pki/error.hpp"

namespace pki::ossl {

std::string take_error() {
  const char* data = nullptr;
  int flags = 0;
  const unsigned long code = ERR_get_error_all(nullptr, nullptr, nullptr, &data, &flags);
  // The detail OpenSSL attaches, e.g. PKCS7_verify's "Verify error:certificate has expired".
  const std::string detail = data != nullptr && (flags & ERR_TXT_STRING) != 0 ? data : "";
  ERR_clear_error();
  if (code == 0) return "unknown error";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return detail.empty() ? std::string(text) : std::string(text) + " (" + detail + ")";
}

void fail(const std::string& what) { throw PkiError(what + ": " + take_error()); }

Bio memory_reader(std::string_view text) {
  if (text.size() > INT_MAX) throw PkiError("text too large for OpenSSL");
  Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!bio) fail("cannot make a memory BIO");
  return bio;
}

Bio memory_writer() {
  Bio bio(BIO_new(BIO_s_mem()));
  if (!bio) fail("cannot make a memory BIO");
  return bio;
}

std::string contents(BIO* memory) {
  BUF_MEM* buffer = nullptr;
  BIO_get_mem_ptr(memory, &buffer);
  return buffer == nullptr ? std::string{} : std::string(buffer->data, buffer->length);
}

Cert read_cert(std::string_view pem) {
  const Bio in = memory_reader(pem);
  Cert cert(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  return cert;
}

Key read_key(std::string_view pem) {
  const Bio in = memory_reader(pem);
  Key key(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  return key;
}

std::string cert_pem(X509* cert) {
  const Bio out = memory_writer();
  if (PEM_write_bio_X509(out.get(), cert) != 1) fail("cannot write a certificate as PEM");
  return contents(out.get());
}

std::string key_pem(EVP_PKEY* key) {
  const Bio out = memory_writer();
  if (PEM_write_bio_PrivateKey(out.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    fail("cannot write a private key as PEM");
  }
  return contents(out.get());
}

Store read_store(std::string_view pem) {
  Store store(X509_STORE_new());
  if (!store) fail("cannot make a certificate store");
  const Bio in = memory_reader(pem);
  STACK_OF(X509_INFO)* infos = PEM_X509_INFO_read_bio(in.get(), nullptr, nullptr, nullptr);
  ERR_clear_error();
  if (infos == nullptr) return nullptr;
  int count = 0;
  for (int i = 0; i < sk_X509_INFO_num(infos); ++i) {
    const X509_INFO* info = sk_X509_INFO_value(infos, i);
    if (info->x509 != nullptr && X509_STORE_add_cert(store.get(), info->x509) == 1) ++count;
    if (info->crl != nullptr) X509_STORE_add_crl(store.get(), info->crl);
  }
  sk_X509_INFO_pop_free(infos, X509_INFO_free);
  return count > 0 ? std::move(store) : nullptr;
}

std::string rfc2253(const X509_NAME* name) {
  const Bio out = memory_writer();
  X509_NAME_print_ex(out.get(), name, 0, XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB);
  return contents(out.get());
}

TimePoint to_time_point(const ASN1_TIME* t) {
  std::tm utc{};
  if (t == nullptr || ASN1_TIME_to_tm(t, &utc) != 1) return TimePoint{};
  return Clock::from_time_t(::timegm(&utc));
}

}  // namespace pki::ossl
