// dds-probe: a small cabin-network process for the loopback integration tests.
//
//   dds-probe listen --domain 42 --lockout-seq 3 --out /tmp/x.json   # waits for a CabinState
//   dds-probe seat --domain 42 --seat 12C --ready /tmp/ready         # a seat that acknowledges
//
// listen: waits (bounded by --timeout-ms) for a CabinState whose lockout_seq is at least
// --lockout-seq, writes it as one JSON object to --out (written to a temporary name, then
// renamed, so a reader never sees half a file) and exits 0; exit 3 on timeout.
// acks: a seat's reader of MaintenanceAck through the seat filter (proto::OnlySeat); writes the
// record ids it received, as a JSON object to --out, once one named --last arrives; exit 3 on
// timeout.
// seat: answers every CabinState with a SeatStatus acknowledging its lockout_seq, until SIGTERM;
// touches --ready once its reader and writer are matched.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/version.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop = true; }

using Clock = std::chrono::steady_clock;

bool write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return false;
    out << text << '\n';
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

struct Common {
  int domain = 0;
  std::string profiles = CABIN_DDS_PROFILES;
  std::string network = "loopback";
  std::string security_dir;  // a node directory from cabin-pki; empty: no DDS Security
  // listen plays a crew display (an observer); seat and acks play seats.
  proto::ParticipantOptions options(const std::string& name, proto::Role role,
                                    const std::string& seat_id = {}) const {
    return {.domain_id = domain,
            .network = network == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback,
            .name = name,
            .profiles_file = profiles,
            .role = role,
            .seat_id = seat_id,
            .security_dir = security_dir,
            .discovery = {}};
  }
};

int run_listen(const Common& common, std::uint32_t min_seq, const std::string& out_path,
               int timeout_ms) {
  const auto start = Clock::now();
  proto::Participant participant(common.options("dds-probe-listen", proto::Role::kObserver));
  std::mutex mutex;
  std::condition_variable cv;
  std::optional<cabin::CabinState> got;
  Clock::time_point got_at;
  proto::Subscriber<cabin::CabinState> sub(
      participant, [&](const cabin::CabinState& s, const proto::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!got && s.lockout_seq() >= min_seq) {
          got = s;
          got_at = Clock::now();
          cv.notify_all();
        }
      });
  std::unique_lock<std::mutex> lock(mutex);
  const auto deadline = start + std::chrono::milliseconds(timeout_ms);
  while (!got && !g_stop) {
    if (cv.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(50))) ==
            std::cv_status::timeout &&
        Clock::now() >= deadline) {
      break;
    }
  }
  if (!got) {
    std::cerr << "dds-probe: no CabinState with lockout_seq >= " << min_seq << " within "
              << timeout_ms << " ms (matched writers: " << sub.matched() << ")\n";
    return 3;
  }
  const auto after_ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(got_at - start).count();
  const std::string json =
      "{\"lockout_seq\": " + std::to_string(got->lockout_seq()) +
      ", \"lockout_active\": " + (got->lockout_active() ? "true" : "false") +
      ", \"lockout_reason\": " + std::to_string(static_cast<int>(got->lockout_reason())) +
      ", \"phase\": " + std::to_string(static_cast<int>(got->phase())) +
      ", \"received_after_start_ms\": " + std::to_string(after_ms) + "}";
  if (!write_atomically(out_path, json)) {
    std::cerr << "dds-probe: cannot write " << out_path << "\n";
    return 1;
  }
  return 0;
}

int run_seat(const Common& common, const std::string& seat_id, const std::string& ready_path) {
  proto::Participant participant(
      common.options("dds-probe-seat-" + seat_id, proto::Role::kSeat, seat_id));
  proto::Publisher<cabin::SeatStatus> status(participant);
  std::mutex mutex;  // Fast DDS may call back from more than one thread
  std::uint64_t sequence = 0;
  proto::Subscriber<cabin::CabinState> state(
      participant, [&](const cabin::CabinState& s, const proto::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        cabin::SeatStatus reply = proto::make_seat_status(seat_id, proto::wall_clock_ms());
        reply.sample_seq(++sequence);
        reply.acked_lockout_seq(s.lockout_seq());
        reply.mode(s.lockout_active() ? cabin::MODE_LOCKED : cabin::MODE_AUTO);
        status.write(reply);
      });
  bool ready = false;
  while (!g_stop) {
    if (!ready && !ready_path.empty() && status.matched() > 0 && state.matched() > 0) {
      ready = write_atomically(ready_path, "ready");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return 0;
}

int run_acks(const Common& common, const std::string& seat_id, const std::string& last,
             const std::string& ready_path, const std::string& out_path, int timeout_ms) {
  proto::Participant participant(
      common.options("dds-probe-acks-" + seat_id, proto::Role::kSeat, seat_id));
  std::mutex mutex;
  std::vector<std::string> records;
  bool done = false;
  proto::Subscriber<cabin::MaintenanceAck> acks(
      participant, proto::OnlySeat{seat_id},
      [&](const cabin::MaintenanceAck& a, const proto::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        records.push_back(a.seat_id().to_string() + ":" + a.record_id().to_string());
        if (a.record_id().to_string() == last) done = true;
      });
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  bool ready = false;
  while (!g_stop && Clock::now() < deadline) {
    if (!ready && acks.matched() > 0) ready = write_atomically(ready_path, "ready");
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (done) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex);
  std::string json = "{\"records\": [";
  for (std::size_t i = 0; i < records.size(); ++i) {
    json += (i == 0 ? "\"" : ", \"") + records[i] + "\"";
  }
  json += "]}";
  if (!write_atomically(out_path, json)) {
    std::cerr << "dds-probe: cannot write " << out_path << "\n";
    return 1;
  }
  if (!done) {
    std::cerr << "dds-probe: no MaintenanceAck for record " << last << " within " << timeout_ms
              << " ms\n";
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds-probe: a cabin-network test process"};
  common::add_version_flag(app, "dds-probe");
  app.require_subcommand(1);
  Common common;
  app.add_option("--domain", common.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--profiles", common.profiles, "Fast DDS XML profiles file");
  app.add_option("--security", common.security_dir, "node directory from cabin-pki");
  app.add_option("--network", common.network, "participant profile")
      ->check(CLI::IsMember({"loopback", "cabin"}));

  CLI::App* listen = app.add_subcommand("listen", "wait for a CabinState, write it, exit");
  std::uint32_t min_seq = 0;
  std::string out_path;
  int timeout_ms = 10'000;
  listen->add_option("--lockout-seq", min_seq, "smallest lockout_seq to accept");
  listen->add_option("--out", out_path, "where to write the sample as JSON")->required();
  listen->add_option("--timeout-ms", timeout_ms, "give up after")->check(CLI::Range(1, 600'000));

  CLI::App* seat = app.add_subcommand("seat", "acknowledge every CabinState until SIGTERM");
  std::string seat_id;
  std::string ready_path;
  seat->add_option("--seat", seat_id, "seat id, e.g. 12C")->required();
  seat->add_option("--ready", ready_path, "touched once matched");

  CLI::App* acks = app.add_subcommand("acks", "read one seat's MaintenanceAcks, write them, exit");
  std::string last_record;
  acks->add_option("--seat", seat_id, "seat id, e.g. 12C")->required();
  acks->add_option("--last", last_record, "the record id that ends the wait")->required();
  acks->add_option("--ready", ready_path, "touched once matched")->required();
  acks->add_option("--out", out_path, "where to write the record ids as JSON")->required();
  acks->add_option("--timeout-ms", timeout_ms, "give up after")->check(CLI::Range(1, 600'000));

  CLI11_PARSE(app, argc, argv);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    if (listen->parsed()) return run_listen(common, min_seq, out_path, timeout_ms);
    if (!proto::is_valid_seat_id(seat_id)) {
      std::cerr << "dds-probe: '" << seat_id << "' is not a seat id\n";
      return 1;
    }
    if (acks->parsed()) {
      return run_acks(common, seat_id, last_record, ready_path, out_path, timeout_ms);
    }
    return run_seat(common, seat_id, ready_path);
  } catch (const std::exception& e) {
    std::cerr << "dds-probe: " << e.what() << "\n";
    return 1;
  }
}
