// Signed documents as Fast DDS 2.9's builtin Access-Permissions plugin reads them: S/MIME,
// clear-signed (multipart/signed with a text/plain part and a detached PKCS#7 signature, as
// `openssl smime -sign -text` writes). The plugin reads a file with SMIME_read_PKCS7 and
// verifies it with PKCS7_verify(..., PKCS7_TEXT) against the permissions CA file, which needs the
// text/plain header and the signer's certificate inside the signature; both are there.
//
//   std::string p7s = pki::sign_smime(governance_xml, permissions_ca);
//   pki::Verified v = pki::verify_smime(p7s, permissions_ca.certificate_pem, now);
//   if (v.ok()) use(v.text);  else report(v.problem);
//
// Errors: sign_smime throws PkiError; verify_smime is a check and returns its finding.
#pragma once

#include <string>
#include <string_view>

#include "pki/authority.hpp"
#include "pki/validity.hpp"

namespace pki {

// `text` signed by `signer` (the permissions CA itself, as the DDS Security specification has it).
std::string sign_smime(std::string_view text, const KeyedCertificate& signer);

struct Verified {
  std::string text;     // the signed text, line ends as in `text` when it was signed
  std::string problem;  // empty when the signature verifies
  bool ok() const { return problem.empty(); }
};
// Verifies as the plugin does, with every certificate of `ca_pem` trusted, at `at`.
Verified verify_smime(std::string_view smime, std::string_view ca_pem, TimePoint at);

}  // namespace pki
