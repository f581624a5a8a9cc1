// The gate link's way down: the merged profiles of a flight's passengers (GET /v1/profiles), as
// JSON and back. Pure. A passenger the ground has no flight of is listed as unknown: their seat
// starts from the ideal model, as on a first flight.
//
//   std::string body = fleet::profiles_to_json({profiles, unknown});
//   auto back = fleet::profiles_from_json(body);
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "fleet/profile_merge.hpp"
#include "fleet/result.hpp"

namespace fleet {

inline constexpr std::string_view kProfilesFormat = "fleet-profiles";

struct ManifestProfiles {
  std::vector<MergedProfile> profiles{};
  std::vector<std::string> unknown{};  // passenger ids with no flight on the ground
};

std::string profiles_to_json(const ManifestProfiles& profiles);
Result<ManifestProfiles> profiles_from_json(std::string_view text);  // kInvalidArgument

// A manifest file: one pseudonymous passenger id per line; blank lines and '#' comments skipped.
// kInvalidArgument naming the line for an id that is not 1..128 bytes of printable ASCII
// without ',' (the list travels in a query string).
Result<std::vector<std::string>> parse_manifest(std::string_view text);

// The request's target for these passengers: "/v1/profiles?passengers=p-1,p-2", each id
// percent-encoded (RFC 3986: all but the unreserved characters), and the list back from the
// query string (kInvalidArgument for a malformed escape or no passengers= parameter).
std::string profiles_target(const std::vector<std::string>& passenger_ids);
Result<std::vector<std::string>> passengers_from_target(std::string_view target);

}  // namespace fleet
