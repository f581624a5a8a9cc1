// The panel's reader on the cabin network: a display node (proto::Role::kObserver; in a secured
// cabin the crew identity crew-<name> that cabin-pki makes, whose permissions let it read
// cabin_state, and seat_map and seat_status in every seat's partition, and write nothing). It
// reads every seat's SeatPressureMap and SeatStatus and keeps the latest of each in a LiveSeats;
// the rest of the panel still comes from the hub's control socket (decision 041). The hub's
// CabinState is read only as a doorbell: when what the crew sees of it changes (the phase, the
// lockout, compliance, alarms, seats reporting), on_cabin_change asks the server to ask the hub
// at once instead of at its next poll. What the page shows still comes from the hub's answer, so
// a forged sample (in a cabin without DDS Security) costs one status request, no more.
//
// The seats are never slowed: the map topic is BEST_EFFORT, so a seat's writer sends a map and
// forgets it, and a status writer keeps one sample per seat (KEEP_LAST 1) whatever the panel
// does. The callbacks run on Fast DDS threads: a copy of at most one map under a mutex, then
// on_change, which the server coalesces into one post to its own thread.
//
//   cabin_panel::PanelDds dds({.domain_id = 0, .security_dir = "/etc/smart-seat/dds/crew-1"},
//                             [&] { push_maps(); }, [&] { ask_hub(); });  // std::runtime_error
//   nlohmann::json extra = dds.seat_json("14C", now_ms);        // LiveSeats::seat_json
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "cabin_panel/live_seats.hpp"
#include "proto/discovery.hpp"

namespace cabin_panel {

struct PanelDdsOptions {
  int domain_id = 0;
  bool cabin_network = false;  // false: the loopback profile (tests, one machine)
  std::string profiles_file;   // Fast DDS XML profiles; empty: the environment's or the code's
  std::string security_dir;    // a crew node directory from cabin-pki; empty: no DDS Security
  std::string name = "cabin-panel";
  // Simple, or one of the hub's listed nodes (proto::listed_node_discovery) in a hub_peers cabin,
  // where a seat announces itself to the listed nodes only.
  proto::Discovery discovery;
};

struct PanelDdsCounters {
  std::uint64_t maps = 0;      // [count] SeatPressureMap samples kept
  std::uint64_t statuses = 0;  // [count] SeatStatus samples kept
  std::uint64_t rejected = 0;  // [count] refused by the adapter (validation, partition) or core
  std::uint64_t cabin_changes = 0;  // [count] CabinState samples that changed what the crew sees
};

class PanelDds {
 public:
  // Both callbacks run on Fast DDS threads: post, don't work.
  PanelDds(const PanelDdsOptions& options, std::function<void()> on_seat_change,
           std::function<void()> on_cabin_change);
  ~PanelDds();
  PanelDds(const PanelDds&) = delete;
  PanelDds& operator=(const PanelDds&) = delete;

  nlohmann::json seat_json(std::string_view seat, std::int64_t now_ms) const;
  std::uint64_t changes(std::string_view seat) const;
  PanelDdsCounters counters() const;
  bool secured() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabin_panel
