#include "cabin_sim/flight_scenario.hpp"

#include <algorithm>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/files.hpp"
#include "common/numbers.hpp"

namespace cabin_sim {
namespace {

// The actions on the cabin's network (--hosts netns only), and the hosts their host= names.
const std::vector<std::string> kNetworkActions = {"net_loss", "net_cut", "lose_node"};
const std::vector<std::string> kNetworkHosts = {"hub", "backup"};

bool acts_on_network(const std::string& action) {
  return std::find(kNetworkActions.begin(), kNetworkActions.end(), action) != kNetworkActions.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

}  // namespace

double FlightAction::number(const std::string& key, double fallback) const {
  const auto it = params.find(key);
  if (it == params.end()) return fallback;
  return common::parse_number<double>(it->second).value_or(fallback);  // validated at parse time
}

std::string FlightAction::text(const std::string& key, const std::string& fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

const std::map<std::string, ActionSpec>& FlightScenario::actions_spec() {
  static const std::map<std::string, ActionSpec> spec = {
      // Passengers sit down one after the other over over_s; each is assigned on the hub.
      {"board", {false, {}, {"over_s"}, {"over_s"}}},
      // Passengers leave one after the other over over_s.
      {"deboard", {false, {}, {"over_s"}, {"over_s"}}},
      {"phase",
       {true,
        {"boarding", "taxi_out", "takeoff", "climb", "cruise", "descent", "approach", "landing",
         "taxi_in", "deboarding"},
        {},
        {}}},
      {"lockout", {true, {"on", "off"}, {"reason"}, {}}},
      // The cabin pressure from here: climb, cruise, descent (rates and times scaled by --speed).
      {"flight",
       {false,
        {},
        {"cruise_kpa", "climb_fpm", "cruise_s", "descent_fpm"},
        {"cruise_kpa", "climb_fpm", "cruise_s", "descent_fpm"}}},
      // Rapid decompression at every seat (physics: tau_s is not scaled).
      {"decompression", {false, {}, {"final_kpa", "tau_s"}, {"final_kpa", "tau_s"}}},
      {"cabin_sensor_drift", {false, {}, {"seat", "kpa_per_min"}, {"kpa_per_min"}}},
      {"supply_volts", {false, {}, {"seat", "volts"}, {"volts"}}},
      {"unplug", {false, {}, {"seat"}, {}}},
      {"replug", {false, {}, {"seat"}, {}}},
      {"kill_agent", {false, {}, {"seat"}, {}}},
      {"start_agent", {false, {}, {"seat"}, {}}},
      {"kill_hub", {false, {}, {}, {}}},
      {"start_hub", {false, {}, {}, {}}},
      {"reset", {false, {}, {"seat"}, {}}},  // a seat's latched faults, or every seat's
      {"reset_depressurization", {false, {}, {}, {}}},
      {"maintain",
       {true,
        {"recalibrate", "normalize", "precondition", "zero_check"},
        {"seat", "timeout_s"},
        {"timeout_s"}}},
      {"comfort", {true, {"before", "after"}, {}, {}}},
      // The system benchmark: count lockout on/off changes, each waited for until every seat has
      // acknowledged it (wall time, not scaled).
      {"toggle_lockouts", {false, {}, {"count", "gap_ms"}, {"count", "gap_ms"}}},
      // Faults on the wire (--hosts netns): a share of the packets dropped on every link, or on
      // the hub's, the backup's or some seats' links (percent=0 ends it)...
      {"net_loss", {false, {}, {"percent", "seat", "host"}, {"percent"}}},
      // ... a link down for wall_s wall seconds and up again (a seat's, the hub's or the
      // backup's) ...
      {"net_cut", {false, {}, {"seat", "host", "wall_s"}, {"wall_s"}}},
      // ... and the backup discovery server's node lost for good (process and link).
      {"lose_node", {true, {"backup"}, {}, {}}},
      {"end", {false, {}, {}, {}}},
  };
  return spec;
}

FlightScenario FlightScenario::load(const std::string& path) {
  const std::optional<std::string> text = common::read_file(path);
  if (!text) throw std::runtime_error(path + ": cannot open the scenario file");
  return parse(*text, path);
}

FlightScenario FlightScenario::parse(const std::string& text, const std::string& origin) {
  FlightScenario scenario;
  scenario.origin = origin;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(origin + ":" + std::to_string(number) + ": " + what);
  };
  while (std::getline(lines, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string time_text;
    if (!(words >> time_text)) continue;
    FlightAction action;
    action.line = number;
    const std::optional<double> t_s = common::parse_number<double>(time_text);
    if (!t_s || *t_s < 0) fail("'" + time_text + "' is not a time in seconds >= 0");
    action.t_s = *t_s;
    if (!(words >> action.name)) fail("an action must follow the time");
    const auto spec_it = actions_spec().find(action.name);
    if (spec_it == actions_spec().end()) {
      std::vector<std::string> names;
      for (const auto& [name, spec] : actions_spec()) names.push_back(name);
      fail("unknown action '" + action.name + "' (known: " + joined(names) + ")");
    }
    const ActionSpec& spec = spec_it->second;
    for (std::string word; words >> word;) {
      const auto eq = word.find('=');
      if (eq == std::string::npos) {
        if (!spec.positional || !action.arg.empty()) {
          fail("unexpected '" + word + "' for " + action.name);
        }
        const auto& allowed = spec.positional_values;
        if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), word) == allowed.end()) {
          fail("'" + word + "' for " + action.name + " (expected one of: " + joined(allowed) + ")");
        }
        action.arg = word;
        continue;
      }
      const std::string key = word.substr(0, eq);
      const std::string value = word.substr(eq + 1);
      if (std::find(spec.keys.begin(), spec.keys.end(), key) == spec.keys.end()) {
        fail("unknown key '" + key + "' for " + action.name +
             (spec.keys.empty() ? " (it takes none)" : " (keys: " + joined(spec.keys) + ")"));
      }
      if (std::find(spec.numeric_keys.begin(), spec.numeric_keys.end(), key) !=
              spec.numeric_keys.end() &&
          !common::parse_number<double>(value)) {
        fail(key + "='" + value + "' is not a number");
      }
      if (key == "host" &&
          std::find(kNetworkHosts.begin(), kNetworkHosts.end(), value) == kNetworkHosts.end()) {
        fail("host='" + value + "' for " + action.name +
             " (expected one of: " + joined(kNetworkHosts) + ")");
      }
      if (!action.params.emplace(key, value).second) fail("key '" + key + "' given twice");
    }
    if (action.has("seat") && action.has("host")) {
      fail(action.name + " takes seat= or host=, not both");
    }
    if (spec.positional && action.arg.empty()) {
      fail(action.name + " needs " +
           (spec.positional_values.empty() ? "an argument" : joined(spec.positional_values)));
    }
    if (action.name == "net_loss") {
      const double percent = action.number("percent", -1);
      if (!(percent >= 0 && percent <= 100)) fail("net_loss needs percent= from 0 to 100");
    }
    if (action.name == "net_cut" && !(action.number("wall_s", 30) > 0)) {
      fail("net_cut wall_s= must be above 0");
    }
    if (action.name == "lockout" && action.arg == "on" && !action.has("reason")) {
      action.params["reason"] = "crew";
    }
    scenario.actions.push_back(std::move(action));
  }
  if (scenario.actions.empty()) {
    throw std::runtime_error(origin + ": the scenario has no actions");
  }
  std::stable_sort(scenario.actions.begin(), scenario.actions.end(),
                   [](const FlightAction& a, const FlightAction& b) { return a.t_s < b.t_s; });
  return scenario;
}

bool FlightScenario::contains(const std::string& action) const {
  return std::any_of(actions.begin(), actions.end(),
                     [&](const FlightAction& a) { return a.name == action; });
}

const FlightAction* FlightScenario::needing_hosts() const {
  for (const FlightAction& a : actions) {
    if (acts_on_network(a.name)) return &a;
  }
  return nullptr;
}

double FlightScenario::end_s() const {
  for (const FlightAction& a : actions) {
    if (a.name == "end") return a.t_s;
  }
  return actions.empty() ? 0.0 : actions.back().t_s;
}

}  // namespace cabin_sim
