#include "proto/samples.hpp"

#include <chrono>

namespace proto {

cabin::CabinState make_cabin_state(std::int64_t hub_time_ms) {
  cabin::CabinState s;
  s.proto_version(cabin::CABIN_PROTO_VERSION);
  s.phase(cabin::PHASE_BOARDING);
  s.lockout_active(false);
  s.lockout_reason(cabin::LOCKOUT_NONE);
  s.cabin_pressure_valid(false);
  s.depressurized(false);
  s.hub_time_ms(hub_time_ms);
  return s;
}

cabin::SeatStatus make_seat_status(const std::string& seat_id, std::int64_t agent_time_ms) {
  cabin::SeatStatus s;
  s.seat_id(seat_id);
  s.proto_version(cabin::CABIN_PROTO_VERSION);
  s.mode(cabin::MODE_OFF);
  s.compressor_off(true);
  s.lockout_compliant(true);
  s.air_spring_kpa({0.0F, 0.0F});
  s.seat_cabin_pressure_valid(false);
  s.region_share({0.0F, 0.0F, 0.0F, 0.0F, 0.0F});
  s.learned_air_spring_kpa({0.0F, 0.0F});
  s.agent_time_ms(agent_time_ms);
  return s;
}

std::int64_t wall_clock_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace proto
