// Node names and seat lists: who a cabin's PKI issues identities to.
//
//   cabin-hub       the cabin server's hub (one per cabin)
//   seat-<id>       a seat computer, seat id "12C": row 1..999 without a leading zero, then A..K
//   crew-<name>     a crew panel or tablet: reads the cabin state, seat status and seat maps
//   tech-<name>     a technician's laptop: reads every topic
// <name> is 1..32 of [a-z0-9-]. The node name is the certificate's CN.
//
//   std::vector<std::string> seats = pki::parse_seat_range("1A-5F");   // 30 seats, row by row
//   std::vector<std::string> seats = pki::read_seat_map("cabin-seats.txt");
//   pki::node_kind("seat-12C");                                         // NodeKind::kSeat
//
// Errors: parse_seat_range, parse_seat_map and read_seat_map throw PkiError (kBadInput for bad
// text, naming the line: "cabin-seats.txt:4: '3L': the seat letter must be A..K"; kFailed when
// the file cannot be read). The predicates return values.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pki {

inline constexpr std::string_view kHubNode = "cabin-hub";

enum class NodeKind : std::uint8_t { kHub, kSeat, kCrew, kTech };
std::string_view to_string(NodeKind kind);  // "hub", "seat", "crew", "tech"

// The cabin's seat-id rule, the same as proto::is_valid_seat_id (a test checks they agree).
bool is_valid_seat_id(std::string_view id);

// The kind of a node name; std::nullopt when `node` is not one.
std::optional<NodeKind> node_kind(std::string_view node);

// "seat-12C" -> "12C"; empty for a name that is not a seat's.
std::string_view seat_of_node(std::string_view node);
std::string seat_node(std::string_view seat_id);  // "12C" -> "seat-12C"

// The cabin's name goes into every certificate's subject as O=<cabin>: 1..64 of
// [A-Za-z0-9._-], so the subject never needs RFC 2253 escaping (Fast DDS compares subjects as
// plain text).
bool is_valid_cabin_name(std::string_view cabin);

// "1A-5F": rows 1..5 x letters A..F, row by row (1A, 1B, ... 1F, 2A, ...); "7C" alone is one
// seat. The first seat's row and letter must not be after the last's.
std::vector<std::string> parse_seat_range(std::string_view range);

// A seat map: one seat id per line; '#' starts a comment, blank lines and surrounding spaces are
// ignored. Seats in file order; a seat listed twice is an error naming both lines. `source`
// names the text in errors (a file name).
std::vector<std::string> parse_seat_map(std::string_view text, std::string_view source);
std::vector<std::string> read_seat_map(const std::filesystem::path& file);

}  // namespace pki
