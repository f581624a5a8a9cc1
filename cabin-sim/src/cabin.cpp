#include "cabin.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/files.hpp"
#include "hub_runtime/control_socket.hpp"

namespace cabin_sim {
namespace detail {
namespace {

constexpr int kControlTimeoutMs = 5000;
constexpr int kAgentStatusTimeoutMs = 2000;

void write_file(const std::string& path, const std::string& text) {
  if (auto error = common::write_file_atomically(path, text)) throw std::runtime_error(*error);
}

// The flight is compressed by speed: the hub's thresholds that are rates or durations of flight
// (not of the seat's physics or the network) scale with it, so a compressed climb is not taken
// for a decompression and a compressed cruise still counts as time in auto.
json hub_config(double speed, const std::string& dds_profile, const std::string& dds_profiles,
                const std::string& socket, const std::string& security_dir,
                const std::string& seat_map) {
  return {
      {"depressurization",
       {{"rate_limit_fpm", 2000.0 * speed},
        {"rate_window_ms", std::llround(std::max(1000.0, 10000.0 / speed))}}},
      {"pressure", {{"drift_duration_ms", std::llround(std::max(3000.0, 30000.0 / speed))}}},
      {"profiles", {{"min_auto_s", std::llround(std::max(1.0, 300.0 / speed))}}},
      {"dds",
       {{"profile", dds_profile}, {"profiles_file", dds_profiles}, {"security_dir", security_dir}}},
      {"seat_map", seat_map},
      {"control_socket", socket}};
}

json agent_config(const RunOptions& o, const SeatRun& s, int domain, const std::string& dds_profile,
                  const std::string& security_dir) {
  return {{"rate_hz", o.rate_hz},
          // Each simulated seat is a named unit, so the hub records the cabin's installations.
          {"unit_serial", s.plan.unit_serial},
          {"controller", {{"mode", "auto"}}},
          {"lockout", {{"source", "hub"}}},
          {"paths", {{"status_file", s.status_file}, {"control_socket", s.agent_socket}}},
          {"cabin",
           {{"domain_id", domain},
            {"dds_profile", dds_profile},
            {"profiles_file", o.binaries.dds_profiles},
            {"security_dir", security_dir},
            {"outbox", s.outbox},
            {"hub_silence_ms", kAgentHubSilenceMs}}},
          // The technician's rig for the maintenance campaign: the board simulator serves it.
          // Shorter holds than a technician's defaults, so a campaign fits in a test.
          {"maintenance",
           {{"rig_device", s.rig},
            {"calibration_out", s.calibration},
            {"recalibration", {{"settle_ms", 300.0}, {"measure_ms", 300.0}}},
            {"normalization", {{"settle_ms", 500.0}, {"measure_ms", 500.0}}},
            {"preconditioning", {{"cycles", 4}, {"hold_ms", 1000.0}}}}},
          {"logging", {{"format", "json"}}}};
}

}  // namespace

ojson Cabin::run() {
  prepare();
  ojson report;
  try {
    start();
    fly();
    report = finish();
  } catch (...) {
    stop_all();
    throw;
  }
  return report;
}

// ---- set-up -------------------------------------------------------------------------------------

void Cabin::prepare() {
  check_binaries();
  if (o_.speed <= 0 || !std::isfinite(o_.speed)) throw std::runtime_error("--speed must be > 0");
  if (const FlightAction* a = o_.scenario.needing_hosts();
      a != nullptr && o_.hosts != RunOptions::Hosts::kNetns) {
    throw std::runtime_error(o_.scenario.origin + ":" + std::to_string(a->line) + ": " + a->name +
                             " acts on the cabin's network: run it with --hosts netns");
  }
  if (!o_.panel.empty()) {
    parse_panel_address(o_.panel);  // throws, before anything starts
    if (o_.hosts == RunOptions::Hosts::kNetns) {
      throw std::runtime_error(
          "--panel runs beside the cabin on this machine: not with --hosts netns");
    }
  }
  if (o_.scenario.contains("lose_node") && !o_.discovery_backup) {
    throw std::runtime_error(o_.scenario.origin +
                             ": lose_node backup needs the backup discovery server: "
                             "--discovery server --discovery-backup --insecure");
  }
  plan_ = plan_cabin(o_.seats, o_.seed);
  try {
    if (!o_.passengers_file.empty()) {
      const std::optional<std::string> text = common::read_file(o_.passengers_file);
      if (!text) throw std::runtime_error(o_.passengers_file + ": cannot open the passengers file");
      seat_passengers(plan_, *text, o_.passengers_file);
    }
    install_units(plan_, o_.units);
  } catch (const std::invalid_argument& bad) {
    throw std::runtime_error(bad.what());
  }
  domain_ = o_.domain >= 0 ? o_.domain : 100 + static_cast<int>(::getpid() % 100);
  make_work_dir();
  db_ = o_.hub_db.empty() ? dir_ + "/cabin.db" : o_.hub_db;
  hub_socket_ = dir_ + "/hub.sock";
  hub_config_ = dir_ + "/hub.json";
  write_seat_map();
  if (o_.hosts == RunOptions::Hosts::kNetns) make_hosts();
  if (!o_.insecure) make_pki();
  write_hub_config();
  for (const SeatPlan& p : plan_) seats_.push_back(make_seat(p));
}

// The cabin's layout, for the hub (seat_map) and cabin-pki alike.
void Cabin::write_seat_map() {
  seat_map_ = dir_ + "/seats.txt";
  std::string text = "# the simulated cabin's seats\n";
  for (const SeatPlan& p : plan_) text += p.seat_id + "\n";
  write_file(seat_map_, text);
}

// A throwaway PKI for this flight: a cabin authority, an identity per node, the signed
// governance and permissions (cabin-pki init). Bounded: key generation takes milliseconds.
void Cabin::make_pki() {
  pki_dir_ = dir_ + "/pki";
  Process pki({o_.binaries.cabin_pki, "init", "--out", pki_dir_, "--seat-map", seat_map_, "--cabin",
               "cabin-sim"},
              dir_ + "/cabin-pki.log");
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (pki.running() && Clock::now() < deadline) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  if (pki.running() || !pki.exit_status() || !WIFEXITED(*pki.exit_status()) ||
      WEXITSTATUS(*pki.exit_status()) != 0) {
    throw std::runtime_error("cabin-pki could not make the flight's PKI: " + death_of(pki));
  }
}

std::string Cabin::security_dir_of(const std::string& node) const {
  return o_.insecure ? std::string{} : pki_dir_ + "/" + node;
}

void Cabin::check_binaries() const {
  std::vector<const std::string*> needed = {&o_.binaries.cabin_hub, &o_.binaries.seat_agent,
                                            &o_.binaries.seat_board_sim, &o_.binaries.dds_profiles};
  if (!o_.insecure) needed.push_back(&o_.binaries.cabin_pki);
  if (o_.discovery_backup) needed.push_back(&o_.binaries.cabin_discovery_server);
  if (!o_.panel.empty()) {
    needed.push_back(&o_.binaries.cabin_panel);
    needed.push_back(&o_.binaries.openssl);
  }
  for (const std::string* bin : needed) {
    if (bin->empty() || ::access(bin->c_str(), R_OK) != 0) {
      throw std::runtime_error("missing: '" + *bin + "' (build the project, or --bin-dir)");
    }
  }
}

std::string seat_host(const std::string& seat_id) {
  std::string host = "seat-" + seat_id;
  for (char& c : host) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return host;
}

// A computer per seat and one for the hub, as network namespaces on one bridge: the hub first.
void Cabin::make_hosts() {
  std::vector<std::string> names = {"hub"};
  for (const SeatPlan& p : plan_) names.push_back(seat_host(p.seat_id));
  if (o_.discovery_backup) names.emplace_back(kBackupHost);
  auto made = NetnsCabin::create(std::move(names));
  if (auto* why = std::get_if<std::string>(&made)) throw HostsError("--hosts netns: " + *why);
  hosts_.emplace(std::move(std::get<NetnsCabin>(made)));
}

std::vector<std::string> Cabin::on_host(const std::string& host,
                                        std::vector<std::string> argv) const {
  if (!hosts_) return argv;
  std::vector<std::string> out = hosts_->exec_prefix(host);
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

std::string Cabin::dds_profile() const {
  return o_.hosts == RunOptions::Hosts::kNetns ? "cabin" : "loopback";
}

void Cabin::make_work_dir() {
  if (o_.work_dir.empty()) {
    std::string templ = "/tmp/cabin-sim-XXXXXX";
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = templ;
    made_dir_ = true;
  } else {
    dir_ = o_.work_dir;
    std::filesystem::create_directories(dir_);
  }
}

void Cabin::write_hub_config() {
  write_file(hub_config_, hub_config(o_.speed, dds_profile(), o_.binaries.dds_profiles, hub_socket_,
                                     security_dir_of("cabin-hub"), seat_map_)
                              .dump(2));
}

std::unique_ptr<SeatRun> Cabin::make_seat(const SeatPlan& p) {
  auto s = std::make_unique<SeatRun>();
  s->plan = p;
  const std::string stem = dir_ + "/seat-" + p.seat_id;
  s->pty = stem + ".pty";
  s->rig = stem + ".rig";
  s->calibration = stem + ".calibration.json";
  s->events = stem + ".events.jsonl";
  s->agent_config = stem + ".agent.json";
  s->agent_socket = stem + ".sock";
  s->status_file = stem + ".status.json";
  s->outbox = stem + ".outbox.json";
  write_file(
      s->agent_config,
      agent_config(o_, *s, domain_, dds_profile(), security_dir_of("seat-" + p.seat_id)).dump(2));
  return s;
}

// ---- talking to the hub and the seats -----------------------------------------------------------

std::optional<json> Cabin::control(const std::string& request) {
  const cabin_hub::ControlReply r =
      cabin_hub::control_request(hub_socket_, request, kControlTimeoutMs);
  if (r.status != cabin_hub::ControlStatus::kOk) return std::nullopt;
  json answer = json::parse(r.line, nullptr, false);
  if (!answer.is_object()) return std::nullopt;
  return answer;
}

std::optional<json> Cabin::hub_command(json request, const std::string& what) {
  request["actor"] = "cabin-sim";
  const std::optional<json> answer = control(request.dump());
  if (!answer) {
    event(what + ": the hub did not answer");
    return std::nullopt;
  }
  if (!answer->value("ok", false)) {
    event(what + ": refused: " + answer->value("message", answer->dump()));
    return std::nullopt;
  }
  return (*answer)["result"];
}

std::optional<json> Cabin::hub_status() {
  if (hub_down_) return std::nullopt;
  std::optional<json> answer = control(R"({"cmd":"status"})");
  if (!answer || !answer->value("ok", false)) return std::nullopt;
  return (*answer)["result"];
}

std::optional<json> Cabin::agent_status(const SeatRun& s) {
  const cabin_hub::ControlReply r =
      cabin_hub::control_request(s.agent_socket, R"({"cmd":"status"})", kAgentStatusTimeoutMs);
  if (r.status != cabin_hub::ControlStatus::kOk) return std::nullopt;
  json answer = json::parse(r.line, nullptr, false);
  if (!answer.is_object() || !answer.value("ok", false)) return std::nullopt;
  return answer["status"];
}

void Cabin::board_event(SeatRun& s, const std::string& line_text) {
  if (!s.board->write_line(line_text)) {
    event("seat " + s.plan.seat_id + ": the board simulator did not take '" + line_text + "'");
  }
}

}  // namespace detail

nlohmann::ordered_json run_cabin(const RunOptions& options, const std::atomic<bool>& stop,
                                 std::ostream& progress) {
  detail::Cabin cabin(options, stop, progress);
  nlohmann::ordered_json report = cabin.run();
  if (options.progress) progress << "\n" << std::flush;
  return report;
}

}  // namespace cabin_sim
