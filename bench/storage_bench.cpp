// The hub's write rate: one maintenance record inserted through storage::CabinStore (one
// BEGIN IMMEDIATE transaction, as the hub stores a seat's record before acknowledging it), on a
// file in /tmp, with each durability setting: kPowerLoss (synchronous=FULL, the hub's) beside
// kProcessCrash (synchronous=NORMAL). The difference is the fsync of the WAL at each commit.
//
//   build/dev/bench/storage_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <optional>
#include <string>

#include "storage/cabin_store.hpp"

namespace {

constexpr std::int64_t kT0 = 1'772'323'200'000;  // 2026-03-01T00:00:00Z

void remove_db(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path + suffix).c_str());
}

void BM_RecordMaintenance(benchmark::State& state) {
  const auto durability = static_cast<storage::Durability>(state.range(0));
  const std::string path = "/tmp/storage-bench-" + std::to_string(::getpid()) + "-" +
                           std::to_string(state.range(0)) + ".db";
  remove_db(path);
  storage::StoreOptions options;
  options.database.durability = durability;
  auto opened = storage::CabinStore::open(path, options);
  if (!opened.ok() || !opened->upsert_seat("12C", "thesis", kT0).ok()) {
    state.SkipWithError("cannot open the database");
    return;
  }
  std::optional<storage::CabinStore> store(std::move(*opened));
  storage::StoredRecord record;
  record.seat_id = "12C";
  record.kind = storage::MaintenanceKind::kZeroCheck;
  record.started_ms = kT0;
  record.finished_ms = kT0 + 30'000;
  record.duration_ms = 30'000;
  record.passed = true;
  record.summary = "zero check: 72 FSRs within 3 counts";
  record.details_json = R"({"sensors": 72, "max_counts": 3})";
  std::int64_t n = 0;
  for (auto _ : state) {
    record.record_id = "12C-bench-" + std::to_string(n++);
    auto outcome = store->record_maintenance(record);
    if (!outcome.ok()) {
      state.SkipWithError("insert failed");
      break;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(durability == storage::Durability::kPowerLoss ? "FULL" : "NORMAL");
  store.reset();  // closed before its files go
  remove_db(path);
}
BENCHMARK(BM_RecordMaintenance)
    ->Arg(static_cast<int>(storage::Durability::kProcessCrash))
    ->Arg(static_cast<int>(storage::Durability::kPowerLoss))
    ->ArgName("durability")
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
