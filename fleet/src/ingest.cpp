// FleetStore::ingest: one batch in one transaction, the exactly-once rule of
// fleet/ingest_plan.hpp around the statements of ingest_sql.hpp.
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "fleet/fleet_store.hpp"
#include "fleet/sync.hpp"
#include "ingest_sql.hpp"

namespace fleet {

namespace {

using nlohmann::json;

// A serialization failure or deadlock is the other server's turn: wait a little, more each time.
constexpr std::chrono::milliseconds kRetryBackoffStep{5};

Error with_context(const Error& error, const std::string& what) {
  return Error{error.code, what + ": " + error.message};
}

std::string text_array(const std::vector<std::string>& values) { return json(values).dump(); }

// A JSON array of the items' canonical content, for jsonb_to_recordset.
std::string content_array(const IngestPlan& plan, const std::vector<std::size_t>& items) {
  std::string out = "[";
  for (std::size_t i : items) {
    if (out.size() > 1) out += ',';
    out += plan.items[i].content;
  }
  out += ']';
  return out;
}

std::string claims_array(const IngestPlan& plan) {
  json out = json::array();
  for (std::size_t i : plan.claims) {
    const ContentItem& item = plan.items[i];
    out.push_back({{"k", to_string(item.kind)}, {"key", item.key}, {"h", item.sha256}});
  }
  return out.dump();
}

std::string keys_array(const IngestPlan& plan, const std::set<ItemKey>& claimed) {
  json out = json::array();
  for (std::size_t i : plan.claims) {
    ItemKey key = plan.key_of(i);
    if (claimed.count(key) == 0) out.push_back({{"k", to_string(key.kind)}, {"key", key.key}});
  }
  return out.dump();
}

std::string conflicts_array(const IngestPlan& plan, const Verdicts& v) {
  std::string out = "[";
  for (std::size_t n = 0; n < v.conflicts.size(); ++n) {
    const ContentItem& item = plan.items[v.conflicts[n]];
    json row = {{"k", to_string(item.kind)},
                {"key", item.key},
                {"stored", v.conflict_stored_sha256[n]},
                {"h", item.sha256}};
    std::string text = row.dump();
    text.pop_back();  // the content is canonical JSON already: splice it in, not re-parse it
    text += ",\"content\":" + item.content + "}";
    if (out.size() > 1) out += ',';
    out += text;
  }
  out += ']';
  return out;
}

Result<ItemKey> read_key(const pg::QueryResult& rows, int row) {
  Result<ItemKind> kind = parse_item_kind(rows.text(row, 0));
  if (!kind.ok()) return kind.error();
  return ItemKey{*kind, rows.text(row, 1)};
}

}  // namespace

Result<IngestReport> FleetStore::ingest(const Batch& batch) {
  Result<IngestPlan> plan = plan_ingest(batch);
  if (!plan.ok()) return plan.error();
  const int attempts = options_.max_attempts < 1 ? 1 : options_.max_attempts;
  Error last;
  for (int attempt = 1; attempt <= attempts; ++attempt) {
    Result<IngestReport> report = ingest_once(*plan);
    if (report.ok()) {
      report->attempts = attempt;
      return report;
    }
    if (report.code() != ErrorCode::kRetry) return report;
    last = report.error();
    std::this_thread::sleep_for(kRetryBackoffStep * attempt);
  }
  return Error{ErrorCode::kRetry,
               "after " + std::to_string(attempts) + " attempts: " + last.message};
}

Result<IngestReport> FleetStore::ingest_once(const IngestPlan& plan) {
  const std::string what =
      "ingest batch " + std::to_string(plan.batch_seq) + " of " + plan.aircraft_id;
  const TimeMs now = options_.now_ms();
  const std::string now_text = pg::param(now);
  const std::string seq_text = pg::param(plan.batch_seq);
  const auto fail = [&](const Error& e) { return with_context(e, what); };

  Result<pg::Transaction> txn = pg::Transaction::begin(db_);
  if (!txn.ok()) return fail(txn.error());

  // What the items point at, in a fixed order: aircraft, positions, units, passengers.
  if (auto r = db_.run(sql::kUpsertAircraft, {plan.aircraft_id, now_text}); !r.ok()) {
    return fail(r.error());
  }
  if (!plan.seat_ids.empty()) {
    auto r = db_.run(sql::kUpsertPositions, {plan.aircraft_id, text_array(plan.seat_ids)});
    if (!r.ok()) return fail(r.error());
  }
  if (!plan.unit_serials.empty()) {
    auto r = db_.run(sql::kUpsertUnits, {text_array(plan.unit_serials), now_text});
    if (!r.ok()) return fail(r.error());
  }
  if (!plan.passenger_ids.empty()) {
    auto r = db_.run(sql::kUpsertPassengers, {text_array(plan.passenger_ids), now_text});
    if (!r.ok()) return fail(r.error());
  }

  // The claim and, for the keys it did not get, the hashes stored for them.
  std::set<ItemKey> claimed;
  std::map<ItemKey, std::string> stored;
  if (!plan.claims.empty()) {
    auto rows = db_.run(sql::kClaim, {claims_array(plan), plan.aircraft_id, seq_text, now_text});
    if (!rows.ok()) return fail(rows.error());
    for (int r = 0; r < rows->rows(); ++r) {
      Result<ItemKey> key = read_key(*rows, r);
      if (!key.ok()) return fail(key.error());
      claimed.insert(std::move(*key));
    }
  }
  if (claimed.size() < plan.claims.size()) {
    auto rows = db_.run(sql::kStoredHashes, {keys_array(plan, claimed)});
    if (!rows.ok()) return fail(rows.error());
    for (int r = 0; r < rows->rows(); ++r) {
      Result<ItemKey> key = read_key(*rows, r);
      if (!key.ok()) return fail(key.error());
      stored.emplace(std::move(*key), rows->text(r, 2));
    }
  }
  Result<Verdicts> verdicts = judge(plan, claimed, stored);
  if (!verdicts.ok()) return fail(verdicts.error());

  // The new items' rows, kind by kind (to_store is in key order, so grouped by kind).
  std::array<std::vector<std::size_t>, kItemKindCount> by_kind;
  for (std::size_t i : verdicts->to_store) {
    by_kind[static_cast<std::size_t>(plan.items[i].kind)].push_back(i);
  }
  for (std::size_t k = 0; k < by_kind.size(); ++k) {
    if (by_kind[k].empty()) continue;
    auto r = db_.run(sql::kInsertItems[k], {content_array(plan, by_kind[k]), seq_text, now_text});
    if (!r.ok()) return fail(r.error());
  }
  if (!verdicts->conflicts.empty()) {
    auto r = db_.run(sql::kInsertConflicts,
                     {conflicts_array(plan, *verdicts), plan.aircraft_id, seq_text, now_text});
    if (!r.ok()) return fail(r.error());
  }

  IngestReport report;
  report.aircraft_id = plan.aircraft_id;
  report.batch_seq = plan.batch_seq;
  report.counts = verdicts->counts;
  report.outcomes = verdicts->outcomes;
  {
    const IngestCounts& c = verdicts->counts;
    auto rows = db_.run(
        sql::kInsertBatch,
        {plan.aircraft_id, seq_text, pg::param(static_cast<int64_t>(plan.items.size())),
         pg::param(static_cast<int64_t>(c.inserted)), pg::param(static_cast<int64_t>(c.duplicates)),
         pg::param(static_cast<int64_t>(c.conflicts)), now_text});
    if (!rows.ok()) return fail(rows.error());
    report.batch_was_new = rows->rows() == 1;
  }
  {
    auto locked = db_.run(sql::kLockSync, {plan.aircraft_id, seq_text, now_text});
    if (!locked.ok()) return fail(locked.error());
    const std::int64_t confirmed = locked->int64(0, 0);
    auto after = db_.run(sql::kBatchesAfter, {plan.aircraft_id, pg::param(confirmed)});
    if (!after.ok()) return fail(after.error());
    std::vector<std::int64_t> seqs;
    seqs.reserve(static_cast<std::size_t>(after->rows()));
    for (int r = 0; r < after->rows(); ++r) seqs.push_back(after->int64(r, 0));
    report.confirmed_seq = advance_confirmed(confirmed, seqs);
    if (report.confirmed_seq != confirmed) {
      auto r = db_.run(sql::kSetConfirmed, {plan.aircraft_id, pg::param(report.confirmed_seq)});
      if (!r.ok()) return fail(r.error());
    }
  }
  if (Status s = txn->commit(); !s.ok()) return fail(s.error());
  return report;
}

}  // namespace fleet
