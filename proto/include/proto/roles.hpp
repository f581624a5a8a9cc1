// Who a participant is on the cabin network, and so which DDS partitions its samples travel in.
// The partitions are what the signed permissions bind identities to (docs/security.md): only the
// hub's certificate may write in "hub", seat 12C's may write in "seat-12C" and nowhere else. The
// adapter checks the same rules again on every sample it takes (why_refused), so a permissions
// document issued too wide still cannot make one seat speak for another.
//
//   proto::partitions_of(proto::Role::kSeat, "12C");   // publish "seat-12C", subscribe {"hub"}
//   proto::why_refused(proto::Role::kHub, "seat-12C", "12D");  // "a sample of seat 12D ..."
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace proto {

enum class Role : std::uint8_t {
  kOpen,      // the default partition, both ways: a test or a tool off the cabin's roles
  kHub,       // publishes in "hub", reads every seat's partition
  kSeat,      // publishes in its own "seat-<id>", reads "hub"
  kObserver,  // a crew display or a technician's probe: reads both, its writes reach no one
};
std::string_view to_string(Role role);

inline constexpr std::string_view kHubPartition = "hub";
inline constexpr std::string_view kAnySeatPartition = "seat-*";

std::string seat_partition(std::string_view seat_id);  // "seat-12C"
// The seat id of a seat partition ("seat-12C" -> "12C"); empty for any other partition.
std::string_view seat_of_partition(std::string_view partition);

struct Partitions {
  std::string publish;                 // empty: the default partition
  std::vector<std::string> subscribe;  // empty: the default partition
};
Partitions partitions_of(Role role, std::string_view seat_id);

// The security identity (certificate CN) a node of this role must present: "cabin-hub",
// "seat-12C"; observers are "crew-<name>" or "tech-<name>" (node_fits_role checks the prefix).
std::string node_name(Role role, std::string_view seat_id);
bool node_fits_role(std::string_view node, Role role, std::string_view seat_id);

// Why a reader of this role refuses a sample written in writer_partition ("" when it is
// accepted). sample_seat_id is the sample's seat_id field, empty for types without one.
// writer_known false: the writer was never discovered, so where it writes is unknown.
std::string why_refused(Role reader_role, bool writer_known, std::string_view writer_partition,
                        std::string_view sample_seat_id);

}  // namespace proto
