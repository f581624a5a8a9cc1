#include "dds_status.hpp"

#include <cmath>

#include "dds_idl.hpp"
#include "proto/samples.hpp"
#include "proto/validate.hpp"

namespace seat_agent::dds_link {
namespace {

// Beyond the v1 watchdog period: the board has certainly acted on it.
constexpr std::int64_t kWatchdogMarginMs = 50;

}  // namespace

void Passenger::assign(std::string passenger_id,
                       std::optional<std::array<float, 2>> profile_learned) {
  id = std::move(passenger_id);
  auto_mode_ms = 0;
  learned = profile_learned;
}

void Passenger::clear() {
  id.clear();
  learned.reset();
  auto_mode_ms = 0;
}

StatusReporter::StatusReporter(Options options, Passenger& passenger,
                               Write<cabin::SeatStatus> write, Log log)
    : options_(std::move(options)),
      passenger_(passenger),
      write_(std::move(write)),
      log_(std::move(log)) {}

void StatusReporter::start(Clock::time_point now) {
  next_ = now;
  last_tick_ = now;
}

void StatusReporter::on_tick(const AgentStatus& s, Clock::time_point now) {
  const double dt_ms = std::chrono::duration<double, std::milli>(now - last_tick_).count();
  last_tick_ = now;
  if (s.mode == ControlMode::kAuto && !passenger_.id.empty() &&
      s.safety_state == safety::SafetyState::kNormal) {
    passenger_.auto_mode_ms += dt_ms;
  }
  write_if_changed(s, now);
}

void StatusReporter::write_if_changed(const AgentStatus& s, Clock::time_point now) {
  const Key key = key_of(s);
  if (!last_key_ || *last_key_ != key || now >= next_) {
    last_key_ = key;
    write(s);
    next_ = now + options_.period;
  }
}

void StatusReporter::write(const AgentStatus& s) {
  const cabin::SeatStatus m = sample(s, ++seq_);
  if (std::string why = proto::validate(m); !why.empty()) {
    log_(EventLevel::kError, "cabin", "status not sent: " + why);
    return;
  }
  write_(m);
}

// What the hub tracks: mode, lockout ack, compressor, compliance, faults, passenger, whether the
// lockout is known.
StatusReporter::Key StatusReporter::key_of(const AgentStatus& s) const {
  return Key{static_cast<int>(seat_mode(s)),
             s.acked_lockout_seq.value_or(0),
             compressor_off(s),
             s.lockout_compliant,
             to_idl_faults(s.faults),
             passenger_.id,
             s.lockout.known};
}

// The compressor is off when the last command sent says so, or, on v1, when the board has had no
// command for longer than its watchdog (a board unplugged from the seat computer stops itself).
// The thesis boards have no watchdog: there an unplugged board's state is unknown, and the seat
// does not claim it is off.
bool StatusReporter::compressor_off(const AgentStatus& s) const {
  if (s.command.compressor_volts == 0) return true;
  return s.protocol == firmware_bridge::Protocol::kV1 && s.link == AgentLinkState::kDisconnected &&
         s.last_frame_age_ms && *s.last_frame_age_ms > options_.watchdog_ms + kWatchdogMarginMs;
}

cabin::SeatStatus StatusReporter::sample(const AgentStatus& s, std::uint64_t seq) const {
  cabin::SeatStatus m = proto::make_seat_status(options_.seat_id, proto::wall_clock_ms());
  m.sample_seq(seq);
  m.mode(seat_mode(s));
  m.acked_lockout_seq(s.acked_lockout_seq.value_or(0));
  m.compressor_off(compressor_off(s));
  m.lockout_compliant(s.lockout_compliant);
  m.faults(to_idl_faults(s.faults));
  m.latched_faults(to_idl_faults(s.faults & safety::kLatchedFaults));
  m.air_spring_kpa({clamped(s.gauge_kpa[0], proto::kAirSpringMinKpa, proto::kAirSpringMaxKpa),
                    clamped(s.gauge_kpa[1], proto::kAirSpringMinKpa, proto::kAirSpringMaxKpa)});
  const bool cabin_valid = s.pneumatics_valid && std::isfinite(s.cabin_kpa) &&
                           s.cabin_kpa >= proto::kCabinPressureMinKpa &&
                           s.cabin_kpa <= proto::kCabinPressureMaxKpa;
  m.seat_cabin_pressure_valid(cabin_valid);
  if (cabin_valid) m.seat_cabin_pressure_kpa(static_cast<float>(s.cabin_kpa));
  m.occupied(s.has_contact);
  m.passenger_id(passenger_.id);
  m.brd_pct(clamped(s.brd_percent, 0.0, 1e4));
  m.peak_kpa(clamped(s.peak_kpa, 0.0, proto::kContactPressureMaxKpa));
  m.contact_area_m2(clamped(s.contact_area_m2, 0.0, 10.0));
  std::array<float, 5> shares{};
  for (std::size_t i = 0; i < shares.size() && i < s.region_share.size(); ++i) {
    shares[i] = clamped(s.region_share[i], 0.0, 1.0);
  }
  m.region_share(shares);
  m.learned_air_spring_kpa(learned_kpa(s));
  m.auto_mode_s(static_cast<std::uint32_t>(passenger_.auto_mode_ms / 1000.0));
  m.frames_ok(s.frames);
  m.frames_dropped(s.link_stats.decoder.dropped_total());
  return m;
}

// What the controller settled on with this passenger (its best set-points once it has searched),
// else what the passenger's profile brought.
std::array<float, 2> StatusReporter::learned_kpa(const AgentStatus& s) const {
  if (s.controller.searches > 0 && s.controller.best_cost != 0) {
    return {clamped(s.controller.best_kpa[0], 0.0, proto::kAirSpringSettableMaxKpa),
            clamped(s.controller.best_kpa[1], 0.0, proto::kAirSpringSettableMaxKpa)};
  }
  if (passenger_.learned) return *passenger_.learned;
  return {};
}

}  // namespace seat_agent::dds_link
