// The PKI directory cabin-pki keeps for one cabin: the two CAs, the governance, one directory per
// node (node_files.hpp) and nodes.json, the index a planner reads to see what expires when.
//
//   DIR/ca/identity_ca.pem, identity_ca.key (0600)         signs node certificates
//   DIR/ca/permissions_ca.pem, permissions_ca.key (0600)   signs the governance and permissions
//   DIR/governance.xml, DIR/governance.p7s
//   DIR/<node>/                                            copied as it is to that node
//   DIR/nodes.json
//
// Two CAs so the permissions CA can be replaced (retire_node) without re-keying any identity:
// Fast DDS 2.9's Access-Permissions plugin has no revocation list, so a node is taken out either
// by letting its permissions lapse (renew_permissions renews all others) or at once by a new
// permissions CA that re-signs everyone else's documents.
//
//   pki::init_pki("/srv/cabin-pki", {.cabin = "D-ABCD", .seats = pki::parse_seat_range("1A-5F")},
//                 now);
//   pki::add_node("/srv/cabin-pki", {.node = "seat-6A"}, now);
//   std::vector<std::string> redeploy = pki::retire_node("/srv/cabin-pki", "seat-6A", now);
//
// Each file is replaced atomically (written beside it, then renamed), but an operation writes
// many files: one that failed part-way is finished by running it again, or, for a retire_node
// that had already taken the node out of nodes.json, by renew_permissions (which signs every
// node's documents again with the CA in ca/).
//
// Errors: every function throws PkiError, kBadInput for a request that cannot be met (a
// non-empty output directory, an unknown or existing node, validity beyond a CA's), kFailed
// for I/O and OpenSSL failures, naming the file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pki/validity.hpp"

namespace pki {

inline constexpr std::string_view kCaDir = "ca";
inline constexpr std::string_view kIdentityCaKeyFile = "identity_ca.key";
inline constexpr std::string_view kPermissionsCaKeyFile = "permissions_ca.key";
inline constexpr std::string_view kGovernanceXmlFile = "governance.xml";
inline constexpr std::string_view kIndexFile = "nodes.json";

struct CaRecord {
  std::string subject;  // RFC 2253
  std::string serial;   // hex
  Validity validity;
};

struct NodeRecord {
  std::string node;
  std::string subject;
  std::string certificate_serial;
  Validity certificate;
  Validity permissions;
};

// nodes.json.
struct PkiIndex {
  std::string cabin;
  CaRecord identity_ca;
  CaRecord permissions_ca;
  int permissions_ca_generation = 1;  // in the permissions CA's name: permissions-ca-<n>
  std::vector<NodeRecord> nodes;      // hub, seats, crew, tech, then added nodes
};
PkiIndex read_index(const std::filesystem::path& pki_dir);

struct InitOptions {
  std::string cabin = "cabin";       // O= of every subject (names.hpp, is_valid_cabin_name)
  std::vector<std::string> seats{};  // seat ids
  int crew = 1;                      // crew-1 .. crew-<n>
  int tech = 1;                      // tech-1 .. tech-<n>
  int cert_days = 730;
  int permissions_days = 30;
  int ca_days = 3650;  // both CAs; no certificate or grant may outlive them
};
// Makes the whole directory at `out`, which must not exist or be empty; on failure removes
// what it made.
PkiIndex init_pki(const std::filesystem::path& out, const InitOptions& options, TimePoint now);

struct AddNodeOptions {
  std::string node;  // a node name (names.hpp)
  int cert_days = 730;
  int permissions_days = 30;
  // Both the certificate and the grant end then instead; may be in the past (then both start a
  // day before it), which issues an identity Fast DDS refuses.
  std::optional<TimePoint> valid_until{};
};
NodeRecord add_node(const std::filesystem::path& pki_dir, const AddNodeOptions& options,
                    TimePoint now);

// Removes `node` and replaces the permissions CA (generation + 1, the same lifetime from now):
// the governance and every remaining node's permissions are signed again, keeping their validity.
// Returns the remaining nodes: each directory must be redeployed, all together, since nodes with
// the old and the new permissions CA refuse each other.
std::vector<std::string> retire_node(const std::filesystem::path& pki_dir, std::string_view node,
                                     TimePoint now);

// Signs every node's permissions again, valid from now for `permissions_days`, and brings each
// node directory's permissions_ca.pem and governance.p7s up to the CA in ca/. Returns the nodes
// whose directories must be redeployed (all of them).
std::vector<std::string> renew_permissions(const std::filesystem::path& pki_dir,
                                           int permissions_days, TimePoint now);

}  // namespace pki
