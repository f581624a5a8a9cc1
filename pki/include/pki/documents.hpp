// The cabin's DDS Security documents: one governance for the cabin and one permissions grant per
// node, in the XML of the OMG DDS Security 1.1 specification as Fast DDS 2.9 parses it (its
// parsers want the elements in the specification's order).
//
// Governance (every domain 0..232): no unauthenticated participants, join access control,
// discovery and liveliness encrypted, RTPS messages not protected as a whole; every topic ("*")
// with discovery and liveliness protection, read and write access control, metadata signed and
// data encrypted.
//
// Permissions, default DENY, per node kind (topics: kHubTopics, kSeatTopics; partitions: the hub
// writes in "hub", seat <id> in "seat-<id>"):
//   cabin-hub   publish hub topics in "hub"; subscribe seat topics in "seat-*"
//   seat-<id>   publish seat topics in "seat-<id>"; subscribe hub topics in "hub"
//   crew-<n>    subscribe cabin_state in "hub", seat_status and seat_map in "seat-*"
//   tech-<n>    subscribe every topic in "hub" and "seat-*"
// A writer or reader must set a partition: one without any is refused (the grants list no empty
// partition).
//
// Fast DDS 2.9 checks an endpoint against the first allow_rule that names its topic, and within
// a rule accepts any of the rule's partitions for any of its topics; so each topic appears in one
// rule only, and a rule's topics share one partition list.
//
// Errors: permissions_xml (a name that is not a node's), read_grants and check_governance_xml
// (text that is not such a document) throw PkiError; same_subject returns a value.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "pki/validity.hpp"

namespace pki {

inline constexpr int kMinDomainId = 0;
inline constexpr int kMaxDomainId = 232;  // the RTPS port formula's limit

inline constexpr std::array<std::string_view, 5> kHubTopics = {
    "cabin/v2/cabin_state", "cabin/v2/seat_command", "cabin/v2/maintenance_ack",
    "cabin/v2/calibration_ack", "cabin/v2/calibration_restore"};
inline constexpr std::array<std::string_view, 7> kSeatTopics = {
    "cabin/v2/seat_status",        "cabin/v2/seat_map",        "cabin/v2/command_result",
    "cabin/v2/maintenance_record", "cabin/v2/calibration_set", "cabin/v2/calibration_request",
    "cabin/v2/seat_unit"};

// The partitions the grants name are the cabin roles' (proto/roles.hpp): "hub", "seat-<id>",
// "seat-*".

std::string governance_xml();

// The grant of `node` (named after it) for `subject` (RFC 2253, as in its certificate).
std::string permissions_xml(std::string_view node, std::string_view subject,
                            const Validity& validity);

struct GrantSummary {
  std::string name;
  std::string subject;
  Validity validity;  // read as Fast DDS 2.9 reads it: see read_permissions_time
};
// Every grant of a permissions document; `source` names it in errors.
std::vector<GrantSummary> read_grants(std::string_view xml, std::string_view source);

// A permissions time as Fast DDS 2.9 reads it: std::get_time("%Y-%m-%dT%T") then std::mktime,
// that is in the local time zone of the computer reading it (the specification says UTC; the
// two agree on computers running in UTC). Throws PkiError when it does not parse.
TimePoint read_permissions_time(std::string_view text);

// Throws PkiError unless `xml` is a governance document with at least one domain rule.
void check_governance_xml(std::string_view xml, std::string_view source);

// Fast DDS 2.9's comparison of a grant's subject_name with a certificate subject in RFC 2253:
// attribute by attribute in order, spaces around each ignored, otherwise exact (case counts).
bool same_subject(std::string_view a, std::string_view b);

}  // namespace pki
