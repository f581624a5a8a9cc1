// The gate link under load, end to end: a fleet-server process with mutual TLS on a throwaway
// PostgreSQL (fsync on), fed over HTTPS. Prints three tables (docs/benchmarks.md "Gate link"):
//   1. records/s stored through the server, batch sizes side by side (one aircraft, in order);
//   2. one 300-seat aircraft's day: a hub SQLite file with a day's rows, gate-sync --once from
//      its start to its exit;
//   3. 100 aircraft syncing at once (an uplink each, its own certificate and state file), and
//      whether anything was lost or stored twice.
//
//   gate_link_bench [--aircraft 100] [--rate-records 20000]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "common/files.hpp"
#include "fleet/batch_json.hpp"
#include "fleet/fleet_store.hpp"
#include "fleet/https_client.hpp"
#include "fleet/local_postgres.hpp"
#include "fleet/uplink.hpp"
#include "pki/authority.hpp"
#include "storage/cabin_store.hpp"
#include "test_support/child_process.hpp"

namespace {

using Clock = std::chrono::steady_clock;
constexpr fleet::TimeMs kDayStartMs = 1772323200000;  // 2026-03-01T00:00:00Z
constexpr const char* kGroundName = "fleet.ground";

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

[[noreturn]] void die(const std::string& what) {
  std::cerr << "gate_link_bench: " << what << "\n";
  std::exit(1);
}

template <typename R>
void check(const R& r, const std::string& what) {
  if (!r.ok()) die(what + ": " + r.to_string());
}

class Pki {
 public:
  explicit Pki(std::string dir) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
    validity_ = pki::Validity::days_from(pki::Clock::now(), 2);
    aircraft_ca_ = pki::make_authority("aircraft-ca", "airline", validity_);
    const auto ground_ca = pki::make_authority("ground-ca", "airline", validity_);
    write("aircraft-ca.pem", aircraft_ca_.certificate_pem);
    write("ground-ca.pem", ground_ca.certificate_pem);
    write_pair("ground", pki::issue_certificate(ground_ca, kGroundName, "airline", validity_));
  }
  void add_aircraft(const std::string& id) {
    write_pair(id, pki::issue_certificate(aircraft_ca_, id, "airline", validity_));
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  fleet::HttpsClientOptions client(const std::string& id, std::uint16_t port) const {
    return {.host = "127.0.0.1",
            .port = port,
            .server_name = kGroundName,
            .tls = {path(id + ".pem"), path(id + ".key"), path("ground-ca.pem")},
            .timeout = std::chrono::milliseconds(60000)};
  }

 private:
  void write(const std::string& name, const std::string& text) const {
    if (auto e = common::write_file_atomically(path(name), text)) die(*e);
  }
  void write_pair(const std::string& name, const pki::KeyedCertificate& c) const {
    write(name + ".pem", c.certificate_pem);
    write(name + ".key", c.private_key_pem);
  }
  std::string dir_;
  pki::Validity validity_{};
  pki::KeyedCertificate aircraft_ca_{};
};

std::string seat_of(int n) {  // 300 seats: rows 1..50, letters A..F
  return std::to_string(n / 6 % 50 + 1) + static_cast<char>('A' + n % 6);
}

fleet::MaintenanceRecord record(const std::string& prefix, int n) {
  fleet::MaintenanceRecord r;
  r.seat_id = seat_of(n);
  r.record_id = prefix + "-" + r.seat_id + "-" + std::to_string(n);
  r.kind = "zero_check";
  r.started_ms = kDayStartMs + n;
  r.finished_ms = r.started_ms + 90'000;
  r.passed = true;
  r.summary = "all 72 sensors within limits";
  r.details_json = R"({"mat": "thesis", "max_offset_kpa": 0.12, "sensors_out": 0})";
  r.duration_ms = 90'000;
  return r;
}

// Table 1: batches of `size` records, in order, through the server over HTTPS; beside it the same
// batches (another aircraft) handed to FleetStore::ingest directly, on the bench's connection; and
// four aircraft sending at once through the server.
fleet::Batch rate_batch(const std::string& id, int size, int b) {
  fleet::Batch batch{.aircraft_id = id, .batch_seq = b + 1};
  for (int i = 0; i < size; ++i) batch.records.push_back(record(id, b * size + i));
  return batch;
}

double send_all(const Pki& pki, std::uint16_t port, const std::string& id, int size, int batches) {
  fleet::HttpsClient client(pki.client(id, port));
  std::vector<std::string> bodies;
  for (int b = 0; b < batches; ++b) bodies.push_back(fleet::batch_to_json(rate_batch(id, size, b)));
  const auto start = Clock::now();
  for (const auto& body : bodies) {
    auto response = client.request("POST", "/v1/batches", body);
    check(response, "batch of " + std::to_string(size));
    if (response->status != 200) die("status " + std::to_string(response->status));
  }
  return seconds_since(start);
}

void records_per_second(const Pki& pki, std::uint16_t port, fleet::FleetStore& ground, int total) {
  std::cout
      << "\n| batch | batches | through fleet-server over HTTPS | FleetStore::ingest directly | "
         "4 aircraft at once over HTTPS |\n| --- | --- | --- | --- | --- |\n";
  for (int size : {100, 1000, 5000}) {
    const int batches = std::max(1, total / size);
    const double https_s = send_all(pki, port, "C-RATE" + std::to_string(size), size, batches);
    std::vector<fleet::Batch> direct;
    for (int b = 0; b < batches; ++b)
      direct.push_back(rate_batch("C-DIR" + std::to_string(size), size, b));
    const auto start = Clock::now();
    for (const auto& batch : direct) check(ground.ingest(batch), "direct ingest");
    const double direct_s = seconds_since(start);
    std::vector<std::thread> senders;
    std::vector<double> took(4);
    const auto all_start = Clock::now();
    for (int a = 0; a < 4; ++a) {
      senders.emplace_back([&, a] {
        took[a] = send_all(pki, port, "C-PAR" + std::to_string(size) + "-" + std::to_string(a),
                           size, std::max(1, batches / 4));
      });
    }
    for (auto& t : senders) t.join();
    const double parallel_s = seconds_since(all_start);
    const int parallel_records = 4 * std::max(1, batches / 4) * size;
    std::printf(
        "| %d | %d | %.0f records/s (%.1f ms a batch) | %.0f records/s | %.0f records/s |\n", size,
        batches, batches * size / https_s, 1000.0 * https_s / batches, batches * size / direct_s,
        parallel_records / parallel_s);
  }
}

// Table 2: a 300-seat aircraft's day in a hub file, sent by gate-sync --once.
void one_aircraft_day(const Pki& pki, std::uint16_t port, fleet::FleetStore& ground) {
  const std::string id = "C-GDAY";
  const std::string hub_path = pki.path("day-hub.db");
  constexpr int kSeats = 300;
  constexpr int kFlights = 6;
  int records = 0;
  int audit_rows = 0;
  {
    auto hub = storage::CabinStore::open(
        hub_path, {.database = {.durability = storage::Durability::kProcessCrash}});
    check(hub.status(), "hub file");
    auto txn = hub->begin();
    check(txn.status(), "hub transaction");
    for (int s = 0; s < kSeats; ++s)
      check(hub->upsert_seat(seat_of(s), "thesis", kDayStartMs), "seat");
    for (int f = 0; f < kFlights; ++f) {
      for (int s = 0; s < kSeats; ++s) {
        const std::string seat = seat_of(s);
        for (const auto kind :
             {storage::MaintenanceKind::kZeroCheck, storage::MaintenanceKind::kPrecondition}) {
          storage::StoredRecord r;
          r.record_id = seat + "-boot" + std::to_string(f) + "-" + std::to_string(records);
          r.seat_id = seat;
          r.kind = kind;
          r.started_ms = kDayStartMs + f * 4 * 3'600'000LL + s;
          r.finished_ms = r.started_ms + 90'000;
          r.passed = true;
          r.summary = "within limits";
          r.details_json = R"({"max_offset_kpa": 0.1})";
          r.duration_ms = 90'000;
          check(hub->record_maintenance(r), "record");
          ++records;
        }
        for (const char* kind : {"assign", "deboard"}) {
          check(hub->append_audit(
                    {.time_ms = kDayStartMs + f * 4 * 3'600'000LL + s,
                     .actor = "hub",
                     .kind = kind,
                     .seat_id = seat,
                     .detail = R"({"passenger": "p-)" + std::to_string(f * kSeats + s) + "\"}"}),
                "audit");
          ++audit_rows;
        }
      }
      for (int phase = 0; phase < 8; ++phase) {  // taxi, take-off, ... for the flight
        check(hub->append_audit({.time_ms = kDayStartMs + f * 4 * 3'600'000LL + phase,
                                 .actor = "crew:FA1",
                                 .kind = "phase",
                                 .detail = "phase " + std::to_string(phase)}),
              "audit");
        ++audit_rows;
      }
    }
    for (int s = 0; s < kSeats; ++s) {
      storage::StoredCalibrationSet set{.set_id = seat_of(s) + "-cal-day",
                                        .seat_id = seat_of(s),
                                        .mat_name = "thesis",
                                        .created_ms = kDayStartMs,
                                        .calibration_json = R"({"gains": [1.0, 0.98, 1.02]})"};
      check(hub->save_calibration(set), "calibration");
    }
    check(txn->commit(), "hub commit");
  }
  const std::vector<std::string> argv = {GATE_SYNC,
                                         "--hub-db",
                                         hub_path,
                                         "--aircraft",
                                         id,
                                         "--state",
                                         pki.path("day-state.json"),
                                         "--ground",
                                         "127.0.0.1:" + std::to_string(port),
                                         "--server-name",
                                         kGroundName,
                                         "--cert",
                                         pki.path(id + ".pem"),
                                         "--key",
                                         pki.path(id + ".key"),
                                         "--ground-ca",
                                         pki.path("ground-ca.pem"),
                                         "--once",
                                         "--batch-items",
                                         "2000",
                                         "--read-limit",
                                         "100000"};
  const int items = records + audit_rows + kSeats;
  const auto start = Clock::now();
  std::string output;
  const int rc = test_support::run_tool(argv, &output);
  const double s = seconds_since(start);
  if (rc != 0) die("gate-sync --once exited " + std::to_string(rc) + ": " + output);
  auto sync = ground.sync_state(id);
  check(sync, "sync state");
  std::printf(
      "\n| one 300-seat aircraft's day | items | batches | gate-sync --once, start to exit |\n"
      "| --- | --- | --- | --- |\n| %d records, %d audit rows, %d calibration sets | %d | %lld | "
      "%.2f s |\n",
      records, audit_rows, kSeats, items, static_cast<long long>(sync->confirmed_seq), s);
}

// Table 3: `aircraft` uplinks at once, each its own certificate, state file and thread.
void many_aircraft(const Pki& pki, std::uint16_t port, fleet::FleetStore& ground, int aircraft) {
  constexpr int kRecords = 1000;
  constexpr int kAudit = 200;
  std::vector<std::string> ids;
  for (int a = 0; a < aircraft; ++a) ids.push_back("C-F" + std::to_string(1000 + a));
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::atomic<int> failed_syncs{0};
  std::atomic<std::int64_t> inserted{0};
  std::atomic<std::int64_t> duplicates{0};
  std::vector<double> done_s(aircraft, 0);
  std::vector<std::thread> threads;
  Clock::time_point start;
  for (int a = 0; a < aircraft; ++a) {
    threads.emplace_back([&, a] {
      const std::string& id = ids[a];
      fleet::UplinkOptions o{.ground = pki.client(id, port),
                             .state_path = pki.path(id + "-state.json"),
                             .max_batch_items = 500,
                             .backoff = {.first_ms = 200, .max_ms = 2000}};
      auto uplink = fleet::Uplink::open(id, o);
      if (!uplink.ok()) die(uplink.to_string());
      fleet::Batch items{.aircraft_id = id};
      for (int i = 0; i < kRecords; ++i) items.records.push_back(record(id, i));
      for (int i = 1; i <= kAudit; ++i) {
        items.audit_rows.push_back({.cabin_audit_id = i,
                                    .time_ms = kDayStartMs + i,
                                    .actor = "hub",
                                    .kind = "phase",
                                    .detail = "cruise"});
      }
      check(uplink->enqueue(items, {}), "enqueue");
      ++ready;
      while (!go) std::this_thread::yield();
      // Bounded: a sync that fails backs off and tries again, at most 50 times.
      for (int attempt = 0; attempt < 50 && uplink->planner().pending_batches() > 0; ++attempt) {
        const auto now_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
        if (uplink->planner().retry_at_ms() > now_ms) {
          std::this_thread::sleep_for(
              std::chrono::milliseconds(uplink->planner().retry_at_ms() - now_ms));
          continue;
        }
        auto outcome = uplink->sync(now_ms, 100);
        if (!outcome.ok()) {
          ++failed_syncs;
          continue;
        }
        inserted += static_cast<std::int64_t>(outcome->counts.inserted);
        duplicates += static_cast<std::int64_t>(outcome->counts.duplicates);
      }
      done_s[a] = seconds_since(start);
    });
  }
  while (ready < aircraft) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  start = Clock::now();
  go = true;
  for (auto& t : threads) t.join();
  const double wall_s = seconds_since(start);
  std::sort(done_s.begin(), done_s.end());
  auto conflicts = ground.conflicts();
  check(conflicts, "conflicts");
  int confirmed_all = 0;
  for (const auto& id : ids) {
    auto s = ground.sync_state(id);
    if (s.ok() && s->confirmed_seq == 3) ++confirmed_all;
  }
  const std::int64_t expected = static_cast<std::int64_t>(aircraft) * (kRecords + kAudit);
  std::printf(
      "\n| aircraft at once | items each | wall | slowest aircraft | median aircraft | items/s | "
      "failed syncs (retried) | on the ground | duplicates stored | conflicts | all confirmed |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
      "| %d | %d | %.2f s | %.2f s | %.2f s | %.0f | %d | %lld of %lld inserted once | %lld | %zu "
      "| %d of %d |\n",
      aircraft, kRecords + kAudit, wall_s, done_s.back(), done_s[done_s.size() / 2],
      static_cast<double>(expected) / wall_s, failed_syncs.load(),
      static_cast<long long>(inserted.load()), static_cast<long long>(expected),
      static_cast<long long>(duplicates.load()), conflicts->size(), confirmed_all, aircraft);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gate_link_bench: the gate link end to end (fleet-server, HTTPS, PostgreSQL)"};
  int aircraft = 100;
  int rate_records = 20000;
  int server_threads = 4;
  app.add_option("--aircraft", aircraft, "aircraft syncing at once")->check(CLI::Range(1, 500));
  app.add_option("--rate-records", rate_records, "records per batch size in table 1");
  app.add_option("--server-threads", server_threads, "fleet-server --threads");
  CLI11_PARSE(app, argc, argv);

  const std::string dir = "/tmp/gate-bench-" + std::to_string(::getpid());
  int rc = 0;
  {
    Pki pki(dir);
    for (int size : {100, 1000, 5000}) {
      pki.add_aircraft("C-RATE" + std::to_string(size));
      for (int a = 0; a < 4; ++a) {
        pki.add_aircraft("C-PAR" + std::to_string(size) + "-" + std::to_string(a));
      }
    }
    pki.add_aircraft("C-GDAY");
    for (int a = 0; a < aircraft; ++a) pki.add_aircraft("C-F" + std::to_string(1000 + a));

    auto pg = fleet::LocalPostgres::start({.durable = true});
    check(pg, "postgres");
    check(pg->create_database("fleet"), "database");
    auto ground = fleet::FleetStore::open(pg->conninfo("fleet"));
    check(ground, "store");
    const std::string port_file = pki.path("port");
    test_support::ChildProcess server({FLEET_SERVER, "--db", pg->conninfo("fleet"), "--listen",
                                       "127.0.0.1:0", "--cert", pki.path("ground.pem"), "--key",
                                       pki.path("ground.key"), "--aircraft-ca",
                                       pki.path("aircraft-ca.pem"), "--port-file", port_file,
                                       "--threads", std::to_string(server_threads)});
    std::uint16_t port = 0;
    for (int i = 0; i < 1000 && port == 0 && server.running(); ++i) {
      if (auto text = common::read_file(port_file))
        port = static_cast<std::uint16_t>(std::stoi(*text));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (port == 0) die("fleet-server did not start: " + server.output());
    std::cout << "fleet-server --threads " << server_threads << ", PostgreSQL 15 fsync on\n";
    records_per_second(pki, port, *ground, rate_records);
    one_aircraft_day(pki, port, *ground);
    many_aircraft(pki, port, *ground, aircraft);
  }
  std::filesystem::remove_all(dir);
  return rc;
}
