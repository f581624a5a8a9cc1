#include "pki/pki_dir.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "common/files.hpp"
#include "common/json_fields.hpp"
#include "pki/authority.hpp"
#include "pki/documents.hpp"
#include "pki/error.hpp"
#include "pki/names.hpp"
#include "pki/node_files.hpp"
#include "pki/signing.hpp"

namespace pki {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr mode_t kPublicMode = 0644;
constexpr mode_t kPrivateMode = 0600;
constexpr mode_t kCaDirMode = 0700;
constexpr std::string_view kIndexFormat = "cabin-pki-nodes";
constexpr std::string_view kIdentityCaName = "identity-ca";
constexpr std::string_view kIdentityCaCertFile = "identity_ca.pem";
constexpr std::string_view kPermissionsCaCertFile = "permissions_ca.pem";

std::string permissions_ca_name(int generation) {
  return "permissions-ca-" + std::to_string(generation);
}

std::string errno_text() { return std::strerror(errno); }

// Writes `text` to "<path>.tmp" with exactly `mode` (whatever the umask), then renames it over
// `path`: a key is never readable by others, not even for a moment.
void write_file(const fs::path& path, std::string_view text, mode_t mode) {
  const std::string tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, kPrivateMode);
  if (fd < 0) throw PkiError(tmp + ": cannot create: " + errno_text());
  bool ok = ::fchmod(fd, mode) == 0;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  const std::string error = ok ? "" : errno_text();
  if (::close(fd) != 0 && ok) throw PkiError(tmp + ": cannot write: " + errno_text());
  if (!ok) {
    ::unlink(tmp.c_str());
    throw PkiError(tmp + ": cannot write: " + error);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    throw PkiError(path.string() + ": cannot replace: " + why);
  }
}

std::string read_text(const fs::path& path) {
  std::optional<std::string> text = common::read_file(path.string());
  if (!text) throw PkiError(path.string() + ": cannot read: " + errno_text());
  return std::move(*text);
}

void make_dir(const fs::path& dir, mode_t mode) {
  if (::mkdir(dir.c_str(), mode) != 0 && errno != EEXIST) {
    throw PkiError(dir.string() + ": cannot make the directory: " + errno_text());
  }
  if (::chmod(dir.c_str(), mode) != 0) {
    throw PkiError(dir.string() + ": cannot set its mode: " + errno_text());
  }
}

// ---- nodes.json ---------------------------------------------------------------------------

Json ca_json(const CaRecord& ca) {
  return {{"subject", ca.subject},
          {"serial", ca.serial},
          {"not_before", format_utc(ca.validity.not_before)},
          {"not_after", format_utc(ca.validity.not_after)}};
}

std::string index_text(const PkiIndex& index) {
  Json nodes = Json::array();
  for (const NodeRecord& n : index.nodes) {
    nodes.push_back({{"node", n.node},
                     {"kind", to_string(*node_kind(n.node))},
                     {"subject", n.subject},
                     {"certificate_serial", n.certificate_serial},
                     {"certificate_not_before", format_utc(n.certificate.not_before)},
                     {"certificate_not_after", format_utc(n.certificate.not_after)},
                     {"permissions_not_before", format_utc(n.permissions.not_before)},
                     {"permissions_not_after", format_utc(n.permissions.not_after)}});
  }
  Json permissions_ca = ca_json(index.permissions_ca);
  permissions_ca["generation"] = index.permissions_ca_generation;
  const Json root = {{"format", kIndexFormat},
                     {"cabin", index.cabin},
                     {"identity_ca", ca_json(index.identity_ca)},
                     {"permissions_ca", permissions_ca},
                     {"nodes", nodes}};
  return root.dump(2) + "\n";
}

template <typename T>
T field(const nlohmann::json& object, const char* key, const std::string& where) {
  return common::json_field<T, PkiError>(object, key, where);
}

TimePoint time_field(const nlohmann::json& object, const char* key, const std::string& where) {
  try {
    return parse_utc(field<std::string>(object, key, where));
  } catch (const PkiError& e) {
    throw PkiError(where + ": field '" + key + "': " + e.what());
  }
}

CaRecord read_ca(const nlohmann::json& object, const std::string& where) {
  return {field<std::string>(object, "subject", where),
          field<std::string>(object, "serial", where),
          {time_field(object, "not_before", where), time_field(object, "not_after", where)}};
}

void write_index(const fs::path& dir, const PkiIndex& index) {
  write_file(dir / kIndexFile, index_text(index), kPublicMode);
}

// ---- the CAs ------------------------------------------------------------------------------

struct Authorities {
  KeyedCertificate identity;
  KeyedCertificate permissions;
};

Authorities read_authorities(const fs::path& dir) {
  const fs::path ca = dir / kCaDir;
  return {{read_text(ca / kIdentityCaCertFile), read_text(ca / kIdentityCaKeyFile)},
          {read_text(ca / kPermissionsCaCertFile), read_text(ca / kPermissionsCaKeyFile)}};
}

CaRecord record_of(const KeyedCertificate& ca) {
  const CertificateInfo info = read_certificate(ca.certificate_pem, "CA");
  return {info.subject, info.serial, info.validity};
}

void write_ca(const fs::path& dir, std::string_view cert_file, std::string_view key_file,
              const KeyedCertificate& ca) {
  // The key first: a certificate in ca/ always has its key beside it.
  write_file(dir / kCaDir / key_file, ca.private_key_pem, kPrivateMode);
  write_file(dir / kCaDir / cert_file, ca.certificate_pem, kPublicMode);
}

void check_within(const Validity& v, const CaRecord& ca, std::string_view what) {
  if (v.not_after > ca.validity.not_after) {
    throw PkiError(std::string(what) + " until " + format_date(v.not_after) + " would outlive " +
                       ca.subject + " (until " + format_date(ca.validity.not_after) + ")",
                   ErrorKind::kBadInput);
  }
}

void check_days(int days, const char* what) {
  if (days < 1) {
    throw PkiError(std::string(what) + " must be at least 1 day", ErrorKind::kBadInput);
  }
}

// ---- node directories ---------------------------------------------------------------------

// The documents signed by the permissions CA, and its certificate, into a node's directory.
void write_permissions(const fs::path& node_dir, const NodeRecord& node,
                       const KeyedCertificate& permissions_ca, const std::string& governance_p7s) {
  const std::string xml = permissions_xml(node.node, node.subject, node.permissions);
  write_file(node_dir / kPermissionsCaFile, permissions_ca.certificate_pem, kPublicMode);
  write_file(node_dir / kGovernanceFile, governance_p7s, kPublicMode);
  write_file(node_dir / kPermissionsXmlFile, xml, kPublicMode);
  write_file(node_dir / kPermissionsFile, sign_smime(xml, permissions_ca), kPublicMode);
}

NodeRecord make_node(const fs::path& dir, std::string_view node, std::string_view cabin,
                     const Authorities& cas, const Validity& certificate,
                     const Validity& permissions, const std::string& governance_p7s) {
  const KeyedCertificate identity = issue_certificate(cas.identity, node, cabin, certificate);
  const CertificateInfo info = read_certificate(identity.certificate_pem, node);
  const NodeRecord record{std::string(node), info.subject, info.serial, info.validity, permissions};
  const fs::path node_dir = dir / node;
  make_dir(node_dir, 0755);
  write_file(node_dir / kIdentityCaFile, cas.identity.certificate_pem, kPublicMode);
  write_file(node_dir / kPrivateKeyFile, identity.private_key_pem, kPrivateMode);
  write_file(node_dir / kCertificateFile, identity.certificate_pem, kPublicMode);
  write_permissions(node_dir, record, cas.permissions, governance_p7s);
  return record;
}

std::string sign_governance(const fs::path& dir, const KeyedCertificate& permissions_ca) {
  const std::string p7s = sign_smime(governance_xml(), permissions_ca);
  write_file(dir / kGovernanceXmlFile, governance_xml(), kPublicMode);
  write_file(dir / kGovernanceFile, p7s, kPublicMode);
  return p7s;
}

std::vector<std::string> node_names(const PkiIndex& index) {
  std::vector<std::string> names;
  for (const NodeRecord& n : index.nodes) names.push_back(n.node);
  return names;
}

std::vector<std::string> init_nodes(const InitOptions& o) {
  std::vector<std::string> nodes{std::string(kHubNode)};
  std::set<std::string> seen;
  for (const std::string& seat : o.seats) {
    if (!is_valid_seat_id(seat)) {
      throw PkiError("'" + seat + "' is not a seat id", ErrorKind::kBadInput);
    }
    if (!seen.insert(seat).second) {
      throw PkiError("seat " + seat + " is listed twice", ErrorKind::kBadInput);
    }
    nodes.push_back(seat_node(seat));
  }
  for (int i = 1; i <= o.crew; ++i) nodes.push_back("crew-" + std::to_string(i));
  for (int i = 1; i <= o.tech; ++i) nodes.push_back("tech-" + std::to_string(i));
  return nodes;
}

void check_init_options(const InitOptions& o) {
  if (!is_valid_cabin_name(o.cabin)) {
    throw PkiError("cabin name '" + o.cabin + "': 1..64 of A-Z a-z 0-9 . _ -",
                   ErrorKind::kBadInput);
  }
  if (o.crew < 0 || o.tech < 0) {
    throw PkiError("crew and tech counts must not be negative", ErrorKind::kBadInput);
  }
  check_days(o.cert_days, "certificate validity");
  check_days(o.permissions_days, "permissions validity");
  check_days(o.ca_days, "CA validity");
  if (o.cert_days > o.ca_days || o.permissions_days > o.ca_days) {
    throw PkiError("certificates and permissions must not outlive the CAs (" +
                       std::to_string(o.ca_days) + " days)",
                   ErrorKind::kBadInput);
  }
}

// The contents of `dir` made by a failed init, removed; `dir` itself too when init made it.
void remove_made(const fs::path& dir, bool made_dir) {
  std::error_code ec;
  if (made_dir) {
    fs::remove_all(dir, ec);
    return;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) fs::remove_all(e.path(), ec);
}

}  // namespace

PkiIndex read_index(const fs::path& pki_dir) {
  const fs::path path = pki_dir / kIndexFile;
  const std::string where = path.string();
  const nlohmann::json root =
      common::json_document<PkiError>(read_text(path), where, std::string(kIndexFormat));
  PkiIndex index;
  index.cabin = field<std::string>(root, "cabin", where);
  index.identity_ca = read_ca(field<nlohmann::json>(root, "identity_ca", where), where);
  const nlohmann::json permissions_ca = field<nlohmann::json>(root, "permissions_ca", where);
  index.permissions_ca = read_ca(permissions_ca, where);
  index.permissions_ca_generation = field<int>(permissions_ca, "generation", where);
  for (const nlohmann::json& n : field<nlohmann::json>(root, "nodes", where)) {
    NodeRecord record{field<std::string>(n, "node", where),
                      field<std::string>(n, "subject", where),
                      field<std::string>(n, "certificate_serial", where),
                      {time_field(n, "certificate_not_before", where),
                       time_field(n, "certificate_not_after", where)},
                      {time_field(n, "permissions_not_before", where),
                       time_field(n, "permissions_not_after", where)}};
    if (!node_kind(record.node)) throw PkiError(where + ": '" + record.node + "' is not a node");
    index.nodes.push_back(std::move(record));
  }
  return index;
}

PkiIndex init_pki(const fs::path& out, const InitOptions& options, TimePoint now) {
  check_init_options(options);
  const std::vector<std::string> nodes = init_nodes(options);
  std::error_code ec;
  const bool existed = fs::exists(out, ec);
  if (existed && !fs::is_empty(out, ec)) {
    throw PkiError(out.string() + ": not empty; cabin-pki init makes a new directory",
                   ErrorKind::kBadInput);
  }
  try {
    make_dir(out, 0755);
    make_dir(out / kCaDir, kCaDirMode);
    const Validity ca_validity = Validity::days_from(now, options.ca_days);
    const Authorities cas{make_authority(kIdentityCaName, options.cabin, ca_validity),
                          make_authority(permissions_ca_name(1), options.cabin, ca_validity)};
    write_ca(out, kIdentityCaCertFile, kIdentityCaKeyFile, cas.identity);
    write_ca(out, kPermissionsCaCertFile, kPermissionsCaKeyFile, cas.permissions);
    const std::string governance_p7s = sign_governance(out, cas.permissions);

    PkiIndex index{options.cabin, record_of(cas.identity), record_of(cas.permissions), 1, {}};
    const Validity certificate = Validity::days_from(now, options.cert_days);
    const Validity permissions = Validity::days_from(now, options.permissions_days);
    for (const std::string& node : nodes) {
      index.nodes.push_back(
          make_node(out, node, options.cabin, cas, certificate, permissions, governance_p7s));
    }
    write_index(out, index);
    return index;
  } catch (...) {
    remove_made(out, !existed);
    throw;
  }
}

NodeRecord add_node(const fs::path& pki_dir, const AddNodeOptions& options, TimePoint now) {
  if (!node_kind(options.node)) {
    throw PkiError("'" + options.node +
                       "' is not a node name (cabin-hub, seat-<id>, crew-<name>, tech-<name>)",
                   ErrorKind::kBadInput);
  }
  PkiIndex index = read_index(pki_dir);
  std::error_code ec;
  for (const NodeRecord& n : index.nodes) {
    if (n.node == options.node) {
      throw PkiError(options.node + " is already in " + (pki_dir / kIndexFile).string(),
                     ErrorKind::kBadInput);
    }
  }
  if (fs::exists(pki_dir / options.node, ec)) {
    throw PkiError((pki_dir / options.node).string() + ": already exists", ErrorKind::kBadInput);
  }
  Validity certificate;
  Validity permissions;
  if (options.valid_until) {
    const TimePoint until = whole_seconds(*options.valid_until);
    const TimePoint start =
        whole_seconds(now) < until ? whole_seconds(now) : until - std::chrono::days(1);
    certificate = permissions = {start, until};
  } else {
    check_days(options.cert_days, "certificate validity");
    check_days(options.permissions_days, "permissions validity");
    certificate = Validity::days_from(now, options.cert_days);
    permissions = Validity::days_from(now, options.permissions_days);
  }
  check_within(certificate, index.identity_ca, "a certificate");
  check_within(permissions, index.permissions_ca, "permissions");
  const Authorities cas = read_authorities(pki_dir);
  const std::string governance_p7s = read_text(pki_dir / kGovernanceFile);
  NodeRecord record =
      make_node(pki_dir, options.node, index.cabin, cas, certificate, permissions, governance_p7s);
  index.nodes.push_back(record);
  write_index(pki_dir, index);
  return record;
}

std::vector<std::string> retire_node(const fs::path& pki_dir, std::string_view node,
                                     TimePoint now) {
  PkiIndex index = read_index(pki_dir);
  const auto it = std::find_if(index.nodes.begin(), index.nodes.end(),
                               [&](const NodeRecord& n) { return n.node == node; });
  if (it == index.nodes.end()) {
    throw PkiError("no node " + std::string(node) + " in " + (pki_dir / kIndexFile).string(),
                   ErrorKind::kBadInput);
  }
  Authorities cas = read_authorities(pki_dir);
  const Validity& old = index.permissions_ca.validity;
  const int generation = index.permissions_ca_generation + 1;
  cas.permissions = make_authority(
      permissions_ca_name(generation), index.cabin,
      Validity{whole_seconds(now), whole_seconds(now) + (old.not_after - old.not_before)});
  // The new CA replaces the old one first (the old key is gone), then the index forgets the
  // node, then everything is signed again; a run stopped anywhere is finished by running again.
  write_ca(pki_dir, kPermissionsCaCertFile, kPermissionsCaKeyFile, cas.permissions);
  index.nodes.erase(it);
  index.permissions_ca = record_of(cas.permissions);
  index.permissions_ca_generation = generation;
  write_index(pki_dir, index);
  std::error_code ec;
  fs::remove_all(pki_dir / node, ec);
  if (ec) throw PkiError((pki_dir / node).string() + ": cannot remove: " + ec.message());
  const std::string governance_p7s = sign_governance(pki_dir, cas.permissions);
  for (const NodeRecord& n : index.nodes) {
    write_permissions(pki_dir / n.node, n, cas.permissions, governance_p7s);
  }
  return node_names(index);
}

std::vector<std::string> renew_permissions(const fs::path& pki_dir, int permissions_days,
                                           TimePoint now) {
  check_days(permissions_days, "permissions validity");
  PkiIndex index = read_index(pki_dir);
  const Authorities cas = read_authorities(pki_dir);
  const Validity permissions = Validity::days_from(now, permissions_days);
  check_within(permissions, index.permissions_ca, "permissions");
  const std::string governance_p7s = sign_governance(pki_dir, cas.permissions);
  for (NodeRecord& n : index.nodes) {
    n.permissions = permissions;
    write_permissions(pki_dir / n.node, n, cas.permissions, governance_p7s);
  }
  write_index(pki_dir, index);
  return node_names(index);
}

}  // namespace pki
