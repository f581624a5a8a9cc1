#include "pki/node_check.hpp"

#include <sys/stat.h>

#include <cstdio>
#include <map>

#include "common/files.hpp"
#include "openssl.hpp"
#include "pki/authority.hpp"
#include "pki/documents.hpp"
#include "pki/error.hpp"
#include "pki/signing.hpp"

namespace pki {
namespace {

// The directory's own name, for messages: "/srv/pki/seat-1A/" -> "seat-1A".
std::string label_of(const std::filesystem::path& dir) {
  std::filesystem::path p = dir.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().empty() ? p.string() : p.filename().string();
}

// Why a CA certificate is unusable at `now`; empty when it is usable.
std::string ca_problem(const CertificateInfo& ca, TimePoint now) {
  if (now > ca.validity.not_after) {
    return "certificate expired on " + format_date(ca.validity.not_after);
  }
  if (now < ca.validity.not_before) {
    return "certificate is not valid before " + format_date(ca.validity.not_before);
  }
  return {};
}

const GrantSummary* grant_for(const std::vector<GrantSummary>& grants, std::string_view subject) {
  for (const GrantSummary& g : grants) {
    if (same_subject(g.subject, subject)) return &g;
  }
  return nullptr;
}

class Check {
 public:
  Check(const std::filesystem::path& dir, TimePoint now)
      : dir_(dir), label_(label_of(dir)), now_(now) {}

  std::string run() {
    for (const std::string_view file : kNodeDirFiles) {
      const std::filesystem::path path = dir_ / file;
      std::optional<std::string> text = common::read_file(path.string());
      if (!text) {
        std::error_code ec;
        return at(file) + (std::filesystem::exists(path, ec) ? "cannot be read" : "missing");
      }
      text_[file] = std::move(*text);
    }
    if (std::string p = identity(); !p.empty()) return p;
    return permissions();
  }

 private:
  std::string name(std::string_view file) const { return label_ + "/" + std::string(file); }
  std::string at(std::string_view file) const { return name(file) + ": "; }
  const std::string& text(std::string_view file) { return text_[file]; }

  std::string identity() {
    CertificateInfo ca;
    try {
      ca = read_certificate(text(kIdentityCaFile), name(kIdentityCaFile));
      cert_ = read_certificate(text(kCertificateFile), name(kCertificateFile));
    } catch (const PkiError& e) {
      return e.what();
    }
    if (!ossl::read_key(text(kPrivateKeyFile))) {
      return at(kPrivateKeyFile) + "not a PEM private key";
    }
    struct stat st {};
    if (::stat((dir_ / kPrivateKeyFile).c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
      char mode[8];
      std::snprintf(mode, sizeof mode, "%04o", st.st_mode & 07777);
      return at(kPrivateKeyFile) + "readable by group or others (mode " + mode + ", want 0600)";
    }
    if (std::string p = ca_problem(ca, now_); !p.empty()) return at(kIdentityCaFile) + p;
    if (std::string p = verify_certificate(text(kCertificateFile), text(kIdentityCaFile), now_);
        !p.empty()) {
      return at(kCertificateFile) + p;
    }
    if (!key_matches(text(kCertificateFile), text(kPrivateKeyFile))) {
      return at(kPrivateKeyFile) + "not the private key of " + std::string(kCertificateFile) +
             " (" + cert_.subject + ")";
    }
    return {};
  }

  std::string permissions() {
    CertificateInfo ca;
    try {
      ca = read_certificate(text(kPermissionsCaFile), name(kPermissionsCaFile));
    } catch (const PkiError& e) {
      return e.what();
    }
    if (std::string p = ca_problem(ca, now_); !p.empty()) return at(kPermissionsCaFile) + p;

    const Verified governance = verify_smime(text(kGovernanceFile), text(kPermissionsCaFile), now_);
    if (!governance.ok()) return at(kGovernanceFile) + governance.problem;
    try {
      check_governance_xml(governance.text, name(kGovernanceFile));
    } catch (const PkiError& e) {
      return e.what();
    }

    const Verified signed_permissions =
        verify_smime(text(kPermissionsFile), text(kPermissionsCaFile), now_);
    if (!signed_permissions.ok()) return at(kPermissionsFile) + signed_permissions.problem;
    std::vector<GrantSummary> grants;
    try {
      grants = read_grants(signed_permissions.text, name(kPermissionsFile));
    } catch (const PkiError& e) {
      return e.what();
    }
    const GrantSummary* grant = grant_for(grants, cert_.subject);
    if (grant == nullptr) {
      return at(kPermissionsFile) + "no grant for " + cert_.subject + " of " +
             std::string(kCertificateFile) + " (it grants " + grants.front().subject + ")";
    }
    if (now_ > grant->validity.not_after) {
      return at(kPermissionsFile) + "permissions expired on " +
             format_date(grant->validity.not_after);
    }
    if (now_ < grant->validity.not_before) {
      return at(kPermissionsFile) + "permissions are not valid before " +
             format_utc(grant->validity.not_before);
    }
    if (text(kPermissionsXmlFile) != signed_permissions.text) {
      return at(kPermissionsXmlFile) + "differs from the text " + std::string(kPermissionsFile) +
             " signs";
    }
    return {};
  }

  std::filesystem::path dir_;
  std::string label_;
  TimePoint now_;
  std::map<std::string_view, std::string> text_;
  CertificateInfo cert_;
};

}  // namespace

std::string check_node(const std::filesystem::path& node_dir,
                       std::chrono::system_clock::time_point now) {
  try {
    return Check(node_dir, now).run();
  } catch (const std::exception& e) {
    // Only allocation or OpenSSL set-up failures get here; still a finding, never a throw.
    return label_of(node_dir) + ": cannot check: " + e.what();
  }
}

std::string node_name(const std::filesystem::path& node_dir) {
  const std::optional<std::string> pem = common::read_file((node_dir / kCertificateFile).string());
  if (!pem) return {};
  try {
    return read_certificate(*pem, "").common_name;
  } catch (const PkiError&) {
    return {};
  }
}

std::optional<NodeValidity> node_validity(const std::filesystem::path& node_dir) {
  const std::optional<std::string> pem = common::read_file((node_dir / kCertificateFile).string());
  const std::optional<std::string> xml =
      common::read_file((node_dir / kPermissionsXmlFile).string());
  if (!pem || !xml) return std::nullopt;
  try {
    const CertificateInfo cert = read_certificate(*pem, "");
    const std::vector<GrantSummary> grants = read_grants(*xml, "");
    const GrantSummary* grant = grant_for(grants, cert.subject);
    if (grant == nullptr) return std::nullopt;
    return NodeValidity{cert.common_name, cert.validity.not_after, grant->validity.not_after};
  } catch (const PkiError&) {
    return std::nullopt;
  }
}

}  // namespace pki
