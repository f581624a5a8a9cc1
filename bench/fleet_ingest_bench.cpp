// The ground's ingest rate: FleetStore::ingest of batches of new maintenance records (one
// transaction per batch) at batch sizes 1, 100 and 1000 side by side, and of a batch of 1000
// resent records (all duplicates), on a throwaway PostgreSQL 15 on this machine (Unix socket)
// with the server's default durability: fsync on, synchronous commit.
//
//   build/release/bench/fleet_ingest_bench --benchmark_repetitions=5
//     --benchmark_report_aggregates_only   (one line)
#include <benchmark/benchmark.h>

#include <cstdio>
#include <optional>
#include <string>

#include "fleet/fleet_store.hpp"
#include "fleet/local_postgres.hpp"

namespace {

constexpr fleet::TimeMs kT0 = 1'772'323'200'000;  // 2026-03-01T00:00:00Z
constexpr const char* kSeats[] = {"1A", "1B", "2A", "2B", "12C", "12D", "30K"};

std::optional<fleet::LocalPostgres> g_server;
std::int64_t g_next_record = 0;
std::int64_t g_next_batch = 0;

fleet::MaintenanceRecord bench_record(std::int64_t n) {
  fleet::MaintenanceRecord r;
  r.seat_id = kSeats[n % 7];
  r.record_id = r.seat_id + "-bench-" + std::to_string(n);
  r.kind = "zero_check";
  r.started_ms = kT0 + n;
  r.finished_ms = r.started_ms + 30'000;
  r.passed = true;
  r.summary = "zero check: 72 FSRs within 3 counts";
  r.details_json = R"({"sensors": 72, "max_counts": 3})";
  r.duration_ms = 30'000;
  return r;
}

fleet::Batch next_batch(std::int64_t size) {
  fleet::Batch b{.aircraft_id = "C-GSEA", .batch_seq = ++g_next_batch};
  for (std::int64_t i = 0; i < size; ++i) b.records.push_back(bench_record(g_next_record++));
  return b;
}

std::optional<fleet::FleetStore> open_store(benchmark::State& state) {
  auto store = fleet::FleetStore::open(g_server->conninfo("fleet"));
  if (!store.ok()) {
    state.SkipWithError(store.to_string().c_str());
    return std::nullopt;
  }
  return std::move(*store);
}

void BM_IngestNewRecords(benchmark::State& state) {
  auto store = open_store(state);
  if (!store) return;
  const std::int64_t size = state.range(0);
  for (auto _ : state) {
    state.PauseTiming();
    const fleet::Batch batch = next_batch(size);
    state.ResumeTiming();
    auto report = store->ingest(batch);
    if (!report.ok() || report->counts.inserted != static_cast<std::size_t>(size)) {
      state.SkipWithError(report.ok() ? "not all inserted" : report.to_string().c_str());
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * size);
}
BENCHMARK(BM_IngestNewRecords)->ArgName("batch")->Arg(1)->Arg(100)->Arg(1000)->UseRealTime();

void BM_IngestResentRecords(benchmark::State& state) {
  auto store = open_store(state);
  if (!store) return;
  const std::int64_t size = state.range(0);
  const fleet::Batch batch = next_batch(size);
  if (auto first = store->ingest(batch); !first.ok()) {
    state.SkipWithError(first.to_string().c_str());
    return;
  }
  for (auto _ : state) {
    auto report = store->ingest(batch);
    if (!report.ok() || report->counts.duplicates != static_cast<std::size_t>(size)) {
      state.SkipWithError(report.ok() ? "not all duplicates" : report.to_string().c_str());
      break;
    }
  }
  state.SetItemsProcessed(state.iterations() * size);
}
BENCHMARK(BM_IngestResentRecords)->ArgName("batch")->Arg(1000)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  fleet::LocalPostgresOptions options;
  options.durable = true;  // pay the fsync at each commit, as a production server does
  auto server = fleet::LocalPostgres::start(options);
  if (!server.ok()) {
    std::fprintf(stderr, "fleet_ingest_bench: %s\n", server.to_string().c_str());
    return 1;
  }
  g_server.emplace(std::move(*server));
  if (auto s = g_server->create_database("fleet"); !s.ok()) {
    std::fprintf(stderr, "fleet_ingest_bench: %s\n", s.to_string().c_str());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  g_server.reset();  // stopped by its PID, its directory removed
  return 0;
}
