#include "hub_service/hub_config.hpp"

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "hub_core/isa.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;

// Reads one JSON object, remembering which keys were used, so the rest can be refused.
class Section {
 public:
  Section(const json& value, std::string path, std::string_view source)
      : value_(value), path_(std::move(path)), source_(source) {
    if (!value_.is_object()) fail(path_.empty() ? "the file" : path_, "expected an object");
  }

  // The allowed keys; anything else is an error naming the key.
  void only(std::initializer_list<std::string_view> keys) const {
    const std::set<std::string_view> allowed(keys);
    for (const auto& [key, unused] : value_.items()) {
      if (allowed.count(key) == 0) {
        std::string list;
        for (std::string_view k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(name(key), "unknown key (allowed here: " + list + ")");
      }
    }
  }

  bool has(std::string_view key) const { return value_.contains(key); }

  void number(std::string_view key, double& out, double lo, double hi) const {
    const json* v = find(key);
    if (v == nullptr) return;
    if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() < lo ||
        v->get<double>() > hi) {
      fail(name(key),
           "expected a number in [" + text(lo) + ", " + text(hi) + "], got " + v->dump());
    }
    out = v->get<double>();
  }

  template <typename Int>
  void integer(std::string_view key, Int& out, std::int64_t lo, std::int64_t hi) const {
    const json* v = find(key);
    if (v == nullptr) return;
    if (!v->is_number_integer() || v->get<std::int64_t>() < lo || v->get<std::int64_t>() > hi) {
      fail(name(key), "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], got " + v->dump());
    }
    out = static_cast<Int>(v->get<std::int64_t>());
  }

  void boolean(std::string_view key, bool& out) const {
    const json* v = find(key);
    if (v == nullptr) return;
    if (!v->is_boolean()) fail(name(key), "expected true or false, got " + v->dump());
    out = v->get<bool>();
  }

  void string(std::string_view key, std::string& out,
              std::initializer_list<std::string_view> choices = {}) const {
    const json* v = find(key);
    if (v == nullptr) return;
    if (!v->is_string()) fail(name(key), "expected a string, got " + v->dump());
    const std::string s = v->get<std::string>();
    if (choices.size() > 0) {
      bool ok = false;
      std::string list;
      for (std::string_view c : choices) {
        ok = ok || c == s;
        list += (list.empty() ? "" : ", ") + std::string(c);
      }
      if (!ok) fail(name(key), "expected one of " + list + ", got " + v->dump());
    }
    out = s;
  }

  Section child(std::string_view key) const { return Section(value_.at(key), name(key), source_); }
  const json* find(std::string_view key) const {
    auto it = value_.find(key);
    return it == value_.end() ? nullptr : &*it;
  }
  std::string name(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw HubConfigError(std::string(source_) + ": " + where + ": " + what);
  }

 private:
  static std::string text(double v) {
    std::ostringstream out;
    out << v;
    return out.str();
  }
  const json& value_;
  std::string path_;
  std::string_view source_;
};

void read_depressurization(const Section& s, HubConfig& config) {
  s.only({"level_limit_ft", "level_limit_kpa", "level_confirm_ms", "rate_limit_fpm",
          "rate_window_ms", "min_window_coverage", "lockout"});
  DepressurizationConfig& d = config.depressurization;
  if (s.has("level_limit_ft") && s.has("level_limit_kpa")) {
    s.fail(s.name("level_limit_kpa"), "give level_limit_ft or level_limit_kpa, not both");
  }
  s.number("level_limit_ft", d.level_limit_ft, 1000.0, 40'000.0);
  if (s.has("level_limit_kpa")) {
    double kpa = 0.0;
    s.number("level_limit_kpa", kpa, 20.0, 100.0);
    d.level_limit_ft = pressure_altitude_ft(kpa);
  }
  s.integer("level_confirm_ms", d.level_confirm_ms, 0, 60'000);
  s.number("rate_limit_fpm", d.rate_limit_fpm, 100.0, 1e6);
  s.integer("rate_window_ms", d.rate_window_ms, 1000, 600'000);
  s.number("min_window_coverage", d.min_window_coverage, 0.1, 1.0);
  s.boolean("lockout", config.depressurization_lockout);
}

void read_pressure(const Section& s, AggregatorConfig& p) {
  s.only({"stale_after_ms", "reject_sigmas", "min_reject_kpa", "drift_threshold_kpa",
          "drift_duration_ms", "min_seats"});
  s.integer("stale_after_ms", p.stale_after_ms, 100, 600'000);
  s.number("reject_sigmas", p.reject_sigmas, 1.0, 100.0);
  s.number("min_reject_kpa", p.min_reject_kpa, 0.0, 50.0);
  s.number("drift_threshold_kpa", p.drift_threshold_kpa, 0.01, 50.0);
  s.integer("drift_duration_ms", p.drift_duration_ms, 1000, 86'400'000);
  s.integer("min_seats", p.min_seats, 1, 1000);
}

void read_lockout_phases(const Section& root, FlightPhaseConfig& phases) {
  const json* v = root.find("lockout_phases");
  if (v == nullptr) return;
  const std::string where = root.name("lockout_phases");
  if (!v->is_array()) root.fail(where, "expected an array of phase names, got " + v->dump());
  phases.phase_lockout.fill(false);
  for (std::size_t i = 0; i < v->size(); ++i) {
    const json& item = (*v)[i];
    const auto phase =
        item.is_string() ? parse_flight_phase(item.get<std::string>()) : std::nullopt;
    if (!phase) {
      root.fail(where + "[" + std::to_string(i) + "]",
                "expected a phase name (boarding, taxi_out, takeoff, climb, cruise, descent, "
                "approach, landing, taxi_in, deboarding), got " +
                    item.dump());
    }
    phases.phase_lockout.at(static_cast<std::size_t>(*phase)) = true;
  }
}

}  // namespace

HubConfig parse_hub_config(std::string_view json_text, std::string_view source) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw HubConfigError(std::string(source) + ": not valid JSON: " + e.what());
  }
  HubConfig config;
  const Section root(doc, "", source);
  root.only({"depressurization", "pressure", "lockout_phases", "silence_timeout_ms",
             "state_period_ms", "command_valid_ms", "profiles", "storage", "dds",
             "control_socket"});
  if (root.has("depressurization")) read_depressurization(root.child("depressurization"), config);
  if (root.has("pressure")) read_pressure(root.child("pressure"), config.pressure);
  read_lockout_phases(root, config.phases);
  root.integer("silence_timeout_ms", config.compliance.silent_after_ms, 100, 600'000);
  root.integer("state_period_ms", config.state_period_ms, 100, 60'000);
  root.integer("command_valid_ms", config.command_valid_ms, 100, 3'600'000);
  if (root.has("profiles")) {
    const Section s = root.child("profiles");
    s.only({"min_auto_s", "learn_weight"});
    s.integer("min_auto_s", config.profiles.min_auto_s, 0, 86'400);
    s.number("learn_weight", config.profiles.learn_weight, 0.0, 1.0);
  }
  if (root.has("storage")) {
    const Section s = root.child("storage");
    s.only({"busy_timeout_ms", "retry_min_ms", "retry_max_ms", "seat_seen_write_ms"});
    s.integer("busy_timeout_ms", config.db_busy_timeout_ms, 0, 60'000);
    s.integer("retry_min_ms", config.retry_min_ms, 10, 60'000);
    s.integer("retry_max_ms", config.retry_max_ms, 10, 600'000);
    s.integer("seat_seen_write_ms", config.seat_seen_write_ms, 1000, 86'400'000);
    if (config.retry_max_ms < config.retry_min_ms) {
      s.fail(s.name("retry_max_ms"), "must not be below retry_min_ms");
    }
  }
  if (root.has("dds")) {
    const Section s = root.child("dds");
    s.only({"profile", "profiles_file"});
    s.string("profile", config.dds_profile, {"loopback", "cabin"});
    s.string("profiles_file", config.dds_profiles_file);
  }
  root.string("control_socket", config.control_socket);
  return config;
}

HubConfig load_hub_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HubConfigError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_hub_config(text.str(), path);
}

}  // namespace cabin_hub
