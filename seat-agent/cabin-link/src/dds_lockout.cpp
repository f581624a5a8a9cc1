#include "dds_lockout.hpp"

#include <cstdio>

#include "dds_idl.hpp"

namespace seat_agent::dds_link {

std::int64_t wall_clock_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

HubLockout::HubLockout(std::int64_t hub_silence_ms, std::function<void()> acknowledge, Log log)
    : hub_silence_ms_(hub_silence_ms), acknowledge_(std::move(acknowledge)), log_(std::move(log)) {}

void HubLockout::on_state(AgentPort& agent, const cabin::CabinState& s, const Arrival& arrival) {
  const std::int64_t picked_ns = wall_clock_ns();  // this loop got to it
  if (writer_ == arrival.writer && s.lockout_seq() < seq_) {
    log_(EventLevel::kWarn, "cabin",
         "lockout seq " + std::to_string(s.lockout_seq()) + " is below " + std::to_string(seq_) +
             ", already applied from this hub run: ignored (a replay or a forgery)");
    return;
  }
  const bool was_silent = last_state_at_.has_value() && !applied_;
  last_state_at_ = Clock::now();
  if (holds(s)) return;
  const AgentReply reply = agent.handle(lockout_request(s), "hub");
  if (!reply.result.ok) {
    log_(EventLevel::kWarn, "cabin", "hub lockout not applied: " + reply.result.error);
    return;
  }
  applied_ = true;
  seq_ = s.lockout_seq();
  writer_ = arrival.writer;
  active_ = s.lockout_active();
  reason_ = s.lockout_reason();
  depressurized_ = s.depressurized();
  if (was_silent) log_(EventLevel::kInfo, "cabin", "the hub is heard again");
  // The agent has stepped on it already (AgentRuntime::handle): acknowledge now.
  acknowledge_();
  log_timing(s, arrival, picked_ns);
}

void HubLockout::on_tick(AgentPort& agent, Clock::time_point now) {
  if (!applied_ || !last_state_at_ ||
      now - *last_state_at_ <= std::chrono::milliseconds(hub_silence_ms_)) {
    return;
  }
  applied_ = false;
  AgentRequest unknown;
  unknown.kind = AgentRequest::Kind::kLockoutUnknown;
  agent.handle(unknown, "hub");
  log_(EventLevel::kWarn, "cabin",
       "no CabinState from the hub for " + std::to_string(hub_silence_ms_) +
           " ms: lockout unknown, the seat is held locked");
}

// The agent holds this lockout already: a repeated CabinState changes nothing.
bool HubLockout::holds(const cabin::CabinState& s) const {
  return applied_ && s.lockout_seq() == seq_ && s.lockout_active() == active_ &&
         s.lockout_reason() == reason_ && s.depressurized() == depressurized_;
}

// Where a slow acknowledgement's time went: on the way here, or in this seat (waiting for this
// loop to get to it, then the supervisor's step, the board command and the status written).
// cabin-sim reads these lines.
void HubLockout::log_timing(const cabin::CabinState& s, const Arrival& arrival,
                            std::int64_t picked_ns) {
  char timing[192];
  std::snprintf(timing, sizeof timing,
                "lockout seq %u acknowledged: hub_to_seat_ms=%.3f in_seat_ms=%.3f handoff_ms=%.3f",
                s.lockout_seq(), static_cast<double>(arrival.arrived_ns - arrival.written_ns) / 1e6,
                static_cast<double>(wall_clock_ns() - arrival.arrived_ns) / 1e6,
                static_cast<double>(picked_ns - arrival.arrived_ns) / 1e6);
  log_(EventLevel::kInfo, "lockout_ack", timing);
}

}  // namespace seat_agent::dds_link
