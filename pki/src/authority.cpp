#include "pki/authority.hpp"

#include <openssl/bn.h>
#include <openssl/ec.h>
#include <openssl/err.h>
#include <openssl/x509v3.h>

#include "openssl.hpp"
#include "pki/error.hpp"

namespace pki {
namespace {

constexpr int kSerialBits = 127;  // positive and at most 16 octets, well within RFC 5280's 20

ossl::Key make_key() {
  ossl::Key key(EVP_EC_gen("P-256"));
  if (!key) ossl::fail("cannot make an EC P-256 key");
  return key;
}

ossl::Name make_name(std::string_view common_name, std::string_view organisation) {
  ossl::Name name(X509_NAME_new());
  if (!name) ossl::fail("cannot make a certificate name");
  // O first, then CN: RFC 2253 text lists the last RDN first, giving "CN=...,O=...".
  const auto add = [&](const char* field, std::string_view value) {
    if (X509_NAME_add_entry_by_txt(name.get(), field, MBSTRING_UTF8,
                                   reinterpret_cast<const unsigned char*>(value.data()),
                                   static_cast<int>(value.size()), -1, 0) != 1) {
      ossl::fail("cannot set " + std::string(field) + "=" + std::string(value));
    }
  };
  add("O", organisation);
  add("CN", common_name);
  return name;
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) ossl::fail(std::string("cannot make the extension ") + value);
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  if (ok != 1) ossl::fail(std::string("cannot add the extension ") + value);
}

void set_serial(X509* cert) {
  BIGNUM* bn = BN_new();
  const bool ok = bn != nullptr && BN_rand(bn, kSerialBits, BN_RAND_TOP_ONE, BN_RAND_BOTTOM_ANY) &&
                  BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert)) != nullptr;
  BN_free(bn);
  if (!ok) ossl::fail("cannot make a serial number");
}

void set_validity(X509* cert, const Validity& validity) {
  if (ASN1_TIME_set(X509_getm_notBefore(cert), Clock::to_time_t(validity.not_before)) == nullptr ||
      ASN1_TIME_set(X509_getm_notAfter(cert), Clock::to_time_t(validity.not_after)) == nullptr) {
    ossl::fail("cannot set the validity");
  }
}

// The certificate of `key` named `subject`, signed by `issuer_key`; `issuer` null: self-signed.
ossl::Cert build(X509_NAME* subject, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key,
                 const Validity& validity, bool is_ca) {
  ossl::Cert cert(X509_new());
  if (!cert) ossl::fail("cannot make a certificate");
  X509* signer = issuer != nullptr ? issuer : cert.get();
  if (X509_set_version(cert.get(), 2) != 1 || X509_set_subject_name(cert.get(), subject) != 1 ||
      X509_set_issuer_name(cert.get(), X509_get_subject_name(signer)) != 1 ||
      X509_set_pubkey(cert.get(), key) != 1) {
    ossl::fail("cannot fill in a certificate");
  }
  set_serial(cert.get());
  set_validity(cert.get(), validity);
  if (is_ca) {
    add_extension(cert.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    add_extension(cert.get(), signer, NID_key_usage,
                  "critical,keyCertSign,cRLSign,digitalSignature");
    add_extension(cert.get(), signer, NID_subject_key_identifier, "hash");
  } else {
    add_extension(cert.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    add_extension(cert.get(), signer, NID_key_usage, "critical,digitalSignature");
    add_extension(cert.get(), signer, NID_subject_key_identifier, "hash");
    add_extension(cert.get(), signer, NID_authority_key_identifier, "keyid:always");
  }
  if (X509_sign(cert.get(), issuer_key, EVP_sha256()) <= 0) ossl::fail("cannot sign a certificate");
  return cert;
}

std::string common_name_of(const X509_NAME* name) {
  const int index = X509_NAME_get_index_by_NID(name, NID_commonName, -1);
  if (index < 0) return {};
  const ASN1_STRING* data = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, index));
  return std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(data)),
                     static_cast<std::size_t>(ASN1_STRING_length(data)));
}

std::string serial_of(X509* cert) {
  BIGNUM* bn = ASN1_INTEGER_to_BN(X509_get0_serialNumber(cert), nullptr);
  char* hex = bn != nullptr ? BN_bn2hex(bn) : nullptr;
  std::string serial = hex != nullptr ? hex : "";
  OPENSSL_free(hex);
  BN_free(bn);
  return serial;
}

std::string with_date(const char* what, const X509* cert, bool not_after) {
  const ASN1_TIME* t = not_after ? X509_get0_notAfter(cert) : X509_get0_notBefore(cert);
  return what + format_date(ossl::to_time_point(t));
}

}  // namespace

std::string subject_name(std::string_view common_name, std::string_view organisation) {
  return "CN=" + std::string(common_name) + ",O=" + std::string(organisation);
}

KeyedCertificate make_authority(std::string_view common_name, std::string_view organisation,
                                const Validity& validity) {
  const ossl::Key key = make_key();
  const ossl::Name name = make_name(common_name, organisation);
  const ossl::Cert cert = build(name.get(), key.get(), nullptr, key.get(), validity, true);
  return {ossl::cert_pem(cert.get()), ossl::key_pem(key.get())};
}

KeyedCertificate issue_certificate(const KeyedCertificate& ca, std::string_view common_name,
                                   std::string_view organisation, const Validity& validity) {
  const ossl::Cert ca_cert = ossl::read_cert(ca.certificate_pem);
  const ossl::Key ca_key = ossl::read_key(ca.private_key_pem);
  if (!ca_cert || !ca_key) throw PkiError("the CA's certificate or key does not parse");
  const ossl::Key key = make_key();
  const ossl::Name name = make_name(common_name, organisation);
  const ossl::Cert cert =
      build(name.get(), key.get(), ca_cert.get(), ca_key.get(), validity, false);
  return {ossl::cert_pem(cert.get()), ossl::key_pem(key.get())};
}

CertificateInfo read_certificate(std::string_view pem, std::string_view source) {
  const ossl::Cert cert = ossl::read_cert(pem);
  if (!cert) throw PkiError(std::string(source) + ": not a PEM certificate");
  return {ossl::rfc2253(X509_get_subject_name(cert.get())),
          ossl::rfc2253(X509_get_issuer_name(cert.get())),
          common_name_of(X509_get_subject_name(cert.get())),
          serial_of(cert.get()),
          {ossl::to_time_point(X509_get0_notBefore(cert.get())),
           ossl::to_time_point(X509_get0_notAfter(cert.get()))}};
}

std::string verify_certificate(std::string_view certificate_pem, std::string_view ca_pem,
                               TimePoint at) {
  const ossl::Cert cert = ossl::read_cert(certificate_pem);
  if (!cert) return "not a PEM certificate";
  const ossl::Store store = ossl::read_store(ca_pem);
  if (!store) return "the CA file holds no certificate";
  const ossl::Cert ca = ossl::read_cert(ca_pem);
  const ossl::StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
    return "cannot verify: " + ossl::take_error();
  }
  // Fast DDS 2.9's flags (PKIDH.cpp verify_certificate), at `at` instead of the clock.
  X509_STORE_CTX_set_flags(ctx.get(), X509_V_FLAG_CHECK_SS_SIGNATURE | X509_V_FLAG_POLICY_CHECK);
  X509_STORE_CTX_set_time(ctx.get(), 0, Clock::to_time_t(at));
  if (X509_verify_cert(ctx.get()) == 1) return {};
  const int error = X509_STORE_CTX_get_error(ctx.get());
  const int depth = X509_STORE_CTX_get_error_depth(ctx.get());
  ERR_clear_error();
  const X509* failing = X509_STORE_CTX_get_current_cert(ctx.get());
  if (failing == nullptr) failing = cert.get();
  const std::string whose = depth == 0 ? "certificate" : "its CA's certificate";
  switch (error) {
    case X509_V_ERR_CERT_HAS_EXPIRED:
      return with_date((whose + " expired on ").c_str(), failing, true);
    case X509_V_ERR_CERT_NOT_YET_VALID:
      return with_date((whose + " is not valid before ").c_str(), failing, false);
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT:
    case X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY:
    case X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE:
    case X509_V_ERR_CERT_SIGNATURE_FAILURE:
    case X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT:
    case X509_V_ERR_SELF_SIGNED_CERT_IN_CHAIN:
      return "not issued by " + ossl::rfc2253(X509_get_subject_name(ca.get())) +
             " of the CA file (" + X509_verify_cert_error_string(error) + ")";
    default:
      return std::string("does not verify: ") + X509_verify_cert_error_string(error);
  }
}

bool key_matches(std::string_view certificate_pem, std::string_view private_key_pem) {
  const ossl::Cert cert = ossl::read_cert(certificate_pem);
  const ossl::Key key = ossl::read_key(private_key_pem);
  const bool ok = cert && key && X509_check_private_key(cert.get(), key.get()) == 1;
  ERR_clear_error();
  return ok;
}

}  // namespace pki
