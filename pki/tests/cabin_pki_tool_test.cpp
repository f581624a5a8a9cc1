// The cabin-pki command line, its files cross-checked with the openssl command: certificates
// verify with `openssl verify`, the signed documents with `openssl smime -verify` (the way the
// DDS Security specification's examples are checked), subjects print as in the permissions.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pki/validity.hpp"
#include "test_support/child_process.hpp"

namespace {

namespace fs = std::filesystem;

struct Ran {
  int code;
  std::string output;
};

Ran run(std::vector<std::string> argv) {
  std::string out;
  const int code = test_support::run_tool(std::move(argv), &out);
  return {code, out};
}

Ran pki(std::vector<std::string> args) {
  args.insert(args.begin(), CABIN_PKI);
  return run(std::move(args));
}

Ran openssl(std::vector<std::string> args) {
  args.insert(args.begin(), OPENSSL_CLI);
  return run(std::move(args));
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::trunc) << text;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class CabinPkiTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test_support::unique_tmp_path("cabin-pki-tool-test");
    const Ran r = pki({"init", "--out", dir_, "--seats", "1A-2B", "--cabin", "D-ABCD"});
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "made 7 nodes")) << r.output;
  }
  void TearDown() override {
    fs::remove_all(dir_);
    for (const std::string& p : scratch_) fs::remove_all(p);
  }
  std::string node(const std::string& name, const std::string& file = "") const {
    return file.empty() ? dir_ + "/" + name : dir_ + "/" + name + "/" + file;
  }
  std::string scratch(const std::string& stem) {
    scratch_.push_back(test_support::unique_tmp_path(stem));
    return scratch_.back();
  }

  std::string dir_;
  std::vector<std::string> scratch_;
};

TEST_F(CabinPkiTool, CheckIsOkForEveryNode) {
  for (const char* n :
       {"cabin-hub", "seat-1A", "seat-1B", "seat-2A", "seat-2B", "crew-1", "tech-1"}) {
    const Ran r = pki({"check", node(n)});
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_EQ(r.output.rfind(std::string("ok: ") + n + " (certificate until ", 0), 0U) << r.output;
    EXPECT_TRUE(contains(r.output, ", permissions until ")) << r.output;
  }
}

TEST_F(CabinPkiTool, OpensslVerifiesTheCertificatesAndPrintsTheSubjectAsGranted) {
  const Ran v = openssl(
      {"verify", "-CAfile", node("seat-1A", "identity_ca.pem"), node("seat-1A", "cert.pem")});
  EXPECT_EQ(v.code, 0) << v.output;
  EXPECT_TRUE(contains(v.output, ": OK")) << v.output;
  const Ran s = openssl(
      {"x509", "-in", node("seat-1A", "cert.pem"), "-noout", "-subject", "-nameopt", "RFC2253"});
  EXPECT_EQ(s.output, "subject=CN=seat-1A,O=D-ABCD\n");
  EXPECT_TRUE(contains(test_support::read_file(node("seat-1A", "permissions.xml")),
                       "<subject_name>CN=seat-1A,O=D-ABCD</subject_name>"));
  const Ran text = openssl({"x509", "-in", node("seat-1A", "cert.pem"), "-noout", "-text"});
  EXPECT_TRUE(contains(text.output, "ecdsa-with-SHA256")) << text.output;
  EXPECT_TRUE(contains(text.output, "prime256v1")) << text.output;
  // The permissions CA does not issue identities.
  EXPECT_NE(openssl({"verify", "-CAfile", node("seat-1A", "permissions_ca.pem"),
                     node("seat-1A", "cert.pem")})
                .code,
            0);
}

TEST_F(CabinPkiTool, OpensslVerifiesTheSignedDocuments) {
  for (const char* doc : {"governance", "permissions"}) {
    SCOPED_TRACE(doc);
    const std::string out = scratch("cabin-pki-tool-test-smime");
    const Ran r =
        openssl({"smime", "-verify", "-text", "-in", node("seat-1A", std::string(doc) + ".p7s"),
                 "-CAfile", node("seat-1A", "permissions_ca.pem"), "-out", out});
    EXPECT_EQ(r.code, 0) << r.output;
    const std::string readable = std::string(doc) == "governance"
                                     ? test_support::read_file(dir_ + "/governance.xml")
                                     : test_support::read_file(node("seat-1A", "permissions.xml"));
    std::string verified = test_support::read_file(out);
    std::erase(verified, '\r');  // S/MIME text is CRLF; the readable copies are not
    EXPECT_EQ(verified, readable);
  }
}

TEST_F(CabinPkiTool, RetireRotatesThePermissionsCa) {
  const std::string old_p7s = scratch("cabin-pki-tool-test-old.p7s");
  fs::copy_file(node("seat-1B", "permissions.p7s"), old_p7s);
  const Ran r = pki({"retire", "--pki", dir_, "--seat", "1B"});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "CN=permissions-ca-2,O=D-ABCD")) << r.output;
  EXPECT_TRUE(contains(r.output, "redeploy these node directories from " + dir_ +
                                     " (6): cabin-hub seat-1A seat-2A seat-2B crew-1 tech-1"))
      << r.output;
  EXPECT_FALSE(fs::exists(node("seat-1B")));
  EXPECT_EQ(pki({"check", node("seat-1A")}).code, 0);
  const Ran old = openssl({"smime", "-verify", "-text", "-in", old_p7s, "-CAfile",
                           node("seat-1A", "permissions_ca.pem"), "-out", "/dev/null"});
  EXPECT_NE(old.code, 0) << old.output;
  EXPECT_EQ(pki({"retire", "--pki", dir_, "--node", "seat-1B"}).code, 2);
}

TEST_F(CabinPkiTool, AddNodeInThePastIssuesARefusedIdentityWithAWarning) {
  const std::string day = pki::format_date(pki::Clock::now() - std::chrono::days(30));
  const Ran r = pki({"add-node", "--pki", dir_, "--seat", "6A", "--valid-until", day});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "warning: seat-6A expired on " + day)) << r.output;
  const Ran c = pki({"check", node("seat-6A")});
  EXPECT_EQ(c.code, 3);
  EXPECT_EQ(c.output, "seat-6A/cert.pem: certificate expired on " + day + "\n");
  const Ran again = pki({"add-node", "--pki", dir_, "--node", "seat-6A"});
  EXPECT_EQ(again.code, 2) << again.output;
  const Ran crew = pki({"add-node", "--pki", dir_, "--node", "crew-purser"});
  EXPECT_EQ(crew.code, 0) << crew.output;
  EXPECT_EQ(pki({"check", node("crew-purser")}).code, 0);
}

TEST_F(CabinPkiTool, RenewAndCheckOfABrokenNode) {
  const Ran r = pki({"renew", "--pki", dir_, "--permissions-days", "7"});
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "renewed the permissions of 7 nodes")) << r.output;
  fs::remove(node("seat-2A", "key.pem"));
  const Ran c = pki({"check", node("seat-2A")});
  EXPECT_EQ(c.code, 3);
  EXPECT_EQ(c.output, "seat-2A/key.pem: missing\n");
}

TEST_F(CabinPkiTool, UsageErrorsExitWith2AndSayWhy) {
  const std::string fresh = scratch("cabin-pki-tool-test-fresh");
  Ran r = pki({"init", "--out", fresh});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "--seats RANGE or --seat-map FILE")) << r.output;
  r = pki({"init", "--out", fresh, "--seats", "1A-2L"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "'2L': the seat letter must be A..K")) << r.output;
  EXPECT_FALSE(fs::exists(fresh));
  r = pki({"init", "--out", dir_, "--seats", "1A"});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "not empty")) << r.output;
  const std::string map = scratch("cabin-pki-tool-test-seats.txt");
  write_text(map, "1A\n1B\n1A\n");
  r = pki({"init", "--out", fresh, "--seat-map", map});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, map + ":3: seat 1A is already on line 1")) << r.output;
  EXPECT_EQ(pki({"add-node", "--pki", dir_, "--node", "pilot-1"}).code, 2);
  EXPECT_EQ(pki({"add-node", "--pki", dir_, "--seat", "6A", "--valid-until", "yesterday"}).code, 2);
  EXPECT_EQ(pki({"frobnicate"}).code, 2);
}

TEST_F(CabinPkiTool, AnInitFromASeatMap) {
  const std::string map = scratch("cabin-pki-tool-test-seats.txt");
  write_text(map, "# row 1\n1A\n1C\n\n3K  # last\n");
  const std::string out = scratch("cabin-pki-tool-test-map");
  const Ran r = pki({"init", "--out", out, "--seat-map", map, "--crew", "0", "--tech", "2"});
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* n : {"cabin-hub", "seat-1A", "seat-1C", "seat-3K", "tech-1", "tech-2"}) {
    EXPECT_EQ(pki({"check", out + "/" + n}).code, 0) << n;
  }
  EXPECT_FALSE(fs::exists(out + "/crew-1"));
}

TEST_F(CabinPkiTool, HelpListsTheExitCodes) {
  const Ran r = pki({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_TRUE(contains(r.output, "Exit codes: 0 ok; 1 failed")) << r.output;
}

}  // namespace
