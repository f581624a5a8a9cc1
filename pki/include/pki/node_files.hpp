// A node directory: the files one node's computer needs for DDS Security, under fixed names, so
// the directory made by cabin-pki is copied as it is. Fast DDS reads six of them (NodeFiles);
// permissions.xml is the readable copy of what permissions.p7s signs.
//
//   pki::NodeFiles files = pki::node_files("/etc/cabin/dds-security");
//   for (const auto& [name, value] : pki::security_properties(files)) {
//     participant_qos.properties().properties().emplace_back(name, value);
//   }
//
// Errors: none; these only name paths.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pki {

inline constexpr std::string_view kIdentityCaFile = "identity_ca.pem";
inline constexpr std::string_view kCertificateFile = "cert.pem";
inline constexpr std::string_view kPrivateKeyFile = "key.pem";  // mode 0600
inline constexpr std::string_view kPermissionsCaFile = "permissions_ca.pem";
inline constexpr std::string_view kGovernanceFile = "governance.p7s";
inline constexpr std::string_view kPermissionsXmlFile = "permissions.xml";
inline constexpr std::string_view kPermissionsFile = "permissions.p7s";
// Every file of a node directory, and nothing else is in one.
inline constexpr std::array<std::string_view, 7> kNodeDirFiles = {
    kIdentityCaFile, kCertificateFile,    kPrivateKeyFile, kPermissionsCaFile,
    kGovernanceFile, kPermissionsXmlFile, kPermissionsFile};

// The six files a node passes to Fast DDS's security plugins, by their fixed names in its dir.
struct NodeFiles {
  std::filesystem::path identity_ca, certificate, private_key, permissions_ca, governance,
      permissions;
};
NodeFiles node_files(const std::filesystem::path& node_dir);

// The participant properties that turn on Fast DDS 2.9's builtin plugins (PKI-DH,
// Access-Permissions, AES-GCM-GMAC) with these files. Fast DDS 2.9 takes only "file://" URIs
// (it strips the first 7 characters), so the paths are made absolute: "file:///etc/...".
std::vector<std::pair<std::string, std::string>> security_properties(const NodeFiles& files);

}  // namespace pki
