#include "proto/roles.hpp"

namespace proto {
namespace {

constexpr std::string_view kSeatPrefix = "seat-";

std::string quoted(std::string_view partition) {
  return partition.empty() ? std::string("the default partition")
                           : "partition '" + std::string(partition) + "'";
}

}  // namespace

std::string_view to_string(Role role) {
  switch (role) {
    case Role::kOpen:
      return "open";
    case Role::kHub:
      return "hub";
    case Role::kSeat:
      return "seat";
    case Role::kObserver:
      return "observer";
  }
  return "?";
}

std::string seat_partition(std::string_view seat_id) {
  return std::string(kSeatPrefix) + std::string(seat_id);
}

std::string_view seat_of_partition(std::string_view partition) {
  if (partition.size() <= kSeatPrefix.size() || !partition.starts_with(kSeatPrefix)) return {};
  const std::string_view seat = partition.substr(kSeatPrefix.size());
  return seat.find('*') == std::string_view::npos ? seat : std::string_view{};
}

Partitions partitions_of(Role role, std::string_view seat_id) {
  switch (role) {
    case Role::kOpen:
      return {};
    case Role::kHub:
      return {std::string(kHubPartition), {std::string(kAnySeatPartition)}};
    case Role::kSeat:
      return {seat_partition(seat_id), {std::string(kHubPartition)}};
    case Role::kObserver:
      // Its writers sit in a partition no one reads: an observer only listens.
      return {"observer", {std::string(kHubPartition), std::string(kAnySeatPartition)}};
  }
  return {};
}

std::string node_name(Role role, std::string_view seat_id) {
  switch (role) {
    case Role::kHub:
      return "cabin-hub";
    case Role::kSeat:
      return seat_partition(seat_id);
    case Role::kObserver:
      return "crew-<name> or tech-<name>";
    case Role::kOpen:
      break;
  }
  return "any node";
}

bool node_fits_role(std::string_view node, Role role, std::string_view seat_id) {
  switch (role) {
    case Role::kHub:
    case Role::kSeat:
      return node == node_name(role, seat_id);
    case Role::kObserver:
      return node.starts_with("crew-") || node.starts_with("tech-");
    case Role::kOpen:
      return true;
  }
  return false;
}

std::string why_refused(Role reader_role, bool writer_known, std::string_view writer_partition,
                        std::string_view sample_seat_id) {
  if (reader_role == Role::kOpen || reader_role == Role::kObserver) return {};
  if (!writer_known) return "from a writer never discovered (its partition is unknown)";
  if (reader_role == Role::kSeat) {
    if (writer_partition == kHubPartition) return {};
    return "not from the hub: written in " + quoted(writer_partition);
  }
  const std::string_view writer_seat = seat_of_partition(writer_partition);
  if (writer_seat.empty()) return "not from a seat: written in " + quoted(writer_partition);
  if (!sample_seat_id.empty() && sample_seat_id != writer_seat) {
    return "a sample of seat " + std::string(sample_seat_id) + " from seat " +
           std::string(writer_seat) + "'s writer";
  }
  return {};
}

}  // namespace proto
