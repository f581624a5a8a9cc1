#include "cabin_panel/maintenance_view.hpp"

#include <charconv>

#include "storage/cabin_store.hpp"
#include "storage/time_text.hpp"

namespace cabin_panel {

using nlohmann::json;

namespace {

MaintenanceQuery bad(const std::string& message) {
  return {400, {{"ok", false}, {"error", "bad_request"}, {"message", message}}};
}

MaintenanceQuery unreadable(const storage::Error& e) {
  return {503, {{"ok", false}, {"error", "storage"}, {"message", e.message}}};
}

storage::Result<storage::CabinStore> open_read_only(const std::string& db) {
  storage::StoreOptions options;
  options.database.read_only = true;
  return storage::CabinStore::open(db, options);
}

const std::string* field(const std::map<std::string, std::string>& q, const char* key) {
  const auto it = q.find(key);
  return it == q.end() || it->second.empty() ? nullptr : &it->second;
}

}  // namespace

MaintenanceQuery maintenance_history(const std::string& db,
                                     const std::map<std::string, std::string>& query,
                                     std::int64_t /*now_ms*/) {
  storage::HistoryFilter filter;
  filter.limit = 200;
  if (const std::string* seat = field(query, "seat")) {
    if (!storage::validate_seat_id(*seat).ok())
      return bad("seat: '" + *seat + "' is not a seat id");
    filter.seat_id = *seat;
  }
  if (const std::string* kind = field(query, "kind")) {
    auto k = storage::parse_maintenance_kind(*kind);
    if (!k.ok()) return bad("kind: " + k.error().message);
    filter.kind = k.value();
  }
  for (const char* key : {"since", "until"}) {
    if (const std::string* date = field(query, key)) {
      auto ms = storage::parse_date_utc_ms(*date);
      if (!ms.ok()) return bad(std::string(key) + ": " + ms.error().message);
      (std::string_view(key) == "since" ? filter.since_ms : filter.until_ms) = ms.value();
    }
  }
  if (const std::string* limit = field(query, "limit")) {
    int n = 0;
    const auto [end, ec] = std::from_chars(limit->data(), limit->data() + limit->size(), n);
    if (ec != std::errc() || end != limit->data() + limit->size() || n < 1 || n > 1000) {
      return bad("limit: '" + *limit + "' must be 1..1000");
    }
    filter.limit = n;
  }
  auto store = open_read_only(db);
  if (!store.ok()) return unreadable(store.error());
  auto rows = store.value().history(filter);
  if (!rows.ok()) return unreadable(rows.error());
  json records = json::array();
  for (const storage::StoredRecord& r : rows.value()) {
    json details = json::parse(r.details_json, nullptr, false);
    records.push_back({{"record_id", r.record_id},
                       {"seat", r.seat_id},
                       {"kind", storage::to_string(r.kind)},
                       {"started_ms", r.started_ms},
                       {"finished_ms", r.finished_ms},
                       {"passed", r.passed},
                       {"summary", r.summary},
                       {"duration_ms", r.duration_ms},
                       {"details", details.is_discarded() ? json(r.details_json) : details}});
  }
  return {200, {{"records", records}}};
}

MaintenanceQuery maintenance_due(const std::string& db,
                                 const std::map<std::string, std::string>& query,
                                 std::int64_t now_ms) {
  const std::string* older = field(query, "older_than");
  auto age = storage::parse_age_ms(older != nullptr ? *older : "90d");
  if (!age.ok()) return bad("older_than: " + age.error().message);
  const std::string* seat = field(query, "seat");
  const std::string* kind = field(query, "kind");
  auto store = open_read_only(db);
  if (!store.ok()) return unreadable(store.error());
  auto rows = store.value().due(now_ms, age.value());
  if (!rows.ok()) return unreadable(rows.error());
  json due = json::array();
  for (const storage::DueItem& d : rows.value()) {
    if (seat != nullptr && d.seat_id != *seat) continue;
    if (kind != nullptr && storage::to_string(d.kind) != *kind) continue;
    json j = {{"seat", d.seat_id}, {"kind", storage::to_string(d.kind)}};
    j["last_passed_ms"] = d.last_passed_ms ? json(*d.last_passed_ms) : json(nullptr);
    due.push_back(std::move(j));
  }
  return {200, {{"due", due}}};
}

}  // namespace cabin_panel
