#include "hub_service/hub_config.hpp"

#include <cstddef>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/config_table.hpp"
#include "common/local_control.hpp"
#include "hub_core/isa.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;

using Table = common::ConfigTable<HubConfig>;
using common::closed;

// Every key of the file, in the order of config/cabin-hub.example.json.
Table make_table() {
  const auto depressurization = [](auto member) {
    return common::at(&HubConfig::depressurization, member);
  };
  const auto pressure = [](auto member) { return common::at(&HubConfig::pressure, member); };
  const auto profiles = [](auto member) { return common::at(&HubConfig::profiles, member); };
  const auto control = [](auto member) { return common::at(&HubConfig::control_groups, member); };
  using D = DepressurizationConfig;
  using P = AggregatorConfig;
  std::vector<std::string> phases;
  for (std::size_t i = 0; i < kFlightPhaseCount; ++i) {
    phases.emplace_back(to_string(static_cast<FlightPhase>(i)));
  }

  return Table(
      {
          Table::number("depressurization.level_limit_ft", depressurization(&D::level_limit_ft),
                        closed(1000, 40'000), "ft",
                        "cabin altitude above this is a depressurization"),
          Table::converted_number(
              "depressurization.level_limit_kpa", closed(20, 100), "kPa",
              "the same limit as a cabin pressure (ISA): below this; not with `level_limit_ft`",
              [](const HubConfig& c) {
                return json(pressure_at_altitude_kpa(c.depressurization.level_limit_ft));
              },
              [](HubConfig& c, const json& v) {
                c.depressurization.level_limit_ft = pressure_altitude_ft(v.get<double>());
              })
              .not_in_defaults(),
          Table::number("depressurization.level_confirm_ms", depressurization(&D::level_confirm_ms),
                        closed(0, 60'000), "ms",
                        "above the limit this long latches it (one noisy estimate is not enough)"),
          Table::number("depressurization.rate_limit_fpm", depressurization(&D::rate_limit_fpm),
                        closed(100, 1e6), "ft/min",
                        "a cabin climb faster than this is a depressurization"),
          Table::number("depressurization.rate_window_ms", depressurization(&D::rate_window_ms),
                        closed(1000, 600'000), "ms",
                        "the climb rate is the Theil-Sen slope over this window"),
          Table::number("depressurization.min_window_coverage",
                        depressurization(&D::min_window_coverage), closed(0.1, 1), "",
                        "the samples must span this share of the window"),
          Table::boolean("depressurization.lockout", &HubConfig::depressurization_lockout,
                         "a latched depressurization also orders an emergency lockout"),
          Table::number("pressure.stale_after_ms", pressure(&P::stale_after_ms),
                        closed(100, 600'000), "ms", "a seat's reading older than this is ignored"),
          Table::number("pressure.reject_sigmas", pressure(&P::reject_sigmas), closed(1, 100), "",
                        "a reading beyond this many robust sigmas (1.4826 MAD) is an outlier"),
          Table::number("pressure.min_reject_kpa", pressure(&P::min_reject_kpa), closed(0, 50),
                        "kPa", "a reading this close to the median is never an outlier"),
          Table::number("pressure.drift_threshold_kpa", pressure(&P::drift_threshold_kpa),
                        closed(0.01, 50), "kPa", "a reading this far from the median is off"),
          Table::number("pressure.drift_duration_ms", pressure(&P::drift_duration_ms),
                        closed(1000, 86'400'000), "ms", "off for this long: one drift finding"),
          Table::number("pressure.min_seats", pressure(&P::min_seats), closed(1, 1000), "",
                        "fewer usable readings: no cabin pressure estimate"),
          Table::word_list(
              "lockout_phases", phases, "phase name",
              "the phases with an automatic lockout; the list replaces the default set",
              [phases](const HubConfig& c) {
                json out = json::array();
                for (std::size_t i = 0; i < phases.size(); ++i) {
                  if (c.phases.phase_lockout.at(i)) out.push_back(phases[i]);
                }
                return out;
              },
              [](HubConfig& c, const json& v) {
                c.phases.phase_lockout.fill(false);
                for (const json& name : v) {
                  c.phases.phase_lockout.at(static_cast<std::size_t>(
                      *parse_flight_phase(name.get<std::string>()))) = true;
                }
              }),
          Table::number("silence_timeout_ms",
                        common::at(&HubConfig::compliance, &ComplianceConfig::silent_after_ms),
                        closed(100, 600'000), "ms", "no status from a seat for this long: silent"),
          Table::number("state_period_ms", &HubConfig::state_period_ms, closed(100, 60'000), "ms",
                        "`CabinState` refresh and pressure aggregation period"),
          Table::number("command_valid_ms", &HubConfig::command_valid_ms, closed(100, 3'600'000),
                        "ms", "a `SeatCommand` is valid this long after it is issued"),
          Table::number("profiles.min_auto_s", profiles(&ProfileLimits::min_auto_s),
                        closed(0, 86'400), "s",
                        "time in automatic mode a flight needs to count in a profile"),
          Table::number("profiles.learn_weight", profiles(&ProfileLimits::learn_weight),
                        closed(0, 1), "", "the share of a new flight in the learned values"),
          Table::number("storage.busy_timeout_ms", &HubConfig::db_busy_timeout_ms,
                        closed(0, 60'000), "ms",
                        "a busy write waits this long per attempt, then is retried later"),
          Table::number("storage.retry_min_ms", &HubConfig::retry_min_ms, closed(10, 60'000), "ms",
                        "the first back-off of a retried write; it doubles up to `retry_max_ms`"),
          Table::number("storage.retry_max_ms", &HubConfig::retry_max_ms, closed(10, 600'000), "ms",
                        "the longest back-off; not below `retry_min_ms`"),
          Table::number("storage.max_queued_writes", &HubConfig::max_queued_writes,
                        closed(100, 1'000'000), "",
                        "writes queued at most; beyond it a seat's record waits on the seat, "
                        "which sends it again"),
          Table::number("storage.alarm_after_ms", &HubConfig::storage_alarm_after_ms,
                        closed(100, 600'000), "ms",
                        "a database busy this long raises the storage alarm (any other failure "
                        "raises it at once)"),
          Table::number("storage.seat_seen_write_ms", &HubConfig::seat_seen_write_ms,
                        closed(1000, 86'400'000), "ms",
                        "how often a seat's `last_seen_ms` is written to the database"),
          Table::string_choice("dds.profile", &HubConfig::dds_profile, {"loopback", "cabin"},
                               "the DDS participant profile; `--dds-profile` overrides"),
          Table::path("dds.profiles_file", &HubConfig::dds_profiles_file,
                      "Fast DDS XML profiles; empty: `$FASTRTPS_DEFAULT_PROFILES_FILE`, else the "
                      "source tree's `proto/config/cabin-dds.xml`; `--profiles` overrides"),
          Table::path("dds.security_dir", &HubConfig::dds_security_dir,
                      "the hub's node directory made by `cabin-pki` (DDS Security); empty: the "
                      "hub refuses to start unless `--insecure`; `--security` overrides"),
          Table::string_choice(
              "dds.discovery", &HubConfig::dds_discovery, {"simple", "hub_peers", "server"},
              "`simple`: every node finds every node; `hub_peers`: simple discovery, the hub "
              "listening at its entry of `discovery_servers` for the seats, which announce "
              "themselves to the hub's nodes only and so find (and authenticate) the hub "
              "only; `server`: the hub is a Fast DDS discovery server and each seat (a "
              "client) finds the hub only, not with DDS Security on Fast DDS 2.9 "
              "(docs/cabin-network.md \"Discovery\"); `--discovery` overrides"),
          Table::text("dds.discovery_servers", &HubConfig::dds_discovery_servers,
                      "`address:port` comma-separated, the same list on every node: with "
                      "`hub_peers` the hub's nodes (the hub, a backup), with `server` the "
                      "cabin's discovery servers in server-id order; needed with either; "
                      "`--discovery-servers` overrides"),
          Table::number("dds.discovery_server_id", &HubConfig::dds_discovery_server_id,
                        closed(0, proto::kMaxDiscoveryServers - 1), "",
                        "with `hub_peers` or `server`: the hub's entry in `discovery_servers` "
                        "(where it listens); `--discovery-server-id` overrides"),
          Table::path("seat_map", &HubConfig::seat_map_file,
                      "the cabin's seats, one id per line (`#` comments); a seat not in it is "
                      "never registered; empty: every seat the PKI admits is"),
          Table::path("control_socket", &HubConfig::control_socket,
                      "empty: `/run/cabin-hub/cabin-hub-<domain>.sock` (the directory made 0750 "
                      "if missing, refused if looser or another user's); `--control-socket` "
                      "overrides"),
          Table::names("control.read_groups", control(&common::PermissionGroups::read),
                       "group name",
                       "groups that may read (`status`, `ping`); empty: anyone who can connect "
                       "may; not empty: only these and the levels above"),
          Table::names("control.crew_groups", control(&common::PermissionGroups::crew),
                       "group name",
                       "groups that may also set the phase and the lockout, assign and clear "
                       "passengers"),
          Table::names("control.maintenance_groups",
                       control(&common::PermissionGroups::maintenance), "group name",
                       "groups that may do everything: also maintenance procedures, fault and "
                       "depressurization resets; root and the hub's own user always may"),
      },
      common::Wording::kIntervals);
}

const Table& table() {
  static const Table kTable = make_table();
  return kTable;
}

}  // namespace

HubConfig parse_hub_config(std::string_view json_text, std::string_view source) {
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, out_of_range for a number like 1e999
    throw HubConfigError(std::string(source) + ": not valid JSON: " + e.what());
  }
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw HubConfigError(std::string(source) + ": " + key + ": " + what);
  };
  HubConfig config;
  try {
    table().read(doc, config);
  } catch (const common::ParameterError& e) {
    fail(e.path(), e.problem());
  }
  // The checks between keys.
  if (const auto d = doc.find("depressurization");
      d != doc.end() && d->contains("level_limit_ft") && d->contains("level_limit_kpa")) {
    fail("depressurization.level_limit_kpa", "give level_limit_ft or level_limit_kpa, not both");
  }
  if (config.retry_max_ms < config.retry_min_ms) {
    fail("storage.retry_max_ms", "must not be below retry_min_ms");
  }
  try {  // a group name that is not on this host would lock its members out silently
    (void)common::PermissionPolicy::resolve(config.control_groups, "control.", 0);
  } catch (const common::ParameterError& e) {
    fail(e.path(), e.problem());
  }
  try {
    (void)hub_discovery(config);
  } catch (const HubConfigError& e) {
    throw HubConfigError(std::string(source) + ": " + e.what());
  }
  return config;
}

proto::Discovery hub_discovery(const HubConfig& config) {
  proto::Discovery discovery;
  std::string why;
  const auto servers = proto::parse_discovery_servers(config.dds_discovery_servers, &why);
  if (!servers) throw HubConfigError("dds.discovery_servers: " + why);
  discovery.servers = *servers;
  discovery.server_id = config.dds_discovery_server_id;
  if (config.dds_discovery == "simple") return discovery;
  discovery.mode = config.dds_discovery == "hub_peers" ? proto::DiscoveryMode::kHubPeers
                                                       : proto::DiscoveryMode::kServer;
  if (discovery.servers.empty()) {
    throw HubConfigError("dds.discovery_servers: needed with dds.discovery " +
                         config.dds_discovery);
  }
  if (static_cast<std::size_t>(discovery.server_id) >= discovery.servers.size()) {
    throw HubConfigError("dds.discovery_server_id: " + std::to_string(discovery.server_id) +
                         " is not an entry of the " + std::to_string(discovery.servers.size()) +
                         " discovery_servers");
  }
  return discovery;
}

HubConfig load_hub_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HubConfigError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  return parse_hub_config(text.str(), path);
}

std::string default_hub_config_json() { return table().defaults_json(); }

std::string hub_config_reference_markdown() { return table().reference_markdown(); }

}  // namespace cabin_hub
