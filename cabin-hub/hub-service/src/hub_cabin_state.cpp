// The CabinState every seat and display hears: built from the phase machine, the pressure
// estimate and the compliance tracker, published on every change that matters and at the
// state period (tick()).
#include <algorithm>

#include "hub_service/hub_service.hpp"
#include "proto/samples.hpp"
#include "proto/validate.hpp"

namespace cabin_hub {
namespace {

// The counts in CabinState (reporting, pending) are republished at most this often.
constexpr TimeMs kCountsPeriodMs = 250;

// What every seat must hear at once: the phase, the lockout, a depressurization.
std::string urgent_signature_of(const cabin::CabinState& s) {
  return std::to_string(s.phase()) + "/" + std::to_string(s.lockout_seq()) + "/" +
         std::to_string(s.lockout_active()) + "/" + std::to_string(s.depressurized());
}

// Plus the counts and alarms for the displays, which change with every seat's acknowledgement.
std::string signature_of(const cabin::CabinState& s) {
  return urgent_signature_of(s) + "/" + std::to_string(s.cabin_pressure_valid()) + "/" +
         std::to_string(s.seats_reporting()) + "/" + std::to_string(s.seats_pending()) + "/" +
         std::to_string(s.hub_alarms());
}

std::uint16_t clamp_count(std::size_t n) {
  return static_cast<std::uint16_t>(std::min<std::size_t>(n, 65535));
}

}  // namespace

cabin::CabinState Hub::build_state(TimeMs now_ms) const {
  cabin::CabinState s = proto::make_cabin_state(now_ms);
  const LockoutState& lockout = fsm_.lockout();
  s.phase(static_cast<cabin::FlightPhase>(fsm_.phase()));
  s.lockout_active(lockout.active);
  s.lockout_reason(static_cast<cabin::LockoutReason>(lockout.reason));
  s.lockout_seq(lockout.seq);
  // Outside what validate() accepts for altitude the estimate is no use to anyone.
  const bool pressure_ok = estimate_.valid && estimate_.altitude_ft >= proto::kCabinAltitudeMinFt &&
                           estimate_.altitude_ft <= proto::kCabinAltitudeMaxFt;
  s.cabin_pressure_valid(pressure_ok);
  if (pressure_ok) {
    s.cabin_pressure_kpa(static_cast<float>(estimate_.pressure_kpa));
    s.cabin_altitude_ft(static_cast<float>(estimate_.altitude_ft));
    s.cabin_climb_fpm(static_cast<float>(depressurization_.state().climb_rate_fpm));
  }
  s.depressurized(depressurization_.state().latched);
  const ComplianceReport report = compliance_.report(now_ms);
  std::size_t reporting = 0;
  for (const auto& [id, seat] : seats_) {
    if (seat.last && now_ms - seat.last_ms <= config_.compliance.silent_after_ms) ++reporting;
  }
  s.seats_reporting(clamp_count(reporting));
  s.seats_pending(clamp_count(report.pending.size()));
  s.hub_alarms(alarm_bits());
  return s;
}

cabin::CabinState Hub::make_state(TimeMs now_ms) {
  cabin::CabinState s = build_state(now_ms);
  s.sample_seq(++state_seq_);
  published_signature_ = signature_of(s);
  published_urgent_signature_ = urgent_signature_of(s);
  last_state_ms_ = now_ms;
  return s;
}

// A change of the phase, the lockout or the depressurization goes out at once. A change of the
// counts alone waits kCountsPeriodMs: republishing the CabinState to every seat on each
// acknowledgement would put 30 fan-outs on the hub's one thread just while the last seats'
// acknowledgements are arriving (the system benchmark measured it: lockout-off acks spread to
// 90 ms).
void Hub::maybe_publish(TimeMs now_ms, HubOutput& out) {
  if (!out.states.empty()) return;
  const cabin::CabinState next = build_state(now_ms);
  const std::string signature = signature_of(next);
  if (signature == published_signature_) return;
  const bool urgent = urgent_signature_of(next) != published_urgent_signature_;
  if (!urgent && last_state_ms_ && now_ms - *last_state_ms_ < kCountsPeriodMs) return;
  out.states.push_back(make_state(now_ms));
}

}  // namespace cabin_hub
