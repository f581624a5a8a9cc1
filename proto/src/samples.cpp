#include "proto/samples.hpp"

#include <chrono>
#include <nlohmann/json.hpp>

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

cabin::CalibrationSetMsg make_calibration_set(const std::string& seat_id,
                                              const std::string& record_id, std::int64_t created_ms,
                                              const std::string& calibration_json) {
  cabin::CalibrationSetMsg m;
  m.seat_id(seat_id);
  m.set_id(record_id + "-cal");
  m.record_id(record_id);
  m.format_version(1);
  const nlohmann::json doc = nlohmann::json::parse(calibration_json, nullptr, false);
  m.mat_name(doc.is_object() && doc.contains("mat") && doc["mat"].is_string()
                 ? doc["mat"].get<std::string>()
                 : std::string());
  m.created_ms(created_ms);
  m.calibration_json(calibration_json);
  return m;
}

std::string minimal_calibration_json(const std::string& mat_name, const std::string& id,
                                     double gain) {
  const nlohmann::json doc = {{"format", "seat-calibration"},
                              {"version", 1},
                              {"id", id},
                              {"mat", mat_name},
                              {"load_points_n", {1.57}},
                              {"curves",
                               {{{"name", "F1"},
                                 {"a", 0.0},
                                 {"b", 0.01},
                                 {"c", 0.0},
                                 {"d", 0.0},
                                 {"valid_max_conductance_us", 300.0}}}},
                              {"sensors", {{{"id", 1}, {"curve", "F1"}, {"gains", {gain}}}}}};
  return doc.dump();
}

std::int64_t wall_clock_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace proto
