// Two fleet servers at once: two connections (each its own FleetStore, as two processes would
// have) ingest the same and overlapping batches concurrently. Nothing is lost, nothing stored
// twice, no conflict invented, and the aircraft ends confirmed at its last batch.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <thread>

#include "fleet_db_fixture.hpp"

using fleet::ItemKind;
using fleet::ItemOutcome;
using fleet_test::FleetDb;

namespace {

constexpr int kBatches = 30;
constexpr int kRecordsPerBatch = 40;
constexpr int kOverlap = 20;  // each batch repeats half of the one before it

fleet::Batch overlapping_batch(int seq) {
  fleet::Batch b{.aircraft_id = fleet_test::kAircraft, .batch_seq = seq};
  const int first = 1 + (seq - 1) * (kRecordsPerBatch - kOverlap);
  for (int n = first; n < first + kRecordsPerBatch; ++n) {
    b.records.push_back(fleet_test::record(n, n % 2 == 0 ? "12C" : "3A"));
  }
  b.contributions.push_back(fleet_test::contribution("p-" + std::to_string(seq % 7),
                                                     "F" + std::to_string(seq), 3.0, 2.0, 1000));
  b.audit_rows.push_back({.cabin_audit_id = seq,
                          .time_ms = seq,
                          .actor = "hub",
                          .kind = "phase",
                          .seat_id = std::nullopt,
                          .detail = "cruise"});
  return b;
}

constexpr std::size_t kDistinctRecords =
    static_cast<std::size_t>(kBatches * (kRecordsPerBatch - kOverlap) + kOverlap);

struct Tally {
  std::map<std::string, int> inserted_by_key;  // item key -> times reported inserted
  std::size_t items = 0;
  std::size_t conflicts = 0;
  int retries = 0;
  std::string error;
};

// Ingests the batches in the given order on a connection of its own.
void ingest_all(const std::string& conninfo, const std::vector<int>& seqs, bool reverse_items,
                std::atomic<int>& ready, Tally& tally) {
  auto store = fleet::FleetStore::open(conninfo, fleet_test::ground_options());
  ++ready;
  if (!store.ok()) {
    tally.error = store.to_string();
    return;
  }
  for (int spins = 0; ready.load() < 2 && spins < 5000; ++spins) {  // bounded: about 5 s
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (int seq : seqs) {
    fleet::Batch batch = overlapping_batch(seq);
    if (reverse_items) std::reverse(batch.records.begin(), batch.records.end());
    auto plan = fleet::plan_ingest(batch);
    auto report = store->ingest(batch);
    if (!report.ok() || !plan.ok()) {
      tally.error = report.to_string();
      return;
    }
    tally.items += report->outcomes.size();
    tally.conflicts += report->counts.conflicts;
    tally.retries += report->attempts - 1;
    for (std::size_t i = 0; i < report->outcomes.size(); ++i) {
      if (report->outcomes[i] == ItemOutcome::kInserted) {
        ++tally.inserted_by_key[std::string(to_string(plan->items[i].kind)) + plan->items[i].key];
      }
    }
  }
}

void expect_exactly_once(fleet::FleetStore& store, const Tally& a, const Tally& b) {
  ASSERT_TRUE(a.error.empty()) << a.error;
  ASSERT_TRUE(b.error.empty()) << b.error;
  std::map<std::string, int> inserted = a.inserted_by_key;
  for (const auto& [key, n] : b.inserted_by_key) inserted[key] += n;
  for (const auto& [key, n] : inserted) EXPECT_EQ(n, 1) << key << " inserted " << n << " times";
  EXPECT_EQ(inserted.size(), kDistinctRecords + 2 * kBatches);  // + contributions, audit rows
  EXPECT_EQ(a.conflicts + b.conflicts, 0u);

  auto counts = store.item_counts();
  ASSERT_TRUE(counts.ok()) << counts.to_string();
  EXPECT_EQ(counts->at(ItemKind::kRecord), static_cast<std::int64_t>(kDistinctRecords));
  EXPECT_EQ(counts->at(ItemKind::kContribution), kBatches);
  EXPECT_EQ(counts->at(ItemKind::kAuditRow), kBatches);
  auto conflicts = store.conflicts();
  ASSERT_TRUE(conflicts.ok());
  EXPECT_TRUE(conflicts->empty());
  auto sync = store.sync_state(fleet_test::kAircraft);
  ASSERT_TRUE(sync.ok()) << sync.to_string();
  EXPECT_EQ(sync->confirmed_seq, kBatches);
  // Which connection stored what varies run to run; the sum may not.
  std::cout << "inserted by the first connection " << a.inserted_by_key.size() << ", by the second "
            << b.inserted_by_key.size() << "; retries " << a.retries + b.retries << "\n";
}

std::vector<int> seqs_forward() {
  std::vector<int> out;
  for (int seq = 1; seq <= kBatches; ++seq) out.push_back(seq);
  return out;
}

}  // namespace

TEST_F(FleetDb, TwoConnectionsIngestingOverlappingBatchesInOppositeOrdersStoreEachItemOnce) {
  std::vector<int> backward = seqs_forward();
  std::reverse(backward.begin(), backward.end());
  std::atomic<int> ready{0};
  Tally a;
  Tally b;
  const std::string conninfo = server().conninfo("fleet");
  std::thread first(ingest_all, conninfo, seqs_forward(), false, std::ref(ready), std::ref(a));
  std::thread second(ingest_all, conninfo, backward, true, std::ref(ready), std::ref(b));
  first.join();
  second.join();
  expect_exactly_once(store(), a, b);
}

TEST_F(FleetDb, TwoConnectionsIngestingTheSameBatchesAtOnceStoreEachItemOnce) {
  std::atomic<int> ready{0};
  Tally a;
  Tally b;
  const std::string conninfo = server().tcp_conninfo("fleet");  // one over TCP, one over Unix
  std::thread first(ingest_all, conninfo, seqs_forward(), false, std::ref(ready), std::ref(a));
  std::thread second(ingest_all, server().conninfo("fleet"), seqs_forward(), true, std::ref(ready),
                     std::ref(b));
  first.join();
  second.join();
  expect_exactly_once(store(), a, b);
  EXPECT_EQ(a.items + b.items, 2u * kBatches * (kRecordsPerBatch + 2));
}
