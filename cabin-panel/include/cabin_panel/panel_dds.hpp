// The panel's reader on the cabin network: a display node (proto::Role::kObserver; in a secured
// cabin the crew identity crew-<name> that cabin-pki makes, whose permissions let it read
// seat_map and seat_status in every seat's partition and write nothing). It reads every seat's
// SeatPressureMap and SeatStatus and keeps the latest of each in a LiveSeats; the rest of the
// panel still comes from the hub's control socket (decision 041).
//
// The seats are never slowed: the map topic is BEST_EFFORT, so a seat's writer sends a map and
// forgets it, and a status writer keeps one sample per seat (KEEP_LAST 1) whatever the panel
// does. The callbacks run on Fast DDS threads: a copy of at most one map under a mutex, then
// on_change, which the server coalesces into one post to its own thread.
//
//   cabin_panel::PanelDds dds({.domain_id = 0, .security_dir = "/etc/smart-seat/dds/crew-1"},
//                             [&] { wake_server(); });          // throws std::runtime_error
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

namespace cabin_panel {

struct PanelDdsOptions {
  int domain_id = 0;
  bool cabin_network = false;  // false: the loopback profile (tests, one machine)
  std::string profiles_file;   // Fast DDS XML profiles; empty: the environment's or the code's
  std::string security_dir;    // a crew node directory from cabin-pki; empty: no DDS Security
  std::string name = "cabin-panel";
};

struct PanelDdsCounters {
  std::uint64_t maps = 0;      // [count] SeatPressureMap samples kept
  std::uint64_t statuses = 0;  // [count] SeatStatus samples kept
  std::uint64_t rejected = 0;  // [count] refused by the adapter (validation, partition) or core
};

class PanelDds {
 public:
  PanelDds(const PanelDdsOptions& options, std::function<void()> on_change);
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
