// Certificate authorities and the certificates they issue: EC P-256 (prime256v1) keys,
// ECDSA-SHA256 signatures, X.509 v3, as Fast DDS 2.9's builtin PKI-DH plugin verifies them.
//
//   pki::KeyedCertificate ca = pki::make_authority("identity-ca", "cabin", validity);
//   pki::KeyedCertificate hub = pki::issue_certificate(ca, "cabin-hub", "cabin", validity);
//   pki::CertificateInfo info = pki::read_certificate(hub.certificate_pem, "cabin-hub/cert.pem");
//   info.subject;                                   // "CN=cabin-hub,O=cabin"
//
// A subject is O=<organisation> then CN=<common name> in the certificate, which RFC 2253 (most
// specific first, the way Fast DDS prints it) writes "CN=<common name>,O=<organisation>".
//
// Errors: make_authority, issue_certificate and read_certificate throw PkiError (read_* naming
// `source`). verify_certificate and key_matches are checks: they return their findings.
#pragma once

#include <string>
#include <string_view>

#include "pki/validity.hpp"

namespace pki {

// A certificate and its private key, both PEM (the key unencrypted, PKCS#8).
struct KeyedCertificate {
  std::string certificate_pem;
  std::string private_key_pem;
};

// "CN=<common_name>,O=<organisation>": the subject as RFC 2253 text, equal to what Fast DDS 2.9
// prints for the certificates made here.
std::string subject_name(std::string_view common_name, std::string_view organisation);

// A self-signed CA: CA:TRUE, key usage keyCertSign, cRLSign and digitalSignature (the
// permissions CA signs documents itself, and S/MIME verification asks for digitalSignature).
KeyedCertificate make_authority(std::string_view common_name, std::string_view organisation,
                                const Validity& validity);

// A node's certificate from `ca`: CA:FALSE, key usage digitalSignature, a random 127-bit serial.
KeyedCertificate issue_certificate(const KeyedCertificate& ca, std::string_view common_name,
                                   std::string_view organisation, const Validity& validity);

struct CertificateInfo {
  std::string subject;  // RFC 2253
  std::string issuer;   // RFC 2253
  std::string common_name;
  std::string serial;  // hex, upper case
  Validity validity;
};
CertificateInfo read_certificate(std::string_view pem, std::string_view source);

// Empty when `certificate_pem` chains to a certificate in `ca_pem` and every certificate of the
// chain is valid at `at` (the verification Fast DDS 2.9's PKI-DH makes, at `at` instead of the
// clock); else the problem in words: "certificate expired on 2026-01-03", "not issued by
// CN=identity-ca,O=cabin (issuer CN=identity-ca,O=other)".
std::string verify_certificate(std::string_view certificate_pem, std::string_view ca_pem,
                               TimePoint at);

// Whether `private_key_pem` is the key of `certificate_pem` (false when either does not parse).
bool key_matches(std::string_view certificate_pem, std::string_view private_key_pem);

}  // namespace pki
