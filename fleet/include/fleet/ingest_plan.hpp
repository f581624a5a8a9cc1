// The exactly-once rule as a pure function. An ingest runs in two steps around the database:
//
//   1. plan_ingest(batch): validates, puts every item in canonical form (fleet/content.hpp) and
//      lists each distinct key once, in one global order (kind, then key). The adapter claims
//      those keys in the ledger in that order (INSERT ... ON CONFLICT DO NOTHING RETURNING), so
//      two servers ingesting overlapping batches lock rows in the same order and never deadlock.
//   2. judge(plan, claimed, stored): with the keys this transaction claimed and the hashes
//      stored for the others, each item is inserted (its key was claimed for it), a duplicate
//      (same key, same hash as stored) or a conflict (same key, other hash), kept for review.
//
//   auto plan = fleet::plan_ingest(batch);
//   ... claimed = ledger insert of plan->claims; stored = ledger hashes of the rest ...
//   auto verdicts = fleet::judge(*plan, claimed, stored);
//   // write verdicts->to_store into the typed tables, verdicts->conflicts into conflicts
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "fleet/content.hpp"
#include "fleet/items.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct ItemKey {
  ItemKind kind = ItemKind::kRecord;
  std::string key{};
  friend auto operator<=>(const ItemKey&, const ItemKey&) = default;
};

enum class ItemOutcome : std::uint8_t { kInserted, kDuplicate, kConflict };
std::string_view to_string(ItemOutcome outcome);  // "inserted", "duplicate", "conflict"

struct IngestPlan {
  std::string aircraft_id{};
  std::int64_t batch_seq = 0;
  std::vector<ContentItem> items{};          // in batch order
  std::vector<std::size_t> sorted{};         // every item, in key order (batch order among equals)
  std::vector<std::size_t> claims{};         // first item of each distinct key, in key order
  std::vector<std::string> seat_ids{};       // positions the typed rows refer to, sorted, distinct
  std::vector<std::string> unit_serials{};   // units the installations refer to, sorted, distinct
  std::vector<std::string> passenger_ids{};  // passengers the contributions name, sorted, distinct

  ItemKey key_of(std::size_t item) const { return {items[item].kind, items[item].key}; }
};

Result<IngestPlan> plan_ingest(const Batch& batch);

struct IngestCounts {
  std::size_t inserted = 0;
  std::size_t duplicates = 0;
  std::size_t conflicts = 0;
  friend bool operator==(const IngestCounts&, const IngestCounts&) = default;
};

struct Verdicts {
  std::vector<ItemOutcome> outcomes{};  // one per item, in batch order
  std::vector<std::size_t> to_store{};  // items whose rows this transaction writes, key order
  // Items kept for review, one per distinct (key, hash), key order; and the hash stored for
  // each one's key.
  std::vector<std::size_t> conflicts{};
  std::vector<std::string> conflict_stored_sha256{};
  IngestCounts counts{};
};

// claimed: the keys of plan.claims whose ledger row this transaction inserted. stored: the
// ledger's hash for every other key of the plan. A key in neither is kInternal (the adapter
// lost a row).
Result<Verdicts> judge(const IngestPlan& plan, const std::set<ItemKey>& claimed,
                       const std::map<ItemKey, std::string>& stored);

}  // namespace fleet
