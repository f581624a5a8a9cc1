// Whether a node directory will be accepted by Fast DDS 2.9's security plugins, checked the way
// they check it, at a given time: every file present and readable, the certificate chaining to
// identity_ca.pem and valid, the private key the certificate's, governance.p7s and
// permissions.p7s verifying against permissions_ca.pem, a grant for the certificate's subject
// (compared as Fast DDS compares it) whose validity covers the time, and permissions.xml equal to
// the signed text.
//
//   if (std::string problem = pki::check_node(dir, std::chrono::system_clock::now());
//       !problem.empty()) {
//     log(problem);          // "seat-1A/cert.pem: certificate expired on 2026-01-03"
//   }
//
// Permissions times are read as Fast DDS 2.9 reads them, in this computer's local time zone
// (documents.hpp, read_permissions_time): run the check where the node runs, or in UTC.
//
// Errors: none thrown; the problem (naming the file as "<dir name>/<file>") or the name is the
// result.
#pragma once

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include "pki/node_files.hpp"
#include "pki/validity.hpp"

namespace pki {

// Empty when the node's files are usable at `now`; else the first problem, naming the file.
std::string check_node(const std::filesystem::path& node_dir,
                       std::chrono::system_clock::time_point now);

// The node name (certificate CN) of a node dir, or empty when unreadable.
std::string node_name(const std::filesystem::path& node_dir);

// What a report says of a node: its name and until when its certificate and its grant hold.
struct NodeValidity {
  std::string node;
  TimePoint certificate_not_after;
  TimePoint permissions_not_after;
};
// From cert.pem and the readable permissions.xml (check_node makes sure it is what is signed);
// std::nullopt when either does not read or holds no grant for the certificate.
std::optional<NodeValidity> node_validity(const std::filesystem::path& node_dir);

}  // namespace pki
