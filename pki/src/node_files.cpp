#include "pki/node_files.hpp"

namespace pki {
namespace {

std::string uri(const std::filesystem::path& path) {
  return "file://" + std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

NodeFiles node_files(const std::filesystem::path& node_dir) {
  return {node_dir / kIdentityCaFile,    node_dir / kCertificateFile, node_dir / kPrivateKeyFile,
          node_dir / kPermissionsCaFile, node_dir / kGovernanceFile,  node_dir / kPermissionsFile};
}

std::vector<std::pair<std::string, std::string>> security_properties(const NodeFiles& files) {
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", uri(files.identity_ca)},
      {auth + "identity_certificate", uri(files.certificate)},
      {auth + "private_key", uri(files.private_key)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", uri(files.permissions_ca)},
      {access + "governance", uri(files.governance)},
      {access + "permissions", uri(files.permissions)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace pki
