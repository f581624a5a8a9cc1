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

#include "common/files.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-fake-seat: a seat for the hub's tests"};
  int domain = 0;
  std::string profiles = CABIN_DDS_PROFILES;
  std::string seat_id;
  std::string ready_path;
  std::string acked_path;
  std::string record_id;
  std::string passenger;
  double pressure_kpa = 0.0;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", profiles, "Fast DDS XML profiles file");
  app.add_option("--seat", seat_id, "seat id, e.g. 14A")->required();
  app.add_option("--ready", ready_path, "touched once matched with a hub");
  app.add_option("--pressure-kpa", pressure_kpa,
                 "cabin pressure the seat's sensor reads (0: none)");
  app.add_option("--record-id", record_id, "maintenance record published on SIGUSR1");
  app.add_option("--acked", acked_path, "acks received for the record are counted here");
  app.add_option("--passenger", passenger, "passenger id reported at start");
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGUSR1, on_signal);
  std::signal(SIGUSR2, on_signal);
  if (!proto::is_valid_seat_id(seat_id)) {
    std::cerr << "cabin-fake-seat: '" << seat_id << "' is not a seat id\n";
    return 2;
  }
  try {
    proto::Participant participant(
        {domain, proto::Network::kLoopback, "fake-seat-" + seat_id, profiles});
    proto::Publisher<cabin::SeatStatus> status_pub(participant);
    proto::Publisher<cabin::CommandResult> result_pub(participant);
    proto::Publisher<cabin::MaintenanceRecord> record_pub(participant);
    std::mutex mutex;
    std::uint64_t seq = 0;
    cabin::CabinState last_state = proto::make_cabin_state(0);
    bool have_state = false;
    int acks = 0;

    auto publish_status = [&] {  // under mutex
      cabin::SeatStatus s = proto::make_seat_status(seat_id, proto::wall_clock_ms());
      s.sample_seq(++seq);
      if (have_state) {
        s.acked_lockout_seq(last_state.lockout_seq());
        s.mode(last_state.lockout_active() ? cabin::MODE_LOCKED : cabin::MODE_AUTO);
      }
      s.compressor_off(true);
      s.lockout_compliant(true);
      if (pressure_kpa > 0.0) {
        s.seat_cabin_pressure_valid(true);
        s.seat_cabin_pressure_kpa(static_cast<float>(pressure_kpa));
      }
      s.passenger_id(passenger);
      status_pub.write(s);
    };

    proto::Subscriber<cabin::CabinState> state_sub(
        participant, [&](const cabin::CabinState& s, const proto::SampleMeta&) {
          std::lock_guard<std::mutex> lock(mutex);
          last_state = s;
          have_state = true;
          publish_status();
        });
    proto::Subscriber<cabin::SeatCommand> command_sub(
        participant, [&](const cabin::SeatCommand& c, const proto::SampleMeta&) {
          if (c.seat_id().to_string() != seat_id) return;
          std::lock_guard<std::mutex> lock(mutex);
          if (c.kind() == cabin::CMD_ASSIGN_PASSENGER)
            passenger = c.profile().passenger_id().to_string();
          if (c.kind() == cabin::CMD_CLEAR_PASSENGER) passenger.clear();
          cabin::CommandResult r;
          r.seat_id(seat_id);
          r.command_id(c.command_id());
          r.kind(c.kind());
          r.ok(true);
          r.agent_time_ms(proto::wall_clock_ms());
          result_pub.write(r);
          publish_status();
        });
    std::atomic<bool> acked{false};
    proto::Subscriber<cabin::MaintenanceAck> ack_sub(
        participant, [&](const cabin::MaintenanceAck& a, const proto::SampleMeta&) {
          if (a.seat_id().to_string() != seat_id || a.record_id().to_string() != record_id) return;
          std::lock_guard<std::mutex> lock(mutex);
          acked = true;
          ++acks;
          if (!acked_path.empty()) (void)write_line(acked_path, std::to_string(acks));
        });

    cabin::MaintenanceRecord record;
    record.seat_id(seat_id);
    record.record_id(record_id.empty() ? std::string("-") : record_id);
    record.kind(cabin::MAINT_ZERO_CHECK);
    const std::int64_t started = proto::wall_clock_ms();
    record.started_ms(started);
    record.finished_ms(started + 1200);
    record.duration_ms(1200);
    record.passed(true);
    record.summary("zero check: all 72 FSRs and both air-springs read zero");
    record.details_json(R"({"max_fsr_kpa":0.1,"air_spring_kpa":[0.01,0.02]})");

    bool ready = false;
    bool resending = false;
    auto next_status = std::chrono::steady_clock::now();
    auto next_resend = next_status;
    while (!g_stop) {
      const auto now = std::chrono::steady_clock::now();
      if (!ready && !ready_path.empty() && status_pub.matched() > 0 && state_sub.matched() > 0 &&
          record_pub.matched() > 0) {
        ready = write_line(ready_path, "ready");
      }
      if (now >= next_status) {
        std::lock_guard<std::mutex> lock(mutex);
        publish_status();
        next_status = now + kStatusPeriod;
      }
      if (const int what = g_publish_record.exchange(0); what != 0 && !record_id.empty()) {
        record_pub.write(record);
        resending = what == 1;
        if (what == 1) acked = false;
        next_resend = now + kResendPeriod;
      }
      if (resending && !acked && now >= next_resend) {
        record_pub.write(record);
        next_resend = now + kResendPeriod;
      }
      if (acked) resending = false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  } catch (const std::exception& e) {
    std::cerr << "cabin-fake-seat: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
