// gate-sync: the aircraft's end of the gate link, a process of its own beside cabin-hub. It reads
// what the hub stored since its marks from the hub's SQLite file (read-only, WAL: the hub never
// waits for it), cuts it into numbered batches kept in its own state file until the ground
// confirms them, and sends them to the fleet server over HTTPS with the aircraft's certificate.
// docs/fleet.md "The gate link".
//
//   gate-sync --hub-db /var/lib/cabin/hub.db --aircraft C-GSEA --state /var/lib/cabin/gate.json
//       --ground fleet.example.com:8443 --cert C-GSEA.pem --key C-GSEA.key --ground-ca
//       ground-ca.pem
//
// Exit codes: 0 stopped by SIGTERM/SIGINT, or with --once everything sent and confirmed;
// 1 bad arguments; 2 the hub's database, the state file or the TLS files not usable;
// 3 --once and something still pending (the ground unreachable or refusing), the manifest's
// profiles not brought down, an erasure or a unit's calibration set not handed to the hub (no
// hub on --hub-socket).
#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <iostream>
#include <thread>

#include "common/files.hpp"
#include "common/service_notify.hpp"
#include "common/version.hpp"
#include "fleet/cabin_reader.hpp"
#include "fleet/hub_link.hpp"
#include "fleet/uplink.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitUnusable = 2;
constexpr int kExitPending = 3;
// With --once, how many erasure rounds (100 ms apart) the hub's write-behind is waited for.
constexpr int kOnceErasureRounds = 50;

std::atomic<bool> stop_requested{false};
void request_stop(int) { stop_requested = true; }

std::int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void log_line(const std::string& line) { std::cerr << "gate-sync: " << line << "\n" << std::flush; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gate-sync: sends what the cabin hub stored to the fleet server (HTTPS, mTLS)"};
  common::add_version_flag(app, "gate-sync");
  std::string hub_db;
  std::string aircraft;
  std::string ground;
  fleet::UplinkOptions options;
  int period_ms = 5000;
  int read_limit = 5000;
  bool once = false;
  std::string manifest_path;
  std::string profiles_path;
  std::string hub_socket = "/run/cabin-hub/cabin-hub-0.sock";
  app.add_option("--hub-db", hub_db, "the cabin hub's SQLite file")->required();
  app.add_option("--aircraft", aircraft, "this aircraft's id, the CN of its certificate")
      ->required();
  app.add_option("--state", options.state_path, "the uplink's state file (its own)")->required();
  app.add_option("--ground", ground, "HOST:PORT of the fleet server")->required();
  app.add_option("--server-name", options.ground.server_name,
                 "the name on the ground's certificate (default: HOST)");
  app.add_option("--cert", options.ground.tls.certificate_path, "this aircraft's certificate")
      ->required();
  app.add_option("--key", options.ground.tls.private_key_path, "its private key")->required();
  app.add_option("--ground-ca", options.ground.tls.peer_ca_path, "the ground's CA")->required();
  app.add_option("--batch-items", options.max_batch_items, "items per batch at most")
      ->check(CLI::Range(1, 100000));
  app.add_option("--period-ms", period_ms, "time between reads of the hub's tables")
      ->check(CLI::Range(10, 3'600'000));
  app.add_option("--read-limit", read_limit, "rows per table per read at most")
      ->check(CLI::Range(1, 1'000'000));
  app.add_option("--manifest", manifest_path,
                 "the next flight's passenger ids, one a line (default: the crew's latest, "
                 "cabin-ctl manifest)");
  app.add_option("--profiles-out", profiles_path,
                 "write their profiles here (JSON, fleet-profiles) instead of handing them to "
                 "the hub");
  app.add_option("--hub-socket", hub_socket,
                 "the hub's control socket, where the ground's erasures are handed to it");
  app.add_flag("--once", once, "send everything stored so far, then exit (0: all confirmed)");
  CLI11_PARSE(app, argc, argv);

  const auto colon = ground.rfind(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no port");
    options.ground.host = ground.substr(0, colon);
    options.ground.port = static_cast<std::uint16_t>(std::stoi(ground.substr(colon + 1)));
  } catch (const std::exception&) {
    log_line("--ground '" + ground + "' is not HOST:PORT");
    return kExitUsage;
  }
  ::signal(SIGTERM, request_stop);
  ::signal(SIGINT, request_stop);
  ::signal(SIGPIPE, SIG_IGN);

  auto uplink = fleet::Uplink::open(aircraft, options);
  if (!uplink.ok()) {
    log_line(uplink.error().message);
    return kExitUnusable;
  }
  // Under systemd: ready once its state and TLS files are usable (the hub's database and the
  // ground may come later); keep-alives from this loop, so a sync stuck past WatchdogSec is a
  // hang the service manager restarts (the batches wait in the state file).
  common::ServiceNotifier notify = common::ServiceNotifier::from_environment(log_line);
  notify.ready();
  std::optional<fleet::CabinReader> reader;
  std::int64_t manifest_retry_ms = 0;
  std::int64_t next_read_ms = 0;
  fleet::HubControl hub(hub_socket, "gate-sync", 5000);
  fleet::ManifestDown manifest(manifest_path, profiles_path);
  bool erasures_pending = false;   // asked of the hub, not yet seen gone, or a round failed
  int erasure_rounds_waiting = 0;  // with --once: rounds the hub's writes are waited for
  std::int64_t next_erasures_ms = 0;
  fleet::UnitCalibrationsDown unit_calibrations;
  std::int64_t next_calibrations_ms = 0;
  while (!stop_requested) {
    notify.tick(std::chrono::steady_clock::now());
    const std::int64_t now = now_ms();
    bool more_to_read = false;
    if (now >= next_read_ms) {
      next_read_ms = now + period_ms;
      if (!reader) {
        auto opened = fleet::CabinReader::open(hub_db);
        if (opened.ok()) {
          reader.emplace(std::move(*opened));
        } else {
          log_line(opened.error().message);
          if (once) return kExitUnusable;
        }
      }
      if (reader) {
        auto delta = reader->read_since(aircraft, uplink->planner().state().marks,
                                        static_cast<std::size_t>(read_limit));
        if (!delta.ok()) {
          log_line(delta.error().message);
          reader.reset();  // opened again at the next read
        } else if (delta->marks != uplink->planner().state().marks) {
          if (auto s = uplink->enqueue(delta->items, delta->marks); !s.ok()) {
            log_line(s.error().message);
          } else {
            more_to_read = true;  // a full read may have left rows: read again at once
            next_read_ms = now;
            next_calibrations_ms = now;  // new installations may have gone up with them
          }
        }
      }
    }
    auto sent = uplink->sync(now, 1000);
    if (!sent.ok()) {
      log_line(sent.error().message + " (" + std::to_string(uplink->planner().pending_batches()) +
               " batches pending, next try in " +
               std::to_string(uplink->planner().retry_at_ms() - now) + " ms)");
      if (once) return kExitPending;
    } else if (sent->batches_confirmed > 0) {
      log_line("confirmed up to batch " + std::to_string(sent->confirmed_seq) + ": " +
               std::to_string(sent->counts.inserted) + " new, " +
               std::to_string(sent->counts.duplicates) + " duplicates, " +
               std::to_string(sent->counts.conflicts) + " conflicts");
    }
    if (now >= manifest_retry_ms) {
      // A new or changed manifest: its passengers' profiles, for the hub.
      auto brought = manifest.step(*uplink, reader ? &*reader : nullptr, hub);
      if (!brought.ok()) {
        manifest_retry_ms = now + period_ms;
        log_line(brought.error().message);
        if (once) return kExitPending;
      } else if (!brought->empty()) {
        log_line(*brought);
      }
    }
    if (reader && now >= next_erasures_ms) {
      // The ground's erasures for this aircraft, handed to the hub and confirmed once done.
      auto round = fleet::sync_erasures(*uplink, *reader, hub);
      erasures_pending = !round.ok() || round->pending > 0;
      next_erasures_ms = erasures_pending && round.ok() ? now + 100 : now + period_ms;
      erasure_rounds_waiting = erasures_pending ? erasure_rounds_waiting + 1 : 0;
      if (!round.ok() || (once && erasure_rounds_waiting > kOnceErasureRounds)) {
        log_line("erasures: " +
                 (round.ok() ? std::to_string(round->pending) + " still held by the hub after " +
                                   std::to_string(kOnceErasureRounds) + " rounds"
                             : round.error().message));
        if (once) return kExitPending;
      } else if (round->asked_hub > 0 || round->confirmed > 0) {
        log_line("erasures: " + std::to_string(round->asked_hub) + " asked of the hub, " +
                 std::to_string(round->confirmed) + " confirmed to the ground, " +
                 std::to_string(round->pending) + " pending");
      }
    }
    if (reader && now >= next_calibrations_ms && uplink->planner().pending_batches() == 0) {
      // The latest sets of the units installed here, measured on other aircraft, for the hub.
      // After the batches: the ground knows this aircraft's installations from them.
      next_calibrations_ms = now + period_ms;
      auto round = unit_calibrations.step(*uplink, *reader, hub);
      if (!round.ok()) {
        log_line("unit calibrations: " + round.error().message);
        if (once) return kExitPending;
      } else {
        for (const std::string& note : round->new_notes) log_line("unit calibrations: " + note);
        if (round->imported > 0) {
          log_line("unit calibrations: " + std::to_string(round->imported) +
                   " handed to the hub, " + std::to_string(round->held) + " held already, " +
                   std::to_string(round->conflicts) + " kept out");
        }
      }
    }
    if (once && !more_to_read && uplink->planner().pending_batches() == 0 && !manifest.failed() &&
        !erasures_pending) {
      return kExitOk;
    }
    // Idle: the next read. Batches pending: the end of the backoff, or at once.
    const std::int64_t wake_ms =
        std::min(erasures_pending ? next_erasures_ms : next_read_ms,
                 uplink->planner().pending_batches() == 0
                     ? next_read_ms
                     : std::min(next_read_ms, std::max(uplink->planner().retry_at_ms(), now + 10)));
    for (std::int64_t t = now_ms(); t < wake_ms && !stop_requested; t = now_ms()) {
      notify.tick(std::chrono::steady_clock::now());
      std::this_thread::sleep_for(
          std::chrono::milliseconds(std::min<std::int64_t>(wake_ms - t, 100)));
    }
  }
  notify.stopping();
  return kExitOk;
}
