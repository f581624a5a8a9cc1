#include "fleet_sim/fleet_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cabin_sim/process.hpp"
#include "common/files.hpp"
#include "fleet/cut_proxy.hpp"
#include "fleet/local_postgres.hpp"
#include "fleet/pg.hpp"
#include "pki/authority.hpp"
#include "storage/cabin_store.hpp"

namespace fleet_sim {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

constexpr const char* kGroundName = "fleet.ground";

void write_file(const std::string& path, const std::string& text) {
  if (auto error = common::write_file_atomically(path, text)) throw std::runtime_error(*error);
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// The exit code of a process waited for up to `timeout` (stopped after it: -1).
int wait_exit(cabin_sim::Process& p, Clock::duration timeout, const std::atomic<bool>& stop) {
  const auto deadline = Clock::now() + timeout;
  while (p.running() && Clock::now() < deadline && !stop) {
    std::this_thread::sleep_for(milliseconds(50));
  }
  if (p.running()) {
    (void)p.stop(seconds(5));
    return -1;
  }
  const auto status = p.exit_status();
  return status && WIFEXITED(*status) ? WEXITSTATUS(*status) : -1;
}

// One aircraft on the ground and in the air: its files, its hub's database kept across legs.
struct Aircraft {
  std::string id{};
  std::string dir{};
  std::string db{};
  std::string seat_map{};
  std::string hub_config{};
  std::string socket{};
  int domain = 0;
};

// What the gates did, for the report.
struct SyncTotals {
  int runs = 0;
  int cuts = 0;
  int resumed_after_cut = 0;
  int failed = 0;
};

class FleetRun {
 public:
  FleetRun(const FleetOptions& o, const std::atomic<bool>& stop, std::ostream& progress)
      : o_(o), stop_(stop), progress_(progress), rng_(o.rotation.seed * 7919 + 17) {}

  ojson run() {
    const auto started = Clock::now();
    rotation_ = plan_rotation(o_.rotation);
    make_work_dir();
    start_ground();
    make_aircraft();
    for (int leg = 0; leg < o_.rotation.legs && !stop_; ++leg) {
      if (leg > 0) {
        for (Aircraft& a : aircraft_) departure_gate(a, leg);
      }
      fly(leg);
      for (Aircraft& a : aircraft_) arrival_gate(a, leg);
    }
    ojson report = make_report();
    report["wall_s"] = std::chrono::duration<double>(Clock::now() - started).count();
    stop_ground();
    const bool passed = report["passed"].get<bool>();
    if (passed && !o_.keep_work_dir && o_.work_dir.empty()) {
      std::error_code ignored;
      std::filesystem::remove_all(dir_, ignored);
      report["work_dir"] = nullptr;
    } else {
      report["work_dir"] = dir_;
    }
    return report;
  }

 private:
  void say(const std::string& line) {
    if (o_.progress) progress_ << "fleet-sim: " << line << "\n" << std::flush;
  }
  void error(const std::string& what) {
    errors_.push_back(what);
    say("error: " + what);
  }

  void make_work_dir() {
    if (o_.work_dir.empty()) {
      std::string templ = "/tmp/fleet-sim-XXXXXX";
      if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
      dir_ = templ;
    } else {
      dir_ = o_.work_dir;
      std::filesystem::create_directories(dir_);
      // The aircraft's databases and sync states live here: an earlier run's would be flown on.
      if (!std::filesystem::is_empty(dir_)) {
        throw std::runtime_error("--work-dir " + dir_ + " is not empty (an earlier run's?)");
      }
    }
  }

  // ---- the ground -------------------------------------------------------------------------------

  void start_ground() {
    auto pg = fleet::LocalPostgres::start({.bin_dir = o_.binaries.postgres_bin_dir});
    if (!pg.ok()) throw std::runtime_error("the ground's PostgreSQL: " + pg.error().message);
    postgres_.emplace(std::move(*pg));
    if (auto s = postgres_->create_database("fleet"); !s.ok()) {
      throw std::runtime_error("the ground's database: " + s.error().message);
    }
    conninfo_ = postgres_->conninfo("fleet");
    // The airline's two authorities and the ground's certificate (docs/fleet.md "Identities").
    const auto validity = pki::Validity::days_from(pki::Clock::now(), 30);
    aircraft_ca_ = pki::make_authority("aircraft-ca", "airline", validity);
    const auto ground_ca = pki::make_authority("ground-ca", "airline", validity);
    write_pair("aircraft-ca", aircraft_ca_);
    write_pair("ground-ca", ground_ca);
    write_pair("ground", pki::issue_certificate(ground_ca, kGroundName, "airline", validity));
    validity_ = validity;
    const std::string port_file = dir_ + "/fleet-server.port";
    server_ = std::make_unique<cabin_sim::Process>(
        std::vector<std::string>{o_.binaries.fleet_server, "--db", conninfo_, "--listen",
                                 "127.0.0.1:0", "--cert", dir_ + "/ground.pem", "--key",
                                 dir_ + "/ground.key", "--aircraft-ca", dir_ + "/aircraft-ca.pem",
                                 "--port-file", port_file},
        dir_ + "/fleet-server.log");
    const auto deadline = Clock::now() + seconds(30);
    std::uint16_t port = 0;
    while (port == 0 && Clock::now() < deadline && server_->running()) {
      if (auto text = common::read_file(port_file))
        port = static_cast<std::uint16_t>(std::stoi(*text));
      std::this_thread::sleep_for(milliseconds(20));
    }
    if (port == 0)
      throw std::runtime_error("fleet-server did not listen: " + server_->death_report());
    proxy_ = std::make_unique<fleet::CutProxy>(port);
    say("ground up: PostgreSQL on port " + std::to_string(postgres_->port()) +
        ", fleet-server on " + std::to_string(port) + " behind the cutting link on " +
        std::to_string(proxy_->port()));
  }

  void stop_ground() {
    proxy_.reset();
    if (server_) (void)server_->stop(seconds(5));
    server_.reset();
    if (postgres_) postgres_->stop();
  }

  void write_pair(const std::string& name, const pki::KeyedCertificate& c) {
    write_file(dir_ + "/" + name + ".pem", c.certificate_pem);
    write_file(dir_ + "/" + name + ".key", c.private_key_pem);
  }

  void make_aircraft() {
    for (int i = 0; i < o_.rotation.aircraft; ++i) {
      // A domain of its own per aircraft, in the air and at the gate.
      const int first = o_.first_domain >= 0 ? o_.first_domain : 100 + ::getpid() % 100;
      Aircraft a{.id = aircraft_id(i), .domain = first + i};
      a.dir = dir_ + "/" + a.id;
      std::filesystem::create_directories(a.dir);
      a.db = a.dir + "/hub.db";
      a.socket = a.dir + "/hub.sock";
      a.seat_map = a.dir + "/seats.txt";
      std::string seats = "# " + a.id + "'s cabin\n";
      for (int s = 0; s < o_.rotation.seats; ++s) seats += seat_id(s) + "\n";
      write_file(a.seat_map, seats);
      a.hub_config = a.dir + "/gate-hub.json";
      write_file(
          a.hub_config,
          json{{"seat_map", a.seat_map},
               {"control_socket", a.socket},
               {"dds", {{"profile", "loopback"}, {"profiles_file", o_.binaries.dds_profiles}}}}
              .dump(2));
      write_pair(a.id, pki::issue_certificate(aircraft_ca_, a.id, "airline", validity_));
      aircraft_.push_back(std::move(a));
    }
  }

  // ---- the legs ---------------------------------------------------------------------------------

  // The first leg ends with every unit's recalibration, so each has a set to take along.
  std::string scenario_for(const AircraftLeg& leg, int number) {
    if (!leg.recalibrate) return {};
    const std::string path = dir_ + "/leg-" + std::to_string(number + 1) + ".scn";
    const std::optional<std::string> normal =
        common::read_file(o_.scenario_dir + "/normal-flight.scn");
    if (!normal) throw std::runtime_error(o_.scenario_dir + "/normal-flight.scn: cannot read it");
    std::string text;
    double end_s = 0;
    std::istringstream lines(*normal);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string t;
      std::string action;
      if ((words >> t >> action) && action == "end") {
        end_s = std::stod(t);
        continue;
      }
      text += line + "\n";
    }
    text +=
        std::to_string(end_s) + " maintain recalibrate timeout_s=300  # before the units move\n";
    text += std::to_string(end_s + 60) + " end\n";
    write_file(path, text);
    return path;
  }

  void fly(int leg) {
    say("leg " + std::to_string(leg + 1) + ": " + std::to_string(aircraft_.size()) +
        " aircraft take off");
    std::vector<std::unique_ptr<cabin_sim::Process>> flights;
    std::vector<std::string> reports;
    for (std::size_t i = 0; i < aircraft_.size(); ++i) {
      const Aircraft& a = aircraft_[i];
      const AircraftLeg& plan = rotation_.legs[leg][i];
      const std::string tag = a.dir + "/leg-" + std::to_string(leg + 1);
      write_file(tag + ".passengers", passengers_text(plan));
      std::vector<std::string> argv = {o_.binaries.cabin_sim,
                                       "--seats",
                                       std::to_string(o_.rotation.seats),
                                       "--speed",
                                       number_text(o_.speed),
                                       "--seed",
                                       std::to_string(o_.rotation.seed * 100 + leg * 10 + i),
                                       "--domain",
                                       std::to_string(a.domain),
                                       "--hub-db",
                                       a.db,
                                       "--passengers",
                                       tag + ".passengers",
                                       "--work-dir",
                                       tag,
                                       "--report",
                                       tag + ".report.json",
                                       "--quiet"};
      for (const auto& [seat, serial] : plan.units) {
        argv.emplace_back("--unit");
        argv.push_back(seat + "=" + serial);
      }
      if (const std::string scn = scenario_for(plan, leg); !scn.empty()) {
        argv.emplace_back("--scenario");
        argv.push_back(scn);
      }
      flights.push_back(std::make_unique<cabin_sim::Process>(argv, tag + ".log"));
      reports.push_back(tag + ".report.json");
    }
    for (std::size_t i = 0; i < flights.size(); ++i) {
      const int code = wait_exit(*flights[i], seconds(1800), stop_);
      const json report = json::parse(common::read_file(reports[i]).value_or(""), nullptr, false);
      ojson flight = {{"aircraft", aircraft_[i].id}, {"leg", leg + 1}, {"exit_code", code}};
      std::vector<std::string> failed;
      if (report.is_object() && report.contains("checks")) {
        for (const auto& [name, check] : report["checks"].items()) {
          if (!check.value("passed", false)) failed.push_back(name);
        }
      } else {
        failed.emplace_back("no report");
      }
      flight["checks_failed"] = failed;
      if (code != 0 || !failed.empty()) {
        error(aircraft_[i].id + " leg " + std::to_string(leg + 1) + ": cabin-sim exited " +
              std::to_string(code) + (failed.empty() ? "" : ", checks failed: " + failed.front()) +
              " (" + flights[i]->log_path() + ")");
      }
      flights_.push_back(std::move(flight));
    }
  }

  // ---- the gates --------------------------------------------------------------------------------

  // The cabin at the gate: its hub up on the aircraft's database, answering its control socket.
  std::unique_ptr<cabin_sim::Process> start_gate_hub(const Aircraft& a, const std::string& tag) {
    auto hub = std::make_unique<cabin_sim::Process>(
        std::vector<std::string>{o_.binaries.cabin_hub, "--db", a.db, "--insecure", "--domain",
                                 std::to_string(a.domain), "--config", a.hub_config, "--profiles",
                                 o_.binaries.dds_profiles, "--control-socket", a.socket},
        a.dir + "/gate-hub-" + tag + ".log");
    const auto deadline = Clock::now() + seconds(30);
    while (Clock::now() < deadline && hub->running() && !stop_) {
      if (ctl(a, {"status"}, "gate-ctl-" + tag) == 0) return hub;
      std::this_thread::sleep_for(milliseconds(200));
    }
    error(a.id + ": the hub at the gate did not answer: " + hub->death_report());
    return nullptr;
  }

  int ctl(const Aircraft& a, const std::vector<std::string>& args, const std::string& tag) {
    std::vector<std::string> argv = {o_.binaries.cabin_ctl, "--control-socket", a.socket};
    argv.insert(argv.end(), args.begin(), args.end());
    cabin_sim::Process p(argv, a.dir + "/" + tag + ".log");
    return wait_exit(p, seconds(20), stop_);
  }

  // gate-sync --once through the cutting link, run again after each cut until it is confirmed.
  bool sync(const Aircraft& a, const std::string& tag) {
    std::uniform_real_distribution<double> coin(0.0, 1.0);
    std::uniform_int_distribution<std::int64_t> byte(100, 60000);
    bool cut_before = false;
    for (int run = 1; run <= o_.max_sync_runs && !stop_; ++run) {
      // The last run is never cut: the link comes back.
      const bool cut = run < o_.max_sync_runs && coin(rng_) < o_.cut_chance;
      proxy_->cut_after(cut ? byte(rng_) : fleet::CutProxy::kNever);
      const int cuts_before = proxy_->cuts();
      cabin_sim::Process p({o_.binaries.gate_sync,
                            "--hub-db",
                            a.db,
                            "--aircraft",
                            a.id,
                            "--state",
                            a.dir + "/gate-sync.json",
                            "--ground",
                            "127.0.0.1:" + std::to_string(proxy_->port()),
                            "--server-name",
                            kGroundName,
                            "--cert",
                            dir_ + "/" + a.id + ".pem",
                            "--key",
                            dir_ + "/" + a.id + ".key",
                            "--ground-ca",
                            dir_ + "/ground-ca.pem",
                            "--hub-socket",
                            a.socket,
                            "--period-ms",
                            "200",
                            "--once"},
                           a.dir + "/gate-sync-" + tag + "-" + std::to_string(run) + ".log");
      const int code = wait_exit(p, seconds(120), stop_);
      const bool was_cut = proxy_->cuts() > cuts_before;
      proxy_->cut_after(fleet::CutProxy::kNever);
      ++sync_.runs;
      sync_.cuts += was_cut ? 1 : 0;
      if (code == 0) {
        sync_.resumed_after_cut += cut_before ? 1 : 0;
        return true;
      }
      if (!was_cut) say(a.id + ": gate-sync exited " + std::to_string(code) + " with the link up");
      cut_before = cut_before || was_cut;
    }
    ++sync_.failed;
    error(a.id + " " + tag + ": gate-sync not confirmed after " + std::to_string(o_.max_sync_runs) +
          " runs");
    return false;
  }

  void arrival_gate(Aircraft& a, int leg) {
    const std::string tag = "arrival-" + std::to_string(leg + 1);
    auto hub = start_gate_hub(a, tag);
    if (!hub) return;
    if (sync(a, tag)) say(a.id + ": leg " + std::to_string(leg + 1) + " synced at the gate");
    (void)hub->stop(seconds(10));
  }

  // The next flight: boarding, the crew's manifest, its passengers' profiles from the ground.
  void departure_gate(Aircraft& a, int leg) {
    const std::string tag = "departure-" + std::to_string(leg + 1);
    const AircraftLeg& plan = rotation_.legs[leg][index_of(a)];
    auto hub = start_gate_hub(a, tag);
    if (!hub) return;
    if (ctl(a, {"phase", "boarding"}, tag + "-phase") != 0) error(a.id + ": boarding refused");
    const std::string manifest = a.dir + "/" + tag + ".manifest";
    write_file(manifest, manifest_text(plan));
    const std::size_t manifests = audit_count(a, "manifest");
    if (ctl(a, {"manifest", manifest}, tag + "-manifest") != 0) error(a.id + ": manifest refused");
    // The hub writes behind its answer; gate-sync reads the manifest from its file.
    for (int i = 0; i < 100 && audit_count(a, "manifest") == manifests; ++i) {
      std::this_thread::sleep_for(milliseconds(100));
    }
    (void)sync(a, tag);
    int warm = 0;
    for (const std::string& passenger : plan.returning) {
      bool learned = false;
      for (int i = 0; i < 50 && !learned; ++i) {
        learned = holds_learned_profile(a, passenger);
        if (!learned) std::this_thread::sleep_for(milliseconds(100));
      }
      warm += learned ? 1 : 0;
    }
    returning_ += static_cast<int>(plan.returning.size());
    started_warm_ += warm;
    say(a.id + ": boarding leg " + std::to_string(leg + 1) + ", " + std::to_string(warm) + " of " +
        std::to_string(plan.returning.size()) + " returning passengers warm");
    (void)hub->stop(seconds(10));
  }

  std::size_t index_of(const Aircraft& a) const {
    return static_cast<std::size_t>(&a - aircraft_.data());
  }

  std::optional<storage::CabinStore> open_hub_db(const Aircraft& a) {
    auto store = storage::CabinStore::open(a.db, {.database = {.read_only = true}});
    if (!store.ok()) return std::nullopt;
    return std::move(*store);
  }

  std::size_t audit_count(const Aircraft& a, const std::string& kind) {
    auto store = open_hub_db(a);
    if (!store) return 0;
    auto rows = store->audit({.kind = kind});
    return rows.ok() ? rows->size() : 0;
  }

  bool holds_learned_profile(const Aircraft& a, const std::string& passenger) {
    auto store = open_hub_db(a);
    if (!store) return false;
    auto profile = store->profile(passenger);
    if (!profile.ok()) return false;
    const json learned = json::parse(profile->learned_settings_json, nullptr, false);
    return learned.is_object() && learned.contains("air_spring_kpa");
  }

  // ---- the report -------------------------------------------------------------------------------

  ojson make_report();

  const FleetOptions& o_;
  const std::atomic<bool>& stop_;
  std::ostream& progress_;
  std::mt19937_64 rng_;
  Rotation rotation_;
  std::string dir_{};
  std::optional<fleet::LocalPostgres> postgres_;
  std::string conninfo_{};
  pki::KeyedCertificate aircraft_ca_;
  pki::Validity validity_{};
  std::unique_ptr<cabin_sim::Process> server_;
  std::unique_ptr<fleet::CutProxy> proxy_;
  std::vector<Aircraft> aircraft_{};
  std::vector<ojson> flights_{};
  std::vector<std::string> errors_{};
  SyncTotals sync_;
  int returning_ = 0;
  int started_warm_ = 0;
};

std::int64_t ground_count(fleet::pg::Connection& db, const char* sql, const std::string& aircraft) {
  auto r = db.run(sql, {aircraft});
  return r.ok() && r->rows() == 1 ? r->int64(0, 0) : -1;
}

ojson check(bool passed, std::string detail) {
  return {{"passed", passed}, {"detail", std::move(detail)}};
}

ojson FleetRun::make_report() {
  auto db = fleet::pg::Connection::connect(conninfo_);
  if (!db.ok()) throw std::runtime_error("the ground's database: " + db.error().message);
  std::int64_t produced = 0, on_ground = 0, lost = 0, duplicated = 0;
  std::int64_t audit_produced = 0, audit_on_ground = 0, contributions = 0, batches = 0;
  std::vector<std::string> lost_ids{};
  for (const Aircraft& a : aircraft_) {
    auto store = open_hub_db(a);
    if (!store) {
      error(a.id + ": its hub's database is not readable");
      continue;
    }
    auto history = store->history({});
    auto audit = store->audit({.limit = 1'000'000});
    auto ground =
        db->run("SELECT record_id FROM maintenance_records WHERE aircraft_id = $1", {a.id});
    if (!history.ok() || !audit.ok() || !ground.ok()) {
      error(a.id + ": the records could not be read");
      continue;
    }
    std::set<std::string> held;
    for (int r = 0; r < ground->rows(); ++r) held.insert(ground->text(r, 0));
    for (const storage::StoredRecord& r : *history) {
      ++produced;
      if (held.count(r.record_id) > 0) {
        ++on_ground;
      } else {
        ++lost;
        if (lost_ids.size() < 5) lost_ids.push_back(a.id + ":" + r.record_id);
      }
    }
    duplicated +=
        ground_count(*db, "SELECT count(*) FROM ingest_conflicts WHERE aircraft_id = $1", a.id);
    duplicated +=
        static_cast<std::int64_t>(ground->rows()) - static_cast<std::int64_t>(held.size());
    audit_produced += static_cast<std::int64_t>(audit->size());
    audit_on_ground +=
        ground_count(*db, "SELECT count(*) FROM cabin_audit WHERE aircraft_id = $1", a.id);
    contributions += ground_count(
        *db, "SELECT count(*) FROM profile_contributions WHERE aircraft_id = $1", a.id);
    // An aircraft that never synced has no sync_state row: no batch confirmed, not -1.
    batches += std::max<std::int64_t>(
        0, ground_count(*db, "SELECT confirmed_seq FROM sync_state WHERE aircraft_id = $1", a.id));
  }
  int followed = 0;
  ojson moves = ojson::array();
  for (const UnitMove& m : rotation_.moves) {
    std::string set_id;
    for (const Aircraft& a : aircraft_) {
      if (a.id != m.to_aircraft) continue;
      if (auto store = open_hub_db(a)) {
        if (auto set = store->latest_unit_calibration(m.unit_serial); set.ok())
          set_id = set->set_id;
      }
    }
    const bool came = set_id.rfind(m.from_aircraft + "/", 0) == 0;
    followed += came ? 1 : 0;
    moves.push_back({{"unit", m.unit_serial},
                     {"from", m.from_aircraft},
                     {"to", m.to_aircraft},
                     {"seat", m.seat_id},
                     {"set_in_new_hub", set_id.empty() ? ojson(nullptr) : ojson(set_id)}});
  }
  bool flights_ok = true;
  for (const ojson& f : flights_)
    flights_ok = flights_ok && f["exit_code"] == 0 && f["checks_failed"].empty();

  ojson checks = ojson::object();
  checks["every_leg_flew"] = check(
      flights_ok, std::to_string(flights_.size()) + " flights, " +
                      (flights_ok ? "every cabin-sim check passed" : "some failed: see flights"));
  checks["records_exactly_once"] =
      check(produced > 0 && lost == 0 && duplicated == 0,
            std::to_string(produced) + " produced, " + std::to_string(on_ground) +
                " on the ground, " + std::to_string(lost) + " lost, " + std::to_string(duplicated) +
                " duplicated" + (lost_ids.empty() ? "" : " (" + lost_ids.front() + ", ...)"));
  checks["audit_on_ground"] = check(audit_produced > 0 && audit_produced == audit_on_ground,
                                    std::to_string(audit_produced) + " audit rows in the hubs, " +
                                        std::to_string(audit_on_ground) + " on the ground");
  checks["returning_passengers_warm"] =
      check(returning_ > 0 && started_warm_ == returning_,
            std::to_string(started_warm_) + " of " + std::to_string(returning_) +
                " passengers who flew another aircraft boarded with their learned settings");
  checks["calibration_followed_unit"] =
      check(followed == static_cast<int>(rotation_.moves.size()),
            std::to_string(followed) + " of " + std::to_string(rotation_.moves.size()) +
                " moved units' calibration sets in their new aircraft's hub");
  checks["syncs_resumed_after_cuts"] =
      check(sync_.failed == 0 && (sync_.cuts == 0 || sync_.resumed_after_cut > 0),
            std::to_string(sync_.runs) + " gate-sync runs, " + std::to_string(sync_.cuts) +
                " cut mid-sync, " + std::to_string(sync_.resumed_after_cut) +
                " syncs confirmed after a cut, " + std::to_string(sync_.failed) + " not confirmed");
  bool passed = errors_.empty();
  for (const auto& [name, c] : checks.items()) passed = passed && c["passed"].get<bool>();

  ojson report;
  report["aircraft"] = o_.rotation.aircraft;
  report["legs"] = o_.rotation.legs;
  report["seats"] = o_.rotation.seats;
  report["seed"] = o_.rotation.seed;
  report["flights"] = static_cast<int>(flights_.size());
  report["records"] = {
      {"produced", produced}, {"on_ground", on_ground}, {"lost", lost}, {"duplicated", duplicated}};
  report["audit_rows"] = {{"produced", audit_produced}, {"on_ground", audit_on_ground}};
  report["profiles"] = {{"returning_passengers", returning_},
                        {"started_warm", started_warm_},
                        {"contributions_on_ground", contributions}};
  report["units_moved"] = {{"count", static_cast<int>(rotation_.moves.size())},
                           {"calibration_followed", followed},
                           {"moves", moves}};
  report["sync"] = {{"batches", batches},
                    {"runs", sync_.runs},
                    {"cut", sync_.cuts},
                    {"resumed_after_cut", sync_.resumed_after_cut}};
  report["flight_runs"] = flights_;
  report["checks"] = checks;
  report["errors"] = errors_;
  report["passed"] = passed;
  return report;
}

}  // namespace

ojson run_fleet(const FleetOptions& options, const std::atomic<bool>& stop,
                std::ostream& progress) {
  FleetRun run(options, stop, progress);
  return run.run();
}

}  // namespace fleet_sim
