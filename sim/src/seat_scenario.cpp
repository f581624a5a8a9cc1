#include "sim/seat_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/numbers.hpp"
#include "sim/passenger.hpp"

namespace sim {
namespace {

// Keys whose values are words rather than numbers.
bool is_text_key(const std::string& key) { return key == "passenger" || key == "posture"; }

}  // namespace

double SeatScenarioEvent::number(const std::string& key, double fallback) const {
  const auto it = params.find(key);
  if (it == params.end()) return fallback;
  double value = fallback;
  common::parse_number(it->second, value);
  return value;
}

std::string SeatScenarioEvent::text(const std::string& key, const std::string& fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

const std::map<std::string, std::vector<std::string>>& SeatScenario::event_keys() {
  static const std::map<std::string, std::vector<std::string>> keys{
      {"sit_down", {"passenger", "posture", "recline_deg"}},
      {"leave", {}},
      {"shift", {"across_m"}},
      {"recline", {"deg", "rate_deg_s"}},
      {"posture", {"posture"}},
      {"flight", {"ground_s", "cruise_kpa", "climb_fpm", "cruise_s", "descent_fpm"}},
      {"cabin_kpa", {"kpa"}},
      {"rapid_decompression", {"final_kpa", "tau_s"}},
      {"supply_volts", {"volts"}},
      {"air_spring_leak", {"spring", "tau_s"}},
      {"sensor_dead", {"id"}},
      {"sensor_short", {"id"}},
      {"sensor_drift", {"id", "percent_per_min"}},
      {"sensor_heal", {"id"}},
      {"cabin_sensor_drift", {"kpa_per_min"}},
  };
  return keys;
}

SeatScenario SeatScenario::parse(const std::string& text, const std::string& origin) {
  SeatScenario scenario;
  scenario.origin = origin;
  std::istringstream in(text);
  std::string line;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string time_text;
    if (!(words >> time_text)) continue;
    const std::string where = origin + ":" + std::to_string(line_number) + ": ";
    SeatScenarioEvent event;
    event.line = line_number;
    if (!common::parse_number(time_text, event.t_s) || event.t_s < 0) {
      throw std::runtime_error(where + "expected a time in seconds >= 0, got '" + time_text + "'");
    }
    if (!(words >> event.name))
      throw std::runtime_error(where + "missing event name after the time");
    const auto known = event_keys().find(event.name);
    if (known == event_keys().end()) {
      std::string names;
      for (const auto& [name, unused] : event_keys()) names += (names.empty() ? "" : ", ") + name;
      throw std::runtime_error(where + "unknown event '" + event.name + "' (known: " + names + ")");
    }
    std::string pair;
    while (words >> pair) {
      const auto eq = pair.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == pair.size()) {
        throw std::runtime_error(where + "expected key=value, got '" + pair + "'");
      }
      const std::string key = pair.substr(0, eq);
      const std::string value = pair.substr(eq + 1);
      const auto& allowed = known->second;
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        throw std::runtime_error(where + "event '" + event.name + "' takes no key '" + key + "'");
      }
      double number = 0;
      if (!is_text_key(key) && !common::parse_number(value, number)) {
        throw std::runtime_error(where + key + " must be a number, got '" + value + "'");
      }
      if (key == "posture" && value != "upright" && value != "slouched") {
        throw std::runtime_error(where + "posture must be upright or slouched, got '" + value +
                                 "'");
      }
      if (key == "passenger") {
        try {
          (void)Passenger::preset(value);
        } catch (const std::exception& error) {
          throw std::runtime_error(where + error.what());
        }
      }
      if ((key == "id") && (number < 1 || number > 72 || number != std::floor(number))) {
        throw std::runtime_error(where + "id must be a sensor ID 1..72, got '" + value + "'");
      }
      if (key == "spring" && number != 1 && number != 2) {
        throw std::runtime_error(where + "spring must be 1 (lower) or 2 (upper), got '" + value +
                                 "'");
      }
      if (key == "deg" || key == "recline_deg") {
        if (number < 90 || number > 125) {
          throw std::runtime_error(where + key + " must be within 90..125 deg, got '" + value +
                                   "'");
        }
      }
      event.params[key] = value;
    }
    if ((event.name == "sensor_dead" || event.name == "sensor_short" ||
         event.name == "sensor_drift" || event.name == "sensor_heal") &&
        !event.params.contains("id")) {
      throw std::runtime_error(where + "event '" + event.name + "' needs id=N");
    }
    if (event.name == "recline" && !event.params.contains("deg")) {
      throw std::runtime_error(where + "event 'recline' needs deg=D");
    }
    scenario.events.push_back(std::move(event));
  }
  std::stable_sort(
      scenario.events.begin(), scenario.events.end(),
      [](const SeatScenarioEvent& a, const SeatScenarioEvent& b) { return a.t_s < b.t_s; });
  return scenario;
}

SeatScenario SeatScenario::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open scenario file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

}  // namespace sim
