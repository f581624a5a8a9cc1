#include "fleet/flight_contribution.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace fleet {

std::string flight_id_of(std::string_view aircraft_id, TimeMs deboarded_ms) {
  return std::string(aircraft_id) + "/" + std::to_string(deboarded_ms);
}

std::optional<ProfileContribution> flight_contribution(std::string_view aircraft_id,
                                                       const AuditRow& row) {
  if (row.kind != kDeboardAuditKind || !row.seat_id) return std::nullopt;
  const auto detail = nlohmann::json::parse(row.detail, nullptr, false);
  if (!detail.is_object() || detail.value("merged", false) != true) return std::nullopt;
  const auto passenger = detail.find("passenger");
  const auto flight = detail.find("flight");
  if (passenger == detail.end() || !passenger->is_string() || flight == detail.end() ||
      !flight->is_object()) {
    return std::nullopt;
  }
  const auto kpa = flight->find("air_spring_kpa");
  const auto auto_s = flight->find("auto_mode_s");
  if (kpa == flight->end() || !kpa->is_array() || kpa->size() != 2 || !(*kpa)[0].is_number() ||
      !(*kpa)[1].is_number() || auto_s == flight->end() || !auto_s->is_number_unsigned()) {
    return std::nullopt;
  }
  return ProfileContribution{.passenger_id = passenger->get<std::string>(),
                             .flight_id = flight_id_of(aircraft_id, row.time_ms),
                             .seat_id = *row.seat_id,
                             .air_spring_kpa = {(*kpa)[0].get<double>(), (*kpa)[1].get<double>()},
                             .time_in_auto_ms = auto_s->get<std::int64_t>() * 1000,
                             .recorded_ms = row.time_ms};
}

}  // namespace fleet
