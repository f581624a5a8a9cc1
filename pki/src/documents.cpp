#include "pki/documents.hpp"

#include <tinyxml2.h>

#include <cstring>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "pki/error.hpp"
#include "pki/names.hpp"
#include "proto/roles.hpp"

namespace pki {
namespace {

using Topics = std::vector<std::string_view>;
using Partitions = std::vector<std::string>;

struct Criteria {
  Topics topics;
  Partitions partitions;
};

struct AllowRule {
  std::vector<Criteria> publish;
  std::vector<Criteria> subscribe;
};

template <std::size_t N>
Topics all(const std::array<std::string_view, N>& topics) {
  return Topics(topics.begin(), topics.end());
}

AllowRule publishing(Topics topics, Partitions partitions) {
  return {{{std::move(topics), std::move(partitions)}}, {}};
}
AllowRule subscribing(Topics topics, Partitions partitions) {
  return {{}, {{std::move(topics), std::move(partitions)}}};
}

std::vector<AllowRule> rules_of(std::string_view node) {
  const std::string hub(proto::kHubPartition);
  const std::string any_seat(proto::kAnySeatPartition);
  switch (*node_kind(node)) {
    case NodeKind::kHub: {
      AllowRule rule = publishing(all(kHubTopics), {hub});
      rule.subscribe = subscribing(all(kSeatTopics), {any_seat}).subscribe;
      return {rule};
    }
    case NodeKind::kSeat: {
      AllowRule rule = publishing(all(kSeatTopics), {proto::seat_partition(seat_of_node(node))});
      rule.subscribe = subscribing(all(kHubTopics), {hub}).subscribe;
      return {rule};
    }
    case NodeKind::kCrew:
      // One rule with both partitions: a display's readers (proto::Role::kObserver) subscribe
      // in "hub" and "seat-*" alike, and Fast DDS refuses a reader any of whose partitions its
      // rule lacks. Only the hub writes in "hub" and only seats write seat topics; the adapter
      // still refuses a seat sample from outside its seat's partition.
      return {subscribing({"cabin/v2/cabin_state", "cabin/v2/seat_status", "cabin/v2/seat_map"},
                          {hub, any_seat})};
    case NodeKind::kTech: {
      Topics every = all(kHubTopics);
      every.insert(every.end(), kSeatTopics.begin(), kSeatTopics.end());
      return {subscribing(every, {hub, any_seat})};
    }
  }
  return {};
}

std::string domains(const std::string& indent) {
  return indent + "<domains>\n" + indent + "  <id_range>\n" + indent + "    <min>" +
         std::to_string(kMinDomainId) + "</min>\n" + indent + "    <max>" +
         std::to_string(kMaxDomainId) + "</max>\n" + indent + "  </id_range>\n" + indent +
         "</domains>\n";
}

void write_criteria(std::ostringstream& out, const char* tag, const Criteria& c) {
  out << "        <" << tag << ">\n          <topics>\n";
  for (const std::string_view topic : c.topics) {
    out << "            <topic>" << topic << "</topic>\n";
  }
  out << "          </topics>\n          <partitions>\n";
  for (const std::string& partition : c.partitions) {
    out << "            <partition>" << partition << "</partition>\n";
  }
  out << "          </partitions>\n        </" << tag << ">\n";
}

const tinyxml2::XMLElement* child(const tinyxml2::XMLElement* parent, const char* name) {
  return parent == nullptr ? nullptr : parent->FirstChildElement(name);
}

std::string text_of(const tinyxml2::XMLElement* e) {
  return e != nullptr && e->GetText() != nullptr ? e->GetText() : "";
}

}  // namespace

std::string governance_xml() {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
         "    xsi:noNamespaceSchemaLocation="
         "\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n"
      << domains("      ")
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>SIGN</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
  return out.str();
}

std::string permissions_xml(std::string_view node, std::string_view subject,
                            const Validity& validity) {
  if (!node_kind(node)) {
    throw PkiError("'" + std::string(node) + "' is not a node name", ErrorKind::kBadInput);
  }
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
         "    xsi:noNamespaceSchemaLocation="
         "\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
      << "    <grant name=\"" << node << "\">\n"
      << "      <subject_name>" << subject << "</subject_name>\n"
      << "      <validity>\n"
      << "        <not_before>" << format_permissions_time(validity.not_before) << "</not_before>\n"
      << "        <not_after>" << format_permissions_time(validity.not_after) << "</not_after>\n"
      << "      </validity>\n";
  for (const AllowRule& rule : rules_of(node)) {
    out << "      <allow_rule>\n" << domains("        ");
    for (const Criteria& c : rule.publish) write_criteria(out, "publish", c);
    for (const Criteria& c : rule.subscribe) write_criteria(out, "subscribe", c);
    out << "      </allow_rule>\n";
  }
  out << "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
  return out.str();
}

TimePoint read_permissions_time(std::string_view text) {
  std::tm local{};
  std::istringstream in{std::string(text)};
  in >> std::get_time(&local, "%Y-%m-%dT%T");
  if (in.fail()) {
    throw PkiError("'" + std::string(text) + "' is not a time (YYYY-MM-DDTHH:MM:SS)",
                   ErrorKind::kBadInput);
  }
  return Clock::from_time_t(std::mktime(&local));
}

std::vector<GrantSummary> read_grants(std::string_view xml, std::string_view source) {
  const auto bad = [&](const std::string& why) {
    return PkiError(std::string(source) + ": " + why, ErrorKind::kBadInput);
  };
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw bad(std::string("not XML: ") + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  const tinyxml2::XMLElement* permissions = root != nullptr && std::strcmp(root->Name(), "dds") == 0
                                                ? child(root, "permissions")
                                                : nullptr;
  if (permissions == nullptr) throw bad("not a permissions document (no <dds><permissions>)");
  std::vector<GrantSummary> grants;
  for (const tinyxml2::XMLElement* g = child(permissions, "grant"); g != nullptr;
       g = g->NextSiblingElement("grant")) {
    const tinyxml2::XMLElement* validity = child(g, "validity");
    const char* name = g->Attribute("name");
    GrantSummary grant{name != nullptr ? name : "", text_of(child(g, "subject_name")), {}};
    try {
      grant.validity = {read_permissions_time(text_of(child(validity, "not_before"))),
                        read_permissions_time(text_of(child(validity, "not_after")))};
    } catch (const PkiError& e) {
      throw bad("grant '" + grant.name + "': validity " + e.what());
    }
    grants.push_back(std::move(grant));
  }
  if (grants.empty()) throw bad("no grant");
  return grants;
}

void check_governance_xml(std::string_view xml, std::string_view source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw PkiError(std::string(source) + ": not XML: " + doc.ErrorStr(), ErrorKind::kBadInput);
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  const bool ok = root != nullptr && std::strcmp(root->Name(), "dds") == 0 &&
                  child(child(root, "domain_access_rules"), "domain_rule") != nullptr;
  if (!ok) {
    throw PkiError(std::string(source) +
                       ": not a governance document (no <dds><domain_access_rules><domain_rule>)",
                   ErrorKind::kBadInput);
  }
}

bool same_subject(std::string_view a, std::string_view b) {
  const auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  while (true) {
    const std::size_t ca = a.find(',');
    const std::size_t cb = b.find(',');
    if (trim(a.substr(0, ca)) != trim(b.substr(0, cb))) return false;
    if (ca == std::string_view::npos || cb == std::string_view::npos) {
      return ca == std::string_view::npos && cb == std::string_view::npos;
    }
    a.remove_prefix(ca + 1);
    b.remove_prefix(cb + 1);
  }
}

}  // namespace pki
