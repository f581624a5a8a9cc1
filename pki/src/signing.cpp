#include "pki/signing.hpp"

#include <openssl/err.h>
#include <openssl/pkcs7.h>

#include "openssl.hpp"
#include "pki/error.hpp"

namespace pki {
namespace {

// S/MIME text canonicalisation gives CRLF line ends; the signed text is given back with the
// LF ends it was signed with.
std::string without_cr(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') continue;
    out.push_back(text[i]);
  }
  return out;
}

}  // namespace

std::string sign_smime(std::string_view text, const KeyedCertificate& signer) {
  const ossl::Cert cert = ossl::read_cert(signer.certificate_pem);
  const ossl::Key key = ossl::read_key(signer.private_key_pem);
  if (!cert || !key) throw PkiError("the signer's certificate or key does not parse");
  // The flags of `openssl smime -sign -text`: detached (clear-signed), a text/plain part.
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  const ossl::Bio in = ossl::memory_reader(text);
  const ossl::Pkcs7 p7(PKCS7_sign(cert.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) ossl::fail("cannot sign");
  const ossl::Bio out = ossl::memory_writer();
  if (SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags) != 1) {
    ossl::fail("cannot write S/MIME");
  }
  return ossl::contents(out.get());
}

Verified verify_smime(std::string_view smime, std::string_view ca_pem, TimePoint at) {
  const ossl::Store store = ossl::read_store(ca_pem);
  if (!store) return {{}, "the CA file holds no certificate"};
  X509_VERIFY_PARAM* param = X509_STORE_get0_param(store.get());
  X509_VERIFY_PARAM_set_time(param, Clock::to_time_t(at));
  const ossl::Bio in = ossl::memory_reader(smime);
  BIO* content = nullptr;
  const ossl::Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  const ossl::Bio content_owner(content);
  if (!p7) {
    ERR_clear_error();
    return {{}, "not S/MIME signed data"};
  }
  const ossl::Bio out = ossl::memory_writer();
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    return {{}, "signature does not verify against the CA file: " + ossl::take_error()};
  }
  ERR_clear_error();
  return {without_cr(ossl::contents(out.get())), {}};
}

}  // namespace pki
