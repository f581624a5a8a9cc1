// The DDS link's lockout from the hub: each CabinState's lockout goes to the agent (origin "hub")
// unless the agent holds it already; no CabinState for hub_silence_ms makes the lockout unknown,
// and the seat is held locked until the hub is heard again. A lockout_seq below one already
// applied from the same hub writer (the same hub run) is a replay: ignored, logged, and it does
// not count as hearing the hub. Every applied lockout is acknowledged
// at once (a status sample with its seq) and its timing logged ("lockout_ack"; cabin-sim reads
// these lines).
//
//   dds_link::HubLockout lockout(3000, [&] { status.write_if_changed(...); }, log);
//   lockout.on_state(agent, state, {meta.source_time_ns, dds_link::wall_clock_ns()});
//   lockout.on_tick(agent, Clock::now());  // hub silence
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>

#include "cabinPubSubTypes.h"
#include "cabin_link/agent_cabin_link.hpp"
#include "dds_link_parts.hpp"

namespace seat_agent::dds_link {

// Now on the system clock, in ns since the epoch: what DDS stamps samples with.
std::int64_t wall_clock_ns();

// When a hub sample was written (the hub's clock) and reached this process (ours): on one host,
// or clocks kept in step, their difference is the network's part of an acknowledgement.
struct Arrival {
  std::int64_t written_ns = 0;
  std::int64_t arrived_ns = 0;
  std::array<std::uint8_t, 16> writer{};  // the hub's writer: a restarted hub is a new one
};

class HubLockout {
 public:
  // acknowledge: writes the status that carries the applied lockout's seq.
  HubLockout(std::int64_t hub_silence_ms, std::function<void()> acknowledge, Log log);

  void on_state(AgentPort& agent, const cabin::CabinState& s, const Arrival& arrival);
  void on_tick(AgentPort& agent, Clock::time_point now);

 private:
  bool holds(const cabin::CabinState& s) const;
  void log_timing(const cabin::CabinState& s, const Arrival& arrival, std::int64_t picked_ns);

  std::int64_t hub_silence_ms_;
  std::function<void()> acknowledge_;
  Log log_;
  std::optional<Clock::time_point> last_state_at_;
  bool applied_ = false;  // the agent holds the hub's lockout (not unknown)
  bool active_ = false;
  cabin::LockoutReason reason_ = cabin::LOCKOUT_NONE;
  bool depressurized_ = false;  // the hub's CabinState.depressurized, passed to the supervisor
  std::uint32_t seq_ = 0;
  std::optional<std::array<std::uint8_t, 16>> writer_;  // who seq_ came from
};

}  // namespace seat_agent::dds_link
