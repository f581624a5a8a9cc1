// cabin-seat-swarm: many light seats in one process, for measuring the hub and the network at
// widebody sizes without running a physics model per seat.
//
//   cabin-seat-swarm --domain 42 --seats 1A-30K --pki /tmp/cabin-pki --report swarm.json
//   cabin-seat-swarm --domain 42 --seats 1A-3K --insecure --discovery hub_peers
//                    --discovery-servers 127.0.0.1:17900   # the hub's node, same command
//
// Each seat is its own DDS participant with the seat's identity (its cabin-pki node directory,
// or none with --insecure), the seat's real topics and QoS: it publishes a SeatStatus at 2 Hz and
// at once on every CabinState, acknowledging its lockout_seq with the air-springs vented, and
// answers every SeatCommand for it with an ok CommandResult. It never records, calibrates or
// reads a board. Discovery as a seat-agent's (--discovery simple|hub_peers, proto::seat_discovery).
// Runs until SIGTERM/SIGINT or --duration-s, then writes the report: per seat the time from its
// start until its status writer and state reader matched the hub and until it heard the hub's
// first CabinState, the lockouts it acknowledged, and the remote participants and endpoints its
// discovery knows; for the process its RSS and PSS, divided by the seats it runs, and what the
// seats added to the process's RSS and PSS before the first participant, per seat.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/files.hpp"
#include "common/version.hpp"
#include "pki/error.hpp"
#include "pki/names.hpp"
#include "proto/dds.hpp"
#include "proto/discovery.hpp"
#include "proto/samples.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop = true; }

constexpr auto kStatusPeriod = std::chrono::milliseconds(500);

struct SwarmOptions {
  int domain = 0;
  std::string profiles = CABIN_SIM_DDS_PROFILES;
  std::string seats;
  std::string pki_dir;  // <pki_dir>/seat-<id> per seat; empty with --insecure
  bool insecure = false;
  std::string network = "loopback";
  proto::Discovery discovery;  // a seat's: simple, or hub_peers toward the hub (kNotListed)
  double duration_s = 0;       // 0: until a signal
  std::string report_path;
};

class SwarmSeat {
 public:
  SwarmSeat(const SwarmOptions& o, const std::string& seat_id)
      : seat_id_(seat_id),
        started_(Clock::now()),
        participant_(participant_options(o, seat_id)),
        status_pub_(participant_),
        result_pub_(participant_),
        state_sub_(participant_,
                   [this](const cabin::CabinState& s, const proto::SampleMeta&) { on_state(s); }),
        command_sub_(
            participant_, proto::OnlySeat{seat_id},
            [this](const cabin::SeatCommand& c, const proto::SampleMeta&) { on_command(c); }) {}

  void tick(Clock::time_point now) {
    // Not under mutex_: matched() waits for the reader's lock, which Fast DDS holds while on_state
    // waits for mutex_.
    if (!matched_ && status_pub_.matched() > 0 && state_sub_.matched() > 0) {
      matched_ = true;
      std::lock_guard<std::mutex> lock(mutex_);
      matched_ms_ = std::chrono::duration<double, std::milli>(now - started_).count();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (now < next_status_) return;
    publish_status();
    next_status_ = now + kStatusPeriod;
  }

  json report() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const proto::DiscoveredEndpoints endpoints = participant_.discovered_endpoints();
    json r = {{"seat", seat_id_},
              {"lockouts_acknowledged", lockouts_acknowledged_},
              {"remote_participants", participant_.discovered_participants().size()},
              {"remote_writers", endpoints.writers},
              {"remote_readers", endpoints.readers},
              {"remote_endpoints", endpoints.writers + endpoints.readers}};
    if (matched_ms_) r["matched_ms"] = *matched_ms_;
    if (first_state_ms_) r["first_state_ms"] = *first_state_ms_;
    return r;
  }
  std::optional<double> first_state_ms() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return first_state_ms_;
  }
  std::optional<double> matched_ms() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return matched_ms_;
  }

 private:
  static proto::ParticipantOptions participant_options(const SwarmOptions& o,
                                                       const std::string& seat_id) {
    proto::ParticipantOptions p;
    p.domain_id = o.domain;
    p.network = o.network == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback;
    p.name = "swarm-seat-" + seat_id;
    p.profiles_file = o.profiles;
    p.role = proto::Role::kSeat;
    p.seat_id = seat_id;
    if (!o.insecure) p.security_dir = o.pki_dir + "/seat-" + seat_id;
    p.discovery = o.discovery;
    return p;
  }

  void publish_status() {  // with mutex_ held
    cabin::SeatStatus s = proto::make_seat_status(seat_id_, proto::wall_clock_ms());
    s.sample_seq(++seq_);
    if (state_) {
      s.acked_lockout_seq(state_->lockout_seq());
      s.mode(state_->lockout_active() ? cabin::MODE_LOCKED : cabin::MODE_AUTO);
    }
    s.compressor_off(true);
    s.lockout_compliant(true);
    status_pub_.write(s);
  }

  void on_state(const cabin::CabinState& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!first_state_ms_) {
      first_state_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
    }
    const bool new_seq = !state_ || state_->lockout_seq() != s.lockout_seq();
    state_ = s;
    if (new_seq) {
      ++lockouts_acknowledged_;
      publish_status();
    }
  }

  void on_command(const cabin::SeatCommand& c) {
    std::lock_guard<std::mutex> lock(mutex_);
    cabin::CommandResult r;
    r.seat_id(seat_id_);
    r.command_id(c.command_id());
    r.kind(c.kind());
    r.ok(true);
    r.agent_time_ms(proto::wall_clock_ms());
    result_pub_.write(r);
  }

  std::string seat_id_;
  Clock::time_point started_;
  proto::Participant participant_;
  proto::Publisher<cabin::SeatStatus> status_pub_;
  proto::Publisher<cabin::CommandResult> result_pub_;
  mutable std::mutex mutex_;  // the listeners' threads and the main loop's
  std::uint64_t seq_ = 0;
  std::optional<cabin::CabinState> state_;
  std::optional<double> first_state_ms_;
  std::optional<double> matched_ms_;  // status writer and state reader matched with the hub
  bool matched_ = false;              // matched_ms_ is set; the main loop's only
  int lockouts_acknowledged_ = 0;
  Clock::time_point next_status_{};
  // Last: their listeners use everything above, and are gone before it is.
  proto::Subscriber<cabin::CabinState> state_sub_;
  proto::Subscriber<cabin::SeatCommand> command_sub_;
};

// Rss and Pss of this process in MB (smaps_rollup); 0 where the kernel does not say.
json own_memory_mb() {
  std::ifstream in("/proc/self/smaps_rollup");
  json out = {{"rss_mb", 0.0}, {"pss_mb", 0.0}};
  std::string key;
  double kb = 0;
  std::string unit;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    if (!(fields >> key >> kb >> unit)) continue;
    if (key == "Rss:") out["rss_mb"] = kb / 1024.0;
    if (key == "Pss:") out["pss_mb"] = kb / 1024.0;
  }
  return out;
}

// Median, minimum and maximum of the seats' values of key.
json spread(const json& per_seat, const std::string& key) {
  std::vector<double> values;
  for (const json& seat : per_seat) values.push_back(seat.at(key).get<double>());
  if (values.empty()) return json::object();
  std::sort(values.begin(), values.end());
  return {{"median", values[values.size() / 2]}, {"min", values.front()}, {"max", values.back()}};
}

double ms_since(Clock::time_point since, Clock::time_point now) {
  return std::chrono::duration<double, std::milli>(now - since).count();
}

int run(const SwarmOptions& o, const std::vector<std::string>& seat_ids) {
  const json before = own_memory_mb();  // no participant yet
  const auto started = Clock::now();
  std::vector<std::unique_ptr<SwarmSeat>> seats;
  seats.reserve(seat_ids.size());
  for (const std::string& id : seat_ids) seats.push_back(std::make_unique<SwarmSeat>(o, id));
  const double joined_ms = ms_since(started, Clock::now());
  std::cerr << "cabin-seat-swarm: " << seats.size() << " seats joined domain " << o.domain << " ("
            << proto::to_string(o.discovery.mode) << ") in " << static_cast<int>(joined_ms)
            << " ms\n";
  const auto until = started + std::chrono::duration<double>(o.duration_s);
  std::optional<double> all_matched_ms;
  std::optional<double> all_heard_ms;
  while (!g_stop && (o.duration_s <= 0 || Clock::now() < until)) {
    const auto now = Clock::now();
    for (auto& seat : seats) seat->tick(now);
    if (!all_matched_ms &&
        std::all_of(seats.begin(), seats.end(), [](const auto& s) { return s->matched_ms(); })) {
      all_matched_ms = ms_since(started, now);
      std::cerr << "cabin-seat-swarm: every seat matched the hub after "
                << static_cast<int>(*all_matched_ms) << " ms\n";
    }
    if (!all_heard_ms && std::all_of(seats.begin(), seats.end(),
                                     [](const auto& s) { return s->first_state_ms(); })) {
      all_heard_ms = ms_since(started, now);
      std::cerr << "cabin-seat-swarm: every seat heard the hub after "
                << static_cast<int>(*all_heard_ms) << " ms\n";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto n = static_cast<double>(seats.size());
  json memory = own_memory_mb();
  memory["rss_mb_per_seat"] = memory["rss_mb"].get<double>() / n;
  memory["pss_mb_per_seat"] = memory["pss_mb"].get<double>() / n;
  memory["before_seats"] = before;
  // What one more seat costs: the seats' share without the process's own (libraries, CLI, ...).
  memory["added_rss_mb_per_seat"] =
      (memory["rss_mb"].get<double>() - before["rss_mb"].get<double>()) / n;
  memory["added_pss_mb_per_seat"] =
      (memory["pss_mb"].get<double>() - before["pss_mb"].get<double>()) / n;
  json per_seat = json::array();
  for (const auto& seat : seats) per_seat.push_back(seat->report());
  json report = {{"seats", seats.size()},
                 {"security", !o.insecure},
                 {"discovery", proto::to_string(o.discovery.mode)},
                 {"joined_ms", joined_ms},
                 {"memory", memory},
                 {"known",
                  {{"remote_participants", spread(per_seat, "remote_participants")},
                   {"remote_endpoints", spread(per_seat, "remote_endpoints")}}}};
  if (all_matched_ms) report["all_matched_ms"] = *all_matched_ms;
  if (all_heard_ms) report["all_heard_ms"] = *all_heard_ms;
  report["per_seat"] = per_seat;
  // Written before the participants leave: hundreds of secured ones take a minute, and a bench
  // may not wait that long.
  const std::string text = report.dump(2) + "\n";
  if (o.report_path.empty()) {
    std::cout << text << std::flush;
  } else if (auto error = common::write_file_atomically(o.report_path, text, common::Sync::kNo)) {
    std::cerr << "cabin-seat-swarm: " << *error << "\n";
    return 1;
  }
  seats.clear();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-seat-swarm: many light seats for measuring the hub"};
  common::add_version_flag(app, "cabin-seat-swarm");
  SwarmOptions o;
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.profiles, "Fast DDS XML profiles file");
  app.add_option("--seats", o.seats, "the seats, e.g. 1A-30K")->required();
  app.add_option("--pki", o.pki_dir, "the cabin's PKI directory (cabin-pki init --out)");
  app.add_flag("--insecure", o.insecure, "no DDS Security");
  app.add_option("--network", o.network, "loopback or cabin")
      ->check(CLI::IsMember({"loopback", "cabin"}));
  std::string discovery = "simple";
  std::string discovery_servers;
  app.add_option("--discovery", discovery, "simple or hub_peers, as seat-agent's --discovery")
      ->check(CLI::IsMember({"simple", "hub_peers"}));
  app.add_option("--discovery-servers", discovery_servers,
                 "the hub's nodes (hub_peers), address:port,... as seat-agent's");
  app.add_option("--duration-s", o.duration_s, "stop after this long (0: at a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--report", o.report_path, "the report's file (default: standard output)");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  if (o.insecure == !o.pki_dir.empty()) {
    std::cerr << "cabin-seat-swarm: give --pki DIR, or --insecure\n";
    return 2;
  }
  std::string why;
  const auto seat_discovery =
      proto::seat_discovery(*proto::parse_discovery_mode(discovery), discovery_servers, &why);
  if (!seat_discovery) {
    std::cerr << "cabin-seat-swarm: --discovery-servers: " << why << "\n";
    return 2;
  }
  o.discovery = *seat_discovery;
  std::vector<std::string> seat_ids;
  try {
    seat_ids = pki::parse_seat_range(o.seats);
  } catch (const pki::PkiError& e) {
    std::cerr << "cabin-seat-swarm: --seats: " << e.what() << "\n";
    return 2;
  }
  try {
    return run(o, seat_ids);
  } catch (const proto::SecurityError& e) {
    std::cerr << "cabin-seat-swarm: " << e.what() << "\n";
    return 5;
  } catch (const std::exception& e) {
    std::cerr << "cabin-seat-swarm: " << e.what() << "\n";
    return 1;
  }
}
