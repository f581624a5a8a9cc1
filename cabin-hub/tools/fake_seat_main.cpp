// cabin-fake-seat: a seat agent stand-in for the hub's process tests.
//
//   cabin-fake-seat --domain 42 --seat 14A --ready /tmp/r --pressure-kpa 77.9
//                   --record-id 14A-1-1 --acked /tmp/acked
//
// Publishes a SeatStatus at 2 Hz and on every CabinState (acknowledging its lockout_seq,
// compressor off and compliant while locked), answers every SeatCommand for its seat with an ok
// CommandResult (an assignment sets passenger_id), and on SIGUSR1 publishes the maintenance
// record --record-id, republishing it every second until a MaintenanceAck names it; SIGUSR2
// publishes it once more (a resend after a lost ack). Each ack received is counted in --acked
// (written atomically: "<count>\n"). Touches --ready once the hub's reader and writer match.
// Stops on SIGTERM/SIGINT.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>

#include "common/files.hpp"
#include "common/version.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_publish_record{0};  // SIGUSR1: 1 (until acked), SIGUSR2: 2 (once more)
void on_signal(int sig) {
  if (sig == SIGUSR1) {
    g_publish_record = 1;
  } else if (sig == SIGUSR2) {
    g_publish_record = 2;
  } else {
    g_stop = true;
  }
}

constexpr auto kStatusPeriod = std::chrono::milliseconds(500);
constexpr auto kResendPeriod = std::chrono::milliseconds(1000);

// The text and a newline, replacing the file at once: a test polling it never reads half a line.
bool write_line(const std::string& path, const std::string& text) {
  return !common::write_file_atomically(path, text + '\n').has_value();
}

struct SeatOptions {
  int domain = 0;
  std::string profiles = CABIN_DDS_PROFILES;
  std::string seat_id;
  std::string ready_path;
  std::string acked_path;
  std::string record_id;
  std::string passenger;
  std::string security_dir;  // a seat's node directory from cabin-pki; empty: no DDS Security
  double pressure_kpa = 0.0;
};

class FakeSeat {
 public:
  explicit FakeSeat(SeatOptions options)
      : o_(std::move(options)),
        participant_({.domain_id = o_.domain,
                      .network = proto::Network::kLoopback,
                      .name = "fake-seat-" + o_.seat_id,
                      .profiles_file = o_.profiles,
                      .role = proto::Role::kSeat,
                      .seat_id = o_.seat_id,
                      .security_dir = o_.security_dir,
                      .discovery = {}}),
        status_pub_(participant_),
        result_pub_(participant_),
        record_pub_(participant_),
        state_sub_(participant_,
                   [this](const cabin::CabinState& s, const proto::SampleMeta&) { on_state(s); }),
        command_sub_(participant_, [this](const cabin::SeatCommand& c,
                                          const proto::SampleMeta&) { on_command(c); }),
        ack_sub_(participant_,
                 [this](const cabin::MaintenanceAck& a, const proto::SampleMeta&) { on_ack(a); }) {}

  // Until SIGTERM or SIGINT.
  void run();

 private:
  void publish_status();  // with mutex_ held
  void on_state(const cabin::CabinState& s);
  void on_command(const cabin::SeatCommand& c);
  void on_ack(const cabin::MaintenanceAck& a);
  cabin::MaintenanceRecord make_record() const;

  SeatOptions o_;
  proto::Participant participant_;
  proto::Publisher<cabin::SeatStatus> status_pub_;
  proto::Publisher<cabin::CommandResult> result_pub_;
  proto::Publisher<cabin::MaintenanceRecord> record_pub_;
  std::mutex mutex_;  // the listeners' threads and run()'s
  std::uint64_t seq_ = 0;
  cabin::CabinState last_state_ = proto::make_cabin_state(0);
  bool have_state_ = false;
  int acks_ = 0;
  std::atomic<bool> acked_{false};
  // Last: their listeners use everything above, and are gone before it is.
  proto::Subscriber<cabin::CabinState> state_sub_;
  proto::Subscriber<cabin::SeatCommand> command_sub_;
  proto::Subscriber<cabin::MaintenanceAck> ack_sub_;
};

void FakeSeat::publish_status() {
  cabin::SeatStatus s = proto::make_seat_status(o_.seat_id, proto::wall_clock_ms());
  s.sample_seq(++seq_);
  if (have_state_) {
    s.acked_lockout_seq(last_state_.lockout_seq());
    s.mode(last_state_.lockout_active() ? cabin::MODE_LOCKED : cabin::MODE_AUTO);
  }
  s.compressor_off(true);
  s.lockout_compliant(true);
  if (o_.pressure_kpa > 0.0) {
    s.seat_cabin_pressure_valid(true);
    s.seat_cabin_pressure_kpa(static_cast<float>(o_.pressure_kpa));
  }
  s.passenger_id(o_.passenger);
  status_pub_.write(s);
}

void FakeSeat::on_state(const cabin::CabinState& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_state_ = s;
  have_state_ = true;
  publish_status();
}

void FakeSeat::on_command(const cabin::SeatCommand& c) {
  if (c.seat_id().to_string() != o_.seat_id) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (c.kind() == cabin::CMD_ASSIGN_PASSENGER)
    o_.passenger = c.profile().passenger_id().to_string();
  if (c.kind() == cabin::CMD_CLEAR_PASSENGER) o_.passenger.clear();
  cabin::CommandResult r;
  r.seat_id(o_.seat_id);
  r.command_id(c.command_id());
  r.kind(c.kind());
  r.ok(true);
  r.agent_time_ms(proto::wall_clock_ms());
  result_pub_.write(r);
  publish_status();
}

void FakeSeat::on_ack(const cabin::MaintenanceAck& a) {
  if (a.seat_id().to_string() != o_.seat_id || a.record_id().to_string() != o_.record_id) return;
  std::lock_guard<std::mutex> lock(mutex_);
  acked_ = true;
  ++acks_;
  if (!o_.acked_path.empty()) (void)write_line(o_.acked_path, std::to_string(acks_));
}

cabin::MaintenanceRecord FakeSeat::make_record() const {
  cabin::MaintenanceRecord record;
  record.seat_id(o_.seat_id);
  record.record_id(o_.record_id.empty() ? std::string("-") : o_.record_id);
  record.kind(cabin::MAINT_ZERO_CHECK);
  const std::int64_t started = proto::wall_clock_ms();
  record.started_ms(started);
  record.finished_ms(started + 1200);
  record.duration_ms(1200);
  record.passed(true);
  record.summary("zero check: all 72 FSRs and both air-springs read zero");
  record.details_json(R"({"max_fsr_kpa":0.1,"air_spring_kpa":[0.01,0.02]})");
  return record;
}

void FakeSeat::run() {
  const cabin::MaintenanceRecord record = make_record();
  bool ready = false;
  bool resending = false;
  auto next_status = std::chrono::steady_clock::now();
  auto next_resend = next_status;
  while (!g_stop) {
    const auto now = std::chrono::steady_clock::now();
    if (!ready && !o_.ready_path.empty() && status_pub_.matched() > 0 && state_sub_.matched() > 0 &&
        record_pub_.matched() > 0) {
      ready = write_line(o_.ready_path, "ready");
    }
    if (now >= next_status) {
      std::lock_guard<std::mutex> lock(mutex_);
      publish_status();
      next_status = now + kStatusPeriod;
    }
    if (const int what = g_publish_record.exchange(0); what != 0 && !o_.record_id.empty()) {
      record_pub_.write(record);
      resending = what == 1;
      if (what == 1) acked_ = false;
      next_resend = now + kResendPeriod;
    }
    if (resending && !acked_ && now >= next_resend) {
      record_pub_.write(record);
      next_resend = now + kResendPeriod;
    }
    if (acked_) resending = false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-fake-seat: a seat for the hub's tests"};
  common::add_version_flag(app, "cabin-fake-seat");
  SeatOptions o;
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.profiles, "Fast DDS XML profiles file");
  app.add_option("--seat", o.seat_id, "seat id, e.g. 14A")->required();
  app.add_option("--ready", o.ready_path, "touched once matched with a hub");
  app.add_option("--pressure-kpa", o.pressure_kpa,
                 "cabin pressure the seat's sensor reads (0: none)");
  app.add_option("--record-id", o.record_id, "maintenance record published on SIGUSR1");
  app.add_option("--acked", o.acked_path, "acks received for the record are counted here");
  app.add_option("--passenger", o.passenger, "passenger id reported at start");
  app.add_option("--security", o.security_dir, "the seat's node directory from cabin-pki");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGUSR1, on_signal);
  std::signal(SIGUSR2, on_signal);
  if (!proto::is_valid_seat_id(o.seat_id)) {
    std::cerr << "cabin-fake-seat: '" << o.seat_id << "' is not a seat id\n";
    return 2;
  }
  try {
    FakeSeat seat(std::move(o));
    seat.run();
  } catch (const proto::SecurityError& e) {
    std::cerr << "cabin-fake-seat: " << e.what() << "\n";
    return 5;
  } catch (const std::exception& e) {
    std::cerr << "cabin-fake-seat: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
