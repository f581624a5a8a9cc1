// The PKI directory on real files (a fresh one under /tmp per test): what init makes, what the
// node check catches, and adding, retiring and renewing nodes.
#include "pki/pki_dir.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "pki/authority.hpp"
#include "pki/error.hpp"
#include "pki/names.hpp"
#include "pki/node_check.hpp"
#include "pki/signing.hpp"
#include "test_support/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using std::chrono::days;

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return st.st_mode & 07777;
}

std::set<std::string> names_in(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    names.insert(e.path().filename().string());
  }
  return names;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::trunc) << text;
}

class PkiDir : public ::testing::Test {
 protected:
  void SetUp() override {
    ::setenv("TZ", "UTC", 1);  // permissions times are read in local time, as Fast DDS does
    ::tzset();
    dir_ = test_support::unique_tmp_path("pki-dir-test");
    pki::InitOptions o;
    o.seats = pki::parse_seat_range("1A-2B");
    index_ = pki::init_pki(dir_, o, now_);
  }
  void TearDown() override {
    fs::remove_all(dir_);
    if (!other_.empty()) fs::remove_all(other_);
  }

  // A second, unrelated cabin PKI (same cabin name, other keys).
  fs::path other_pki() {
    other_ = test_support::unique_tmp_path("pki-dir-test-other");
    pki::InitOptions o;
    o.seats = {"1A"};
    pki::init_pki(other_, o, now_);
    return other_;
  }

  std::string check(const std::string& node, pki::TimePoint at) const {
    return pki::check_node(dir_ / node, at);
  }
  std::string check(const std::string& node) const { return check(node, now_); }

  fs::path dir_;
  fs::path other_;
  pki::TimePoint now_ = pki::whole_seconds(pki::Clock::now());
  pki::PkiIndex index_;
};

const std::vector<std::string> kNodes = {"cabin-hub", "seat-1A", "seat-1B", "seat-2A",
                                         "seat-2B",   "crew-1",  "tech-1"};

TEST_F(PkiDir, InitMakesTheCasTheGovernanceAndEveryNodesFiles) {
  std::set<std::string> expected(kNodes.begin(), kNodes.end());
  expected.insert({"ca", "governance.xml", "governance.p7s", "nodes.json"});
  EXPECT_EQ(names_in(dir_), expected);
  EXPECT_EQ(names_in(dir_ / "ca"),
            (std::set<std::string>{"identity_ca.pem", "identity_ca.key", "permissions_ca.pem",
                                   "permissions_ca.key"}));
  EXPECT_EQ(mode_of(dir_ / "ca"), 0700U);
  EXPECT_EQ(mode_of(dir_ / "ca" / "identity_ca.key"), 0600U);
  EXPECT_EQ(mode_of(dir_ / "ca" / "permissions_ca.key"), 0600U);
  const std::set<std::string> node_files(pki::kNodeDirFiles.begin(), pki::kNodeDirFiles.end());
  for (const std::string& node : kNodes) {
    SCOPED_TRACE(node);
    EXPECT_EQ(names_in(dir_ / node), node_files);
    EXPECT_EQ(mode_of(dir_ / node / "key.pem"), 0600U);
    EXPECT_EQ(mode_of(dir_ / node / "cert.pem"), 0644U);
    EXPECT_EQ(check(node), "");
    EXPECT_EQ(pki::node_name(dir_ / node), node);
  }
  EXPECT_EQ(test_support::read_file(dir_ / "cabin-hub" / "identity_ca.pem"),
            test_support::read_file(dir_ / "ca" / "identity_ca.pem"));
  EXPECT_EQ(test_support::read_file(dir_ / "seat-1A" / "governance.p7s"),
            test_support::read_file(dir_ / "governance.p7s"));
}

TEST_F(PkiDir, NodesJsonListsEveryNodeWithWhatExpiresWhen) {
  const nlohmann::json j = nlohmann::json::parse(test_support::read_file(dir_ / "nodes.json"));
  EXPECT_EQ(j["format"], "cabin-pki-nodes");
  EXPECT_EQ(j["cabin"], "cabin");
  EXPECT_EQ(j["permissions_ca"]["subject"], "CN=permissions-ca-1,O=cabin");
  EXPECT_EQ(j["permissions_ca"]["generation"], 1);
  ASSERT_EQ(j["nodes"].size(), kNodes.size());
  for (std::size_t i = 0; i < kNodes.size(); ++i) {
    const nlohmann::json& n = j["nodes"][i];
    SCOPED_TRACE(kNodes[i]);
    EXPECT_EQ(n["node"], kNodes[i]);
    const pki::CertificateInfo cert =
        pki::read_certificate(test_support::read_file(dir_ / kNodes[i] / "cert.pem"), "cert.pem");
    EXPECT_EQ(n["certificate_serial"], cert.serial);
    EXPECT_EQ(n["subject"], cert.subject);
    EXPECT_EQ(n["certificate_not_after"], pki::format_utc(now_ + days(730)));
    EXPECT_EQ(n["permissions_not_after"], pki::format_utc(now_ + days(30)));
  }
  const pki::PkiIndex index = pki::read_index(dir_);
  EXPECT_EQ(index.nodes.size(), kNodes.size());
  EXPECT_EQ(index.nodes[1].permissions.not_before, now_);
}

TEST_F(PkiDir, InitRefusesANonEmptyDirectoryAndBadOptions) {
  const auto kind_of = [](auto f) {
    try {
      f();
    } catch (const pki::PkiError& e) {
      return e.kind();
    }
    return pki::ErrorKind::kFailed;  // not reached when it throws as it should
  };
  pki::InitOptions o;
  o.seats = {"1A"};
  EXPECT_EQ(kind_of([&] { pki::init_pki(dir_, o, now_); }), pki::ErrorKind::kBadInput);
  EXPECT_TRUE(fs::exists(dir_ / "nodes.json"));  // left as it was

  const fs::path fresh = test_support::unique_tmp_path("pki-dir-test-fresh");
  o.cabin = "a,b";
  EXPECT_EQ(kind_of([&] { pki::init_pki(fresh, o, now_); }), pki::ErrorKind::kBadInput);
  o.cabin = "cabin";
  o.cert_days = 4000;
  EXPECT_EQ(kind_of([&] { pki::init_pki(fresh, o, now_); }), pki::ErrorKind::kBadInput);
  o.cert_days = 730;
  o.seats = {"1A", "1A"};
  EXPECT_EQ(kind_of([&] { pki::init_pki(fresh, o, now_); }), pki::ErrorKind::kBadInput);
  EXPECT_FALSE(fs::exists(fresh));
}

TEST_F(PkiDir, CheckNamesAMissingFile) {
  fs::remove(dir_ / "seat-1A" / "governance.p7s");
  EXPECT_EQ(check("seat-1A"), "seat-1A/governance.p7s: missing");
  EXPECT_EQ(pki::check_node(dir_ / "seat-1A/", now_), "seat-1A/governance.p7s: missing");
  EXPECT_EQ(pki::check_node(dir_ / "no-such-node", now_), "no-such-node/identity_ca.pem: missing");
}

TEST_F(PkiDir, CheckCatchesACorruptCertificate) {
  write(dir_ / "seat-1A" / "cert.pem", "-----BEGIN CERTIFICATE-----\nAAAA\n");
  EXPECT_EQ(check("seat-1A"), "seat-1A/cert.pem: not a PEM certificate");
  EXPECT_EQ(pki::node_name(dir_ / "seat-1A"), "");
}

TEST_F(PkiDir, CheckCatchesTheKeyOfAnotherNode) {
  fs::copy_file(dir_ / "seat-1B" / "key.pem", dir_ / "seat-1A" / "key.pem",
                fs::copy_options::overwrite_existing);
  EXPECT_EQ(check("seat-1A"),
            "seat-1A/key.pem: not the private key of cert.pem (CN=seat-1A,O=cabin)");
}

TEST_F(PkiDir, CheckCatchesAKeyReadableByOthers) {
  fs::permissions(dir_ / "seat-1A" / "key.pem", fs::perms::group_read | fs::perms::others_read,
                  fs::perm_options::add);
  EXPECT_EQ(check("seat-1A"),
            "seat-1A/key.pem: readable by group or others (mode 0644, want 0600)");
}

TEST_F(PkiDir, CheckCatchesACertificateFromAForeignCa) {
  const fs::path other = other_pki();
  for (const char* file : {"cert.pem", "key.pem"}) {
    fs::copy_file(other / "seat-1A" / file, dir_ / "seat-1A" / file,
                  fs::copy_options::overwrite_existing);
  }
  const std::string problem = check("seat-1A");
  EXPECT_EQ(problem.rfind("seat-1A/cert.pem: not issued by CN=identity-ca,O=cabin", 0), 0U)
      << problem;
}

TEST_F(PkiDir, CheckCatchesAnExpiredCertificate) {
  pki::AddNodeOptions o;
  o.node = "seat-9A";
  o.valid_until = pki::parse_valid_until(pki::format_date(now_ - days(3)));
  const pki::NodeRecord r = pki::add_node(dir_, o, now_);
  EXPECT_EQ(r.certificate.not_after, *o.valid_until);
  EXPECT_EQ(check("seat-9A"),
            "seat-9A/cert.pem: certificate expired on " + pki::format_date(now_ - days(3)));
}

TEST_F(PkiDir, CheckCatchesExpiredPermissions) {
  EXPECT_EQ(check("seat-1A", now_ + days(31)),
            "seat-1A/permissions.p7s: permissions expired on " + pki::format_date(now_ + days(30)));
  // Before init, nothing was valid yet; the CA is named first.
  EXPECT_EQ(check("seat-1A", now_ - std::chrono::seconds(1)),
            "seat-1A/identity_ca.pem: certificate is not valid before " + pki::format_date(now_));
}

TEST_F(PkiDir, CheckCatchesThePermissionsOfAnotherNode) {
  for (const char* file : {"permissions.p7s", "permissions.xml"}) {
    fs::copy_file(dir_ / "seat-1B" / file, dir_ / "seat-1A" / file,
                  fs::copy_options::overwrite_existing);
  }
  EXPECT_EQ(check("seat-1A"),
            "seat-1A/permissions.p7s: no grant for CN=seat-1A,O=cabin of cert.pem (it grants "
            "CN=seat-1B,O=cabin)");
}

TEST_F(PkiDir, CheckCatchesDocumentsSignedByAnotherPermissionsCa) {
  const fs::path other = other_pki();
  fs::copy_file(other / "seat-1A" / "governance.p7s", dir_ / "seat-1A" / "governance.p7s",
                fs::copy_options::overwrite_existing);
  const std::string problem = check("seat-1A");
  EXPECT_EQ(problem.rfind("seat-1A/governance.p7s: signature does not verify", 0), 0U) << problem;
}

TEST_F(PkiDir, CheckCatchesAReadableCopyThatIsNotWhatIsSigned) {
  std::string xml = test_support::read_file(dir_ / "seat-1A" / "permissions.xml");
  xml.replace(xml.find("seat-1A</partition>"), 7, "seat-1B");
  write(dir_ / "seat-1A" / "permissions.xml", xml);
  EXPECT_EQ(check("seat-1A"),
            "seat-1A/permissions.xml: differs from the text permissions.p7s signs");
}

TEST_F(PkiDir, AddNodeIssuesFromTheExistingCas) {
  const pki::NodeRecord r = pki::add_node(dir_, {.node = "seat-6A"}, now_);
  EXPECT_EQ(r.subject, "CN=seat-6A,O=cabin");
  EXPECT_EQ(check("seat-6A"), "");
  EXPECT_EQ(pki::read_index(dir_).nodes.back().node, "seat-6A");
  EXPECT_EQ(pki::read_index(dir_).nodes.back().certificate_serial, r.certificate_serial);
  EXPECT_THROW(pki::add_node(dir_, {.node = "seat-6A"}, now_), pki::PkiError);
  EXPECT_THROW(pki::add_node(dir_, {.node = "seat-6a"}, now_), pki::PkiError);
  pki::AddNodeOptions too_long{.node = "seat-7A"};
  too_long.valid_until = now_ + days(4000);
  EXPECT_THROW(pki::add_node(dir_, too_long, now_), pki::PkiError);
}

TEST_F(PkiDir, RetireReplacesThePermissionsCaAndResignsEveryoneElse) {
  const std::string old_permissions = test_support::read_file(dir_ / "seat-1B" / "permissions.p7s");
  const std::string old_ca = test_support::read_file(dir_ / "ca" / "permissions_ca.pem");
  const std::vector<std::string> redeploy = pki::retire_node(dir_, "seat-1B", now_);

  std::vector<std::string> remaining = kNodes;
  std::erase(remaining, "seat-1B");
  EXPECT_EQ(redeploy, remaining);
  EXPECT_FALSE(fs::exists(dir_ / "seat-1B"));
  const pki::PkiIndex index = pki::read_index(dir_);
  EXPECT_EQ(index.permissions_ca_generation, 2);
  EXPECT_EQ(index.permissions_ca.subject, "CN=permissions-ca-2,O=cabin");
  EXPECT_EQ(index.nodes.size(), remaining.size());
  const std::string new_ca = test_support::read_file(dir_ / "ca" / "permissions_ca.pem");
  EXPECT_NE(new_ca, old_ca);
  for (const std::string& node : remaining) {
    SCOPED_TRACE(node);
    EXPECT_EQ(check(node), "");
    EXPECT_EQ(test_support::read_file(dir_ / node / "permissions_ca.pem"), new_ca);
  }
  // The retired node's permissions, as deployed on it, are no longer accepted anywhere.
  EXPECT_FALSE(pki::verify_smime(old_permissions, new_ca, now_).ok());
  EXPECT_TRUE(pki::verify_smime(old_permissions, old_ca, now_).ok());
  // The others keep their validity; their identities are untouched.
  EXPECT_EQ(index.nodes[0].permissions.not_after, now_ + days(30));
  EXPECT_EQ(index.nodes[0].certificate_serial, index_.nodes[0].certificate_serial);
  EXPECT_THROW(pki::retire_node(dir_, "seat-1B", now_), pki::PkiError);
}

TEST_F(PkiDir, RenewGivesEveryNodeAFreshValidity) {
  const pki::TimePoint later = now_ + days(20);
  EXPECT_NE(check("seat-1A", now_ + days(31)), "");
  const std::vector<std::string> renewed = pki::renew_permissions(dir_, 30, later);
  EXPECT_EQ(renewed, kNodes);
  for (const std::string& node : kNodes) {
    SCOPED_TRACE(node);
    EXPECT_EQ(check(node, now_ + days(31)), "");
    EXPECT_NE(check(node, later + days(31)), "");
  }
  const pki::PkiIndex index = pki::read_index(dir_);
  EXPECT_EQ(index.nodes[0].permissions.not_before, later);
  EXPECT_EQ(index.nodes[0].permissions.not_after, later + days(30));
  const std::optional<pki::NodeValidity> v = pki::node_validity(dir_ / "seat-1A");
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->node, "seat-1A");
  EXPECT_EQ(v->permissions_not_after, later + days(30));
  EXPECT_EQ(v->certificate_not_after, now_ + days(730));
}

}  // namespace
