// The CAs and the certificates they issue, S/MIME signing as Fast DDS 2.9 verifies it, and the
// governance and permissions documents.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <time.h>
#include <tinyxml2.h>

#include <chrono>
#include <string>
#include <vector>

#include "pki/authority.hpp"
#include "pki/documents.hpp"
#include "pki/error.hpp"
#include "pki/signing.hpp"

namespace {

using std::chrono::days;

// The permissions XML is read in local time, as Fast DDS does: these tests run in UTC.
class InUtc : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* tz = std::getenv("TZ");
    saved_tz_ = tz != nullptr ? std::optional<std::string>(tz) : std::nullopt;
    set_tz("UTC");
  }
  void TearDown() override {
    if (saved_tz_) {
      set_tz(saved_tz_->c_str());
    } else {
      ::unsetenv("TZ");
      ::tzset();
    }
  }
  static void set_tz(const char* tz) {
    ::setenv("TZ", tz, 1);
    ::tzset();
  }

  const pki::TimePoint now_ = pki::whole_seconds(pki::Clock::now());
  const pki::Validity ten_years_ = pki::Validity::days_from(now_, 3650);

 private:
  std::optional<std::string> saved_tz_;
};

using Authority = InUtc;
using Signing = InUtc;
using Documents = InUtc;

TEST_F(Authority, SubjectsAreRfc2253WithTheCommonNameFirst) {
  const pki::KeyedCertificate ca = pki::make_authority("identity-ca", "cabin", ten_years_);
  const pki::CertificateInfo ca_info = pki::read_certificate(ca.certificate_pem, "ca");
  EXPECT_EQ(ca_info.subject, "CN=identity-ca,O=cabin");
  EXPECT_EQ(ca_info.issuer, ca_info.subject);
  EXPECT_EQ(ca_info.validity.not_before, ten_years_.not_before);
  EXPECT_EQ(ca_info.validity.not_after, ten_years_.not_after);

  const pki::Validity two_years = pki::Validity::days_from(now_, 730);
  const pki::KeyedCertificate seat = pki::issue_certificate(ca, "seat-1A", "cabin", two_years);
  const pki::CertificateInfo info = pki::read_certificate(seat.certificate_pem, "seat");
  EXPECT_EQ(info.subject, "CN=seat-1A,O=cabin");
  EXPECT_EQ(info.subject, pki::subject_name("seat-1A", "cabin"));
  EXPECT_EQ(info.common_name, "seat-1A");
  EXPECT_EQ(info.issuer, "CN=identity-ca,O=cabin");
  EXPECT_EQ(info.validity.not_after, two_years.not_after);
  EXPECT_EQ(info.serial.size(), 32U);  // 127 random bits, the top one set
  EXPECT_NE(info.serial,
            pki::read_certificate(
                pki::issue_certificate(ca, "seat-1A", "cabin", two_years).certificate_pem, "again")
                .serial);
}

TEST_F(Authority, VerificationSaysWhatIsWrong) {
  // The CA from ten days ago, so that it is valid when its certificate is not yet.
  const pki::KeyedCertificate ca =
      pki::make_authority("identity-ca", "cabin", pki::Validity::days_from(now_ - days(10), 3650));
  const pki::KeyedCertificate other = pki::make_authority("identity-ca", "cabin", ten_years_);
  const pki::Validity v = pki::Validity::days_from(now_, 730);
  const pki::KeyedCertificate seat = pki::issue_certificate(ca, "seat-1A", "cabin", v);

  EXPECT_EQ(pki::verify_certificate(seat.certificate_pem, ca.certificate_pem, now_), "");
  EXPECT_EQ(pki::verify_certificate(seat.certificate_pem, ca.certificate_pem, now_ + days(731)),
            "certificate expired on " + pki::format_date(v.not_after));
  EXPECT_EQ(pki::verify_certificate(seat.certificate_pem, ca.certificate_pem, now_ - days(1)),
            "certificate is not valid before " + pki::format_date(v.not_before));
  // Same CA name, another key: the signature gives it away.
  EXPECT_NE(pki::verify_certificate(seat.certificate_pem, other.certificate_pem, now_)
                .find("not issued by CN=identity-ca,O=cabin"),
            std::string::npos);
  EXPECT_EQ(pki::verify_certificate(seat.certificate_pem, ca.certificate_pem, now_ - days(11)),
            "its CA's certificate is not valid before " + pki::format_date(now_ - days(10)));
  EXPECT_EQ(pki::verify_certificate("junk", ca.certificate_pem, now_), "not a PEM certificate");
  EXPECT_EQ(pki::verify_certificate(seat.certificate_pem, "junk", now_),
            "the CA file holds no certificate");
}

TEST_F(Authority, KeysMatchTheirOwnCertificateOnly) {
  const pki::KeyedCertificate ca = pki::make_authority("identity-ca", "cabin", ten_years_);
  const pki::KeyedCertificate a = pki::issue_certificate(ca, "seat-1A", "cabin", ten_years_);
  const pki::KeyedCertificate b = pki::issue_certificate(ca, "seat-1B", "cabin", ten_years_);
  EXPECT_TRUE(pki::key_matches(a.certificate_pem, a.private_key_pem));
  EXPECT_FALSE(pki::key_matches(a.certificate_pem, b.private_key_pem));
  EXPECT_FALSE(pki::key_matches(a.certificate_pem, "junk"));
  EXPECT_NE(a.private_key_pem.find("-----BEGIN PRIVATE KEY-----"), std::string::npos);
}

TEST_F(Authority, ABadCaIsAFailureNamingNothingSecret) {
  EXPECT_THROW(pki::issue_certificate({"junk", "junk"}, "seat-1A", "cabin", ten_years_),
               pki::PkiError);
  try {
    pki::read_certificate("junk", "seat-1A/cert.pem");
    FAIL();
  } catch (const pki::PkiError& e) {
    EXPECT_STREQ(e.what(), "seat-1A/cert.pem: not a PEM certificate");
  }
}

TEST_F(Signing, IsClearSignedSmimeThatVerifiesAgainstTheSigner) {
  const pki::KeyedCertificate ca = pki::make_authority("permissions-ca-1", "cabin", ten_years_);
  const std::string text = pki::governance_xml();
  const std::string p7s = pki::sign_smime(text, ca);
  EXPECT_EQ(p7s.rfind("MIME-Version: 1.0", 0), 0U);
  EXPECT_NE(p7s.find("Content-Type: multipart/signed"), std::string::npos);
  EXPECT_NE(p7s.find("Content-Type: text/plain"), std::string::npos);
  EXPECT_NE(p7s.find("<topic_expression>*</topic_expression>"), std::string::npos);

  const pki::Verified v = pki::verify_smime(p7s, ca.certificate_pem, now_);
  EXPECT_TRUE(v.ok()) << v.problem;
  EXPECT_EQ(v.text, text);
}

TEST_F(Signing, RefusesAnotherCaATamperedTextAndAnExpiredSigner) {
  const pki::KeyedCertificate ca = pki::make_authority("permissions-ca-1", "cabin", ten_years_);
  const pki::KeyedCertificate other = pki::make_authority("permissions-ca-1", "cabin", ten_years_);
  std::string p7s = pki::sign_smime(pki::governance_xml(), ca);
  EXPECT_FALSE(pki::verify_smime(p7s, other.certificate_pem, now_).ok());
  EXPECT_FALSE(pki::verify_smime(p7s, ca.certificate_pem, now_ + days(3651)).ok());
  EXPECT_EQ(pki::verify_smime("junk", ca.certificate_pem, now_).problem, "not S/MIME signed data");
  const std::size_t at = p7s.find("<data_protection_kind>ENCRYPT");
  ASSERT_NE(at, std::string::npos);
  p7s.replace(at, 29, "<data_protection_kind>NONE...");
  const pki::Verified tampered = pki::verify_smime(p7s, ca.certificate_pem, now_);
  EXPECT_FALSE(tampered.ok());
  EXPECT_NE(tampered.problem.find("signature does not verify"), std::string::npos);
}

// The text of every <tag> under `parent`, in order.
std::vector<std::string> texts(const tinyxml2::XMLElement* parent, const char* tag) {
  std::vector<std::string> out;
  for (const tinyxml2::XMLElement* e = parent->FirstChildElement(tag); e != nullptr;
       e = e->NextSiblingElement(tag)) {
    out.emplace_back(e->GetText() != nullptr ? e->GetText() : "");
  }
  return out;
}

struct Criteria {
  std::vector<std::string> topics;
  std::vector<std::string> partitions;
  bool operator==(const Criteria&) const = default;
};
struct Rule {
  std::vector<Criteria> publish;
  std::vector<Criteria> subscribe;
};

// The allow rules of the one grant in `xml`, and that its default is DENY.
std::vector<Rule> rules(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS);
  const tinyxml2::XMLElement* grant =
      doc.RootElement()->FirstChildElement("permissions")->FirstChildElement("grant");
  EXPECT_EQ(texts(grant, "default"), std::vector<std::string>{"DENY"});
  EXPECT_EQ(grant->FirstChildElement("deny_rule"), nullptr);
  std::vector<Rule> out;
  for (const tinyxml2::XMLElement* r = grant->FirstChildElement("allow_rule"); r != nullptr;
       r = r->NextSiblingElement("allow_rule")) {
    const tinyxml2::XMLElement* range = r->FirstChildElement("domains")->FirstChildElement();
    EXPECT_EQ(texts(range, "min"), std::vector<std::string>{"0"});
    EXPECT_EQ(texts(range, "max"), std::vector<std::string>{"232"});
    Rule rule;
    for (const char* kind : {"publish", "subscribe"}) {
      for (const tinyxml2::XMLElement* c = r->FirstChildElement(kind); c != nullptr;
           c = c->NextSiblingElement(kind)) {
        Criteria criteria{texts(c->FirstChildElement("topics"), "topic"),
                          texts(c->FirstChildElement("partitions"), "partition")};
        (std::string(kind) == "publish" ? rule.publish : rule.subscribe).push_back(criteria);
      }
    }
    out.push_back(rule);
  }
  return out;
}

template <std::size_t N>
std::vector<std::string> strings(const std::array<std::string_view, N>& topics) {
  return {topics.begin(), topics.end()};
}

TEST_F(Documents, GovernanceIsTheCabinsOneRule) {
  const std::string xml = pki::governance_xml();
  EXPECT_NO_THROW(pki::check_governance_xml(xml, "governance.xml"));
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(xml.c_str()), tinyxml2::XML_SUCCESS);
  const tinyxml2::XMLElement* rule =
      doc.RootElement()->FirstChildElement("domain_access_rules")->FirstChildElement("domain_rule");
  ASSERT_NE(rule, nullptr);
  EXPECT_EQ(rule->NextSiblingElement("domain_rule"), nullptr);
  const auto value = [](const tinyxml2::XMLElement* e, const char* tag) {
    return std::string(e->FirstChildElement(tag)->GetText());
  };
  EXPECT_EQ(value(rule->FirstChildElement("domains")->FirstChildElement("id_range"), "max"), "232");
  EXPECT_EQ(value(rule, "allow_unauthenticated_participants"), "false");
  EXPECT_EQ(value(rule, "enable_join_access_control"), "true");
  EXPECT_EQ(value(rule, "discovery_protection_kind"), "ENCRYPT");
  EXPECT_EQ(value(rule, "liveliness_protection_kind"), "ENCRYPT");
  EXPECT_EQ(value(rule, "rtps_protection_kind"), "NONE");
  const tinyxml2::XMLElement* topic =
      rule->FirstChildElement("topic_access_rules")->FirstChildElement("topic_rule");
  EXPECT_EQ(value(topic, "topic_expression"), "*");
  EXPECT_EQ(value(topic, "enable_discovery_protection"), "true");
  EXPECT_EQ(value(topic, "enable_liveliness_protection"), "true");
  EXPECT_EQ(value(topic, "enable_read_access_control"), "true");
  EXPECT_EQ(value(topic, "enable_write_access_control"), "true");
  EXPECT_EQ(value(topic, "metadata_protection_kind"), "SIGN");
  EXPECT_EQ(value(topic, "data_protection_kind"), "ENCRYPT");
  EXPECT_EQ(topic->NextSiblingElement("topic_rule"), nullptr);
}

TEST_F(Documents, TheHubPublishesInHubAndReadsEverySeat) {
  const std::vector<Rule> r =
      rules(pki::permissions_xml("cabin-hub", "CN=cabin-hub,O=cabin", ten_years_));
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].publish, (std::vector<Criteria>{{strings(pki::kHubTopics), {"hub"}}}));
  EXPECT_EQ(r[0].subscribe, (std::vector<Criteria>{{strings(pki::kSeatTopics), {"seat-*"}}}));
}

TEST_F(Documents, ASeatPublishesInItsOwnPartitionOnly) {
  const std::vector<Rule> r =
      rules(pki::permissions_xml("seat-12C", "CN=seat-12C,O=cabin", ten_years_));
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].publish, (std::vector<Criteria>{{strings(pki::kSeatTopics), {"seat-12C"}}}));
  EXPECT_EQ(r[0].subscribe, (std::vector<Criteria>{{strings(pki::kHubTopics), {"hub"}}}));
}

TEST_F(Documents, CrewReadsStateStatusAndMapsAndPublishesNothing) {
  const std::vector<Rule> r =
      rules(pki::permissions_xml("crew-1", "CN=crew-1,O=cabin", ten_years_));
  // One rule, both partitions: a display's readers subscribe in both (proto::Role::kObserver).
  ASSERT_EQ(r.size(), 1U);
  EXPECT_TRUE(r[0].publish.empty());
  EXPECT_EQ(
      r[0].subscribe,
      (std::vector<Criteria>{{{"cabin/v2/cabin_state", "cabin/v2/seat_status", "cabin/v2/seat_map"},
                              {"hub", "seat-*"}}}));
}

TEST_F(Documents, TechReadsEveryTopicAndPublishesNothing) {
  const std::vector<Rule> r =
      rules(pki::permissions_xml("tech-1", "CN=tech-1,O=cabin", ten_years_));
  ASSERT_EQ(r.size(), 1U);
  std::vector<std::string> every = strings(pki::kHubTopics);
  for (const std::string& t : strings(pki::kSeatTopics)) every.push_back(t);
  EXPECT_TRUE(r[0].publish.empty());
  EXPECT_EQ(r[0].subscribe, (std::vector<Criteria>{{every, {"hub", "seat-*"}}}));
}

TEST_F(Documents, GrantsReadBackWithTheirSubjectAndValidity) {
  const pki::Validity v = pki::Validity::days_from(now_, 30);
  const std::string xml = pki::permissions_xml("seat-1A", "CN=seat-1A,O=cabin", v);
  const std::vector<pki::GrantSummary> grants = pki::read_grants(xml, "permissions.xml");
  ASSERT_EQ(grants.size(), 1U);
  EXPECT_EQ(grants[0].name, "seat-1A");
  EXPECT_EQ(grants[0].subject, "CN=seat-1A,O=cabin");
  EXPECT_EQ(grants[0].validity.not_before, v.not_before);
  EXPECT_EQ(grants[0].validity.not_after, v.not_after);
  EXPECT_THROW(pki::read_grants("<dds/>", "p.xml"), pki::PkiError);
  EXPECT_THROW(pki::read_grants("not xml", "p.xml"), pki::PkiError);
  EXPECT_THROW(pki::check_governance_xml(xml, "g.xml"), pki::PkiError);
  EXPECT_THROW(pki::permissions_xml("hub", "CN=hub,O=cabin", v), pki::PkiError);
}

TEST_F(Documents, PermissionsTimesAreLocalTimeAsFastDdsReadsThem) {
  const pki::TimePoint utc = pki::parse_utc("2026-01-01T00:00:00Z");
  EXPECT_EQ(pki::read_permissions_time("2026-01-01T00:00:00"), utc);
  set_tz("EST5");  // five hours behind UTC, no daylight saving
  EXPECT_EQ(pki::read_permissions_time("2026-01-01T00:00:00"), utc + std::chrono::hours(5));
}

TEST_F(Documents, SubjectsCompareAsFastDdsComparesThem) {
  EXPECT_TRUE(pki::same_subject("CN=seat-1A,O=cabin", "CN=seat-1A,O=cabin"));
  EXPECT_TRUE(pki::same_subject(" CN=seat-1A , O=cabin", "CN=seat-1A,O=cabin"));
  EXPECT_FALSE(pki::same_subject("O=cabin,CN=seat-1A", "CN=seat-1A,O=cabin"));  // order counts
  EXPECT_FALSE(pki::same_subject("CN=seat-1a,O=cabin", "CN=seat-1A,O=cabin"));  // so does case
  EXPECT_FALSE(pki::same_subject("CN=seat-1A", "CN=seat-1A,O=cabin"));
  EXPECT_FALSE(pki::same_subject("CN=seat-1A,O=cabin,C=DE", "CN=seat-1A,O=cabin"));
  EXPECT_FALSE(pki::same_subject("/O=cabin/CN=seat-1A", "CN=seat-1A,O=cabin"));
}

}  // namespace
