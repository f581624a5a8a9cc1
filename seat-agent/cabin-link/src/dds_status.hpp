// The DDS link's status: what goes into a SeatStatus sample, and when one is due. A sample goes
// out when something the hub tracks changes (mode, acknowledged lockout, compressor, compliance,
// faults, passenger, whether the lockout is known), checked on every control tick, and at the
// status period otherwise; at once after a hub lockout is applied (its acknowledgement), and a
// last one when the agent stops.
//
//   dds_link::Passenger passenger;      // kept by the command dispatch
//   dds_link::StatusReporter status({seat_id, 500ms, watchdog_ms}, passenger, write, log);
//   status.start(Clock::now());
//   status.on_tick(agent.current_status(), Clock::now());  // every control tick
//   status.write(last_status);                             // unconditionally
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>

#include "cabinPubSubTypes.h"
#include "dds_link_parts.hpp"

namespace seat_agent::dds_link {

// The passenger the hub assigned, as the status reports it.
struct Passenger {
  std::string id;                               // empty: none assigned
  std::optional<std::array<float, 2>> learned;  // the profile's learned set-points, if it had any
  double auto_mode_ms = 0;                      // in auto mode with this passenger, seat normal

  void assign(std::string passenger_id, std::optional<std::array<float, 2>> profile_learned);
  void clear();
};

class StatusReporter {
 public:
  struct Options {
    std::string seat_id;
    std::chrono::milliseconds period{500};
    std::int64_t watchdog_ms = 250;  // the v1 board's: it stops itself this long after a command
  };
  StatusReporter(Options options, Passenger& passenger, Write<cabin::SeatStatus> write, Log log);

  void start(Clock::time_point now);
  // Every control tick: counts the passenger's time in auto, then write_if_changed.
  void on_tick(const AgentStatus& s, Clock::time_point now);
  // On a change of what the hub tracks, or when the status period is up.
  void write_if_changed(const AgentStatus& s, Clock::time_point now);
  void write(const AgentStatus& s);

 private:
  using Key = std::tuple<int, std::uint32_t, bool, bool, std::uint32_t, std::string, bool>;
  Key key_of(const AgentStatus& s) const;
  bool compressor_off(const AgentStatus& s) const;
  cabin::SeatStatus sample(const AgentStatus& s, std::uint64_t seq) const;
  std::array<float, 2> learned_kpa(const AgentStatus& s) const;

  Options options_;
  Passenger& passenger_;
  Write<cabin::SeatStatus> write_;
  Log log_;
  std::uint64_t seq_ = 0;
  Clock::time_point next_{};
  Clock::time_point last_tick_{};
  std::optional<Key> last_key_;
};

}  // namespace seat_agent::dds_link
