#include "fleet/erasure_plan.hpp"

#include <nlohmann/json.hpp>

namespace fleet {

namespace {

using nlohmann::json;

constexpr std::size_t kMaxPassengerIdBytes = 128;

bool valid_passenger_id(const std::string& id) {
  if (id.empty() || id.size() > kMaxPassengerIdBytes) return false;
  for (char c : id) {
    if (c <= ' ' || c >= 127) return false;
  }
  return true;
}

}  // namespace

std::string erasures_to_json(const ErasureList& list, std::string_view format) {
  return json{
      {"format", format}, {"aircraft_id", list.aircraft_id}, {"passengers", list.passengers}}
      .dump(-1, ' ', false, json::error_handler_t::replace);
}

Result<ErasureList> erasures_from_json(std::string_view text, std::string_view format) {
  const std::string what(format);
  const json root = json::parse(text, nullptr, false);
  if (!root.is_object() || root.value("format", "") != format) {
    return Error{ErrorCode::kInvalidArgument,
                 what + ": not a JSON object with \"format\": \"" + what + "\""};
  }
  ErasureList out;
  const auto aircraft = root.find("aircraft_id");
  if (aircraft == root.end() || !aircraft->is_string()) {
    return Error{ErrorCode::kInvalidArgument, what + ": \"aircraft_id\" must be a string"};
  }
  out.aircraft_id = aircraft->get<std::string>();
  const auto passengers = root.find("passengers");
  if (passengers == root.end() || !passengers->is_array()) {
    return Error{ErrorCode::kInvalidArgument, what + ": \"passengers\" must be an array"};
  }
  if (passengers->size() > kMaxErasuresPerRequest) {
    return Error{ErrorCode::kInvalidArgument, what + ": " + std::to_string(passengers->size()) +
                                                  " passengers, at most " +
                                                  std::to_string(kMaxErasuresPerRequest)};
  }
  for (std::size_t i = 0; i < passengers->size(); ++i) {
    const json& p = (*passengers)[i];
    if (!p.is_string() || !valid_passenger_id(p.get<std::string>())) {
      return Error{ErrorCode::kInvalidArgument,
                   what + ": passengers[" + std::to_string(i) +
                       "] is not a passenger id (1..128 printable ASCII characters without "
                       "spaces)"};
    }
    out.passengers.push_back(p.get<std::string>());
  }
  return out;
}

ErasureSteps plan_erasures(const std::vector<std::string>& requested,
                           const std::set<std::string>& held_by_hub) {
  const std::set<std::string> unique(requested.begin(), requested.end());
  ErasureSteps steps;
  for (const std::string& p : unique) {
    (held_by_hub.count(p) > 0 ? steps.ask_hub : steps.confirm).push_back(p);
  }
  return steps;
}

}  // namespace fleet
