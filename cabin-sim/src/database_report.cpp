// What the hub's database holds at the end of the flight, and the checks on it: records stored
// exactly once, every maintenance campaign done, learned settings kept, drift reported.
#include <set>
#include <tuple>

#include "cabin.hpp"
#include "common/files.hpp"

namespace cabin_sim::detail {
namespace {

using History = std::vector<storage::StoredRecord>;

constexpr std::size_t kMaxFindings = 50;

// The records by kind, the first findings, and how many repeat a seat, kind and start time.
struct RecordCount {
  std::map<std::string, int> by_kind;
  ojson findings = ojson::array();
  int duplicates = 0;
};

RecordCount count_records(const History& history) {
  RecordCount c;
  std::set<std::tuple<std::string, int, std::int64_t>> seen;
  for (const storage::StoredRecord& r : history) {
    const std::string kind(storage::to_string(r.kind));
    ++c.by_kind[kind];
    if (!seen.emplace(r.seat_id, static_cast<int>(r.kind), r.started_ms).second) ++c.duplicates;
    if (c.findings.size() < kMaxFindings) {
      c.findings.push_back(
          {{"seat", r.seat_id}, {"kind", kind}, {"passed", r.passed}, {"summary", r.summary}});
    }
  }
  return c;
}

bool has_finding(const History& history, const std::string& seat) {
  for (const storage::StoredRecord& r : history) {
    if (r.seat_id == seat && r.kind == storage::MaintenanceKind::kFinding) return true;
  }
  return false;
}

}  // namespace

const storage::StoredRecord* record_of(const History& history, const Maintenance& m,
                                       const std::string& seat) {
  for (const storage::StoredRecord& r : history) {
    const std::string kind(storage::to_string(r.kind));
    if (r.seat_id == seat && kind == m.kind &&
        static_cast<double>(r.finished_ms) >= m.ordered_wall_ms - 1000.0) {
      return &r;
    }
  }
  return nullptr;
}

ojson Cabin::read_database(ojson& checks) {
  ojson out = ojson::object();
  auto store = storage::CabinStore::open(db_);
  if (!store) {
    checks["database_readable"] = {{"passed", false}, {"detail", store.error().message}};
    return out;
  }
  auto history = store->history({});
  if (!history) {
    checks["database_readable"] = {{"passed", false}, {"detail", history.error().message}};
    return out;
  }
  RecordCount count = count_records(*history);
  out["records"] = count.by_kind;
  out["findings"] = std::move(count.findings);
  checks["records_exactly_once"] = records_exactly_once(history->size(), count.duplicates);
  maintenance_checks(*history, checks);
  if (o_.scenario.contains("deboard") && o_.scenario.contains("flight")) {
    learned_settings_check(*store, out, checks);
  }
  if (!drifting_seats_.empty()) drift_check(*history, checks);
  return out;
}

// Every record a seat made reached the hub (the outboxes are empty) and is stored once.
ojson Cabin::records_exactly_once(std::size_t stored, int duplicates) const {
  std::vector<std::string> undelivered;
  for (const auto& s : seats_) {
    const json outbox = json::parse(common::read_file(s->outbox).value_or(""), nullptr, false);
    if (outbox.is_object() && outbox.contains("records") && !outbox["records"].empty()) {
      undelivered.push_back(s->plan.seat_id + " (" + std::to_string(outbox["records"].size()) +
                            ")");
    }
  }
  return {{"passed", duplicates == 0 && undelivered.empty()},
          {"detail", std::to_string(stored) + " records stored, " + std::to_string(duplicates) +
                         " duplicated" +
                         (undelivered.empty() ? ", every outbox empty"
                                              : ", still in outboxes: " + join(undelivered))}};
}

// Maintenance campaigns: a record of that kind from each seat after it was ordered.
void Cabin::maintenance_checks(const History& history, ojson& checks) const {
  for (const Maintenance& m : maintenance_) {
    std::vector<std::string> missing;
    int passed = 0;
    for (const std::string& seat : m.seats) {
      const storage::StoredRecord* r = record_of(history, m, seat);
      if (r == nullptr) {
        missing.push_back(seat);
      } else {
        passed += r->passed ? 1 : 0;
      }
    }
    checks["maintenance_" + m.kind] = {
        {"passed", missing.empty() && !m.seats.empty() && m.seats.size() == seats_.size()},
        {"detail", std::to_string(m.seats.size()) + " seats ordered, " +
                       std::to_string(m.seats.size() - missing.size()) + " records, " +
                       std::to_string(passed) + " passed" +
                       (missing.empty() ? "" : "; no record from " + join(missing))}};
  }
}

// Learned settings stored at deboarding.
void Cabin::learned_settings_check(storage::CabinStore& store, ojson& out, ojson& checks) const {
  std::vector<std::string> unlearned;
  int learned = 0;
  for (const auto& s : seats_) {
    auto profile = store.profile(s->plan.passenger_id);
    const json l = profile ? json::parse(profile->learned_settings_json, nullptr, false) : json();
    if (l.is_object() && l.contains("air_spring_kpa")) {
      ++learned;
    } else {
      unlearned.push_back(s->plan.seat_id);
    }
  }
  out["profiles_learned"] = learned;
  checks["learned_settings_stored"] = {
      {"passed", unlearned.empty()},
      {"detail", std::to_string(learned) + " of " + std::to_string(seats_.size()) +
                     " passengers' profiles hold learned air-spring settings" +
                     (unlearned.empty() ? "" : "; not: " + join(unlearned))}};
}

void Cabin::drift_check(const History& history, ojson& checks) const {
  std::vector<std::string> unreported;
  for (const std::string& seat : drifting_seats_) {
    if (!has_finding(history, seat)) unreported.push_back(seat);
  }
  checks["drift_reported"] = {
      {"passed", unreported.empty()},
      {"detail", unreported.empty() ? "every drifting cabin sensor is a maintenance finding"
                                    : "no finding for: " + join(unreported)}};
}

}  // namespace cabin_sim::detail
