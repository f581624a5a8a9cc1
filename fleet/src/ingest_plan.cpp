#include "fleet/ingest_plan.hpp"

#include <algorithm>
#include <numeric>

namespace fleet {

std::string_view to_string(ItemOutcome outcome) {
  switch (outcome) {
    case ItemOutcome::kInserted:
      return "inserted";
    case ItemOutcome::kDuplicate:
      return "duplicate";
    case ItemOutcome::kConflict:
      return "conflict";
  }
  return "unknown";
}

namespace {

std::vector<std::string> sorted_distinct(std::vector<std::string> values) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  return values;
}

// The seats that typed rows point at (records, calibration sets, contributions and
// installations must name a position; findings and audit rows only say what was said).
std::vector<std::string> referenced_seats(const Batch& batch) {
  std::vector<std::string> seats;
  for (const auto& r : batch.records) seats.push_back(r.seat_id);
  for (const auto& c : batch.calibration_sets) seats.push_back(c.seat_id);
  for (const auto& p : batch.contributions) seats.push_back(p.seat_id);
  for (const auto& i : batch.installations) seats.push_back(i.seat_id);
  return sorted_distinct(std::move(seats));
}

}  // namespace

Result<IngestPlan> plan_ingest(const Batch& batch) {
  Result<std::vector<ContentItem>> items = canonical_items(batch);
  if (!items.ok()) return items.error();
  IngestPlan plan;
  plan.aircraft_id = batch.aircraft_id;
  plan.batch_seq = batch.batch_seq;
  plan.items = std::move(*items);

  // Key order, and batch order among equal keys, so the first occurrence leads its key.
  std::vector<std::size_t>& order = plan.sorted;
  order.resize(plan.items.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return plan.key_of(a) < plan.key_of(b); });
  for (std::size_t i : order) {
    if (plan.claims.empty() || plan.key_of(plan.claims.back()) != plan.key_of(i)) {
      plan.claims.push_back(i);
    }
  }
  plan.seat_ids = referenced_seats(batch);
  std::vector<std::string> units;
  for (const auto& i : batch.installations) units.push_back(i.unit_serial);
  plan.unit_serials = sorted_distinct(std::move(units));
  std::vector<std::string> passengers;
  for (const auto& c : batch.contributions) passengers.push_back(c.passenger_id);
  plan.passenger_ids = sorted_distinct(std::move(passengers));
  return plan;
}

Result<Verdicts> judge(const IngestPlan& plan, const std::set<ItemKey>& claimed,
                       const std::map<ItemKey, std::string>& stored) {
  Verdicts v;
  v.outcomes.assign(plan.items.size(), ItemOutcome::kDuplicate);
  // The hash each key now has in the ledger: this batch's first item's, or the stored one.
  std::map<ItemKey, std::string_view> ledger;
  for (std::size_t i : plan.claims) {
    ItemKey key = plan.key_of(i);
    if (claimed.count(key) != 0) {
      v.outcomes[i] = ItemOutcome::kInserted;
      v.to_store.push_back(i);
      ledger.emplace(std::move(key), plan.items[i].sha256);
      continue;
    }
    const auto it = stored.find(key);
    if (it == stored.end()) {
      return Error{ErrorCode::kInternal, std::string(to_string(key.kind)) + " " + key.key +
                                             ": neither claimed nor stored in the ledger"};
    }
    ledger.emplace(std::move(key), it->second);
  }
  // Every item against the hash its key has in the ledger; the sorted order keeps a key's
  // items together, so a conflict is kept once per distinct (key, hash).
  std::set<std::pair<ItemKey, std::string>> kept;
  for (std::size_t j : plan.sorted) {
    if (v.outcomes[j] == ItemOutcome::kInserted) continue;
    ItemKey key = plan.key_of(j);
    const std::string_view ledger_hash = ledger.at(key);
    if (plan.items[j].sha256 == ledger_hash) continue;  // a duplicate
    v.outcomes[j] = ItemOutcome::kConflict;
    if (kept.emplace(std::move(key), plan.items[j].sha256).second) {
      v.conflicts.push_back(j);
      v.conflict_stored_sha256.emplace_back(ledger_hash);
    }
  }
  for (ItemOutcome o : v.outcomes) {
    if (o == ItemOutcome::kInserted) ++v.counts.inserted;
    if (o == ItemOutcome::kDuplicate) ++v.counts.duplicates;
    if (o == ItemOutcome::kConflict) ++v.counts.conflicts;
  }
  return v;
}

}  // namespace fleet
