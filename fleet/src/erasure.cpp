#include "fleet/erasure.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace fleet {

namespace {

constexpr std::string_view kPassengerExists =
    "SELECT 1 FROM passengers WHERE passenger_id = $1 FOR UPDATE";
constexpr std::string_view kRequest = R"sql(
INSERT INTO erasures (passenger_id, requested_ms) VALUES ($1, $2)
ON CONFLICT (passenger_id) DO NOTHING RETURNING 1)sql";
constexpr std::string_view kPending = R"sql(
INSERT INTO erasure_pending (passenger_id, aircraft_id)
SELECT passenger_id, aircraft_id FROM profile_contributions WHERE passenger_id = $1
UNION
SELECT passenger_id, aircraft_id FROM profile_deliveries WHERE passenger_id = $1
ON CONFLICT DO NOTHING)sql";
constexpr std::string_view kRegisterAircraft =
    "INSERT INTO aircraft (aircraft_id, first_seen_ms) VALUES ($1, $2) ON CONFLICT DO NOTHING";
constexpr std::string_view kDelivered = R"sql(
INSERT INTO profile_deliveries (passenger_id, aircraft_id, first_ms) VALUES ($1, $2, $3)
ON CONFLICT DO NOTHING)sql";
constexpr std::string_view kDelete =
    "DELETE FROM profile_contributions WHERE passenger_id = $1 RETURNING 1";
constexpr std::string_view kListPending =
    "SELECT aircraft_id FROM erasure_pending WHERE passenger_id = $1 ORDER BY aircraft_id";
constexpr std::string_view kListDone = R"sql(
SELECT d.aircraft_id FROM erasure_done d
WHERE d.passenger_id = $1 AND NOT EXISTS (
  SELECT 1 FROM erasure_pending p WHERE p.passenger_id = d.passenger_id AND
                                        p.aircraft_id = d.aircraft_id)
ORDER BY d.aircraft_id)sql";
constexpr std::string_view kProfileUses = R"sql(
SELECT passenger_id, max(recorded_ms) FROM profile_contributions
GROUP BY passenger_id ORDER BY passenger_id)sql";
constexpr std::string_view kPendingForAircraft = R"sql(
SELECT passenger_id FROM erasure_pending WHERE aircraft_id = $1 ORDER BY passenger_id LIMIT $2)sql";
// The passengers travel as one JSON array; a passenger erased here before and pending again
// (a new flight, forgotten again) keeps one done row, with the latest time.
constexpr std::string_view kConfirm = R"sql(
WITH moved AS (
  DELETE FROM erasure_pending
  WHERE aircraft_id = $1 AND passenger_id IN (SELECT jsonb_array_elements_text($2::jsonb))
  RETURNING passenger_id, aircraft_id)
INSERT INTO erasure_done (passenger_id, aircraft_id, done_ms)
SELECT passenger_id, aircraft_id, $3 FROM moved
ON CONFLICT (passenger_id, aircraft_id) DO UPDATE SET done_ms = EXCLUDED.done_ms
RETURNING passenger_id)sql";

Error in_context(const Error& e, const std::string& passenger_id) {
  return Error{e.code, "forget " + passenger_id + ": " + e.message};
}

}  // namespace

Result<Erasure> forget_passenger(pg::Connection& db, const std::string& passenger_id,
                                 TimeMs now_ms) {
  auto txn = pg::Transaction::begin(db);
  if (!txn.ok()) return in_context(txn.error(), passenger_id);
  auto known = db.run(kPassengerExists, {passenger_id});
  if (!known.ok()) return in_context(known.error(), passenger_id);
  if (known->rows() == 0) {
    return Error{ErrorCode::kNotFound, "no passenger " + passenger_id + " in the fleet database"};
  }
  Erasure out{.passenger_id = passenger_id};
  auto requested = db.run(kRequest, {passenger_id, pg::param(now_ms)});
  if (!requested.ok()) return in_context(requested.error(), passenger_id);
  out.already_requested = requested->rows() == 0;
  if (auto pending = db.run(kPending, {passenger_id}); !pending.ok()) {
    return in_context(pending.error(), passenger_id);
  }
  auto deleted = db.run(kDelete, {passenger_id});
  if (!deleted.ok()) return in_context(deleted.error(), passenger_id);
  out.contributions_deleted = deleted->rows();
  auto listed = db.run(kListPending, {passenger_id});
  if (!listed.ok()) return in_context(listed.error(), passenger_id);
  for (int r = 0; r < listed->rows(); ++r) out.pending_aircraft.push_back(listed->text(r, 0));
  auto done = db.run(kListDone, {passenger_id});
  if (!done.ok()) return in_context(done.error(), passenger_id);
  for (int r = 0; r < done->rows(); ++r) out.done_aircraft.push_back(done->text(r, 0));
  if (auto s = txn->commit(); !s.ok()) return in_context(s.error(), passenger_id);
  return out;
}

Status record_deliveries(pg::Connection& db, const std::string& aircraft_id,
                         const std::vector<std::string>& passengers, TimeMs now_ms) {
  if (passengers.empty()) return {};
  auto txn = pg::Transaction::begin(db);
  if (!txn.ok()) return txn.error();
  const auto in_context = [&](const Error& e) {
    return Error{e.code, "profiles delivered to " + aircraft_id + ": " + e.message};
  };
  if (auto r = db.run(kRegisterAircraft, {aircraft_id, pg::param(now_ms)}); !r.ok()) {
    return in_context(r.error());
  }
  for (const std::string& p : passengers) {
    if (auto r = db.run(kDelivered, {p, aircraft_id, pg::param(now_ms)}); !r.ok()) {
      return in_context(r.error());
    }
  }
  if (auto s = txn->commit(); !s.ok()) return in_context(s.error());
  return {};
}

Result<std::vector<ProfileUse>> profile_uses(pg::Connection& db) {
  auto rows = db.run(kProfileUses);
  if (!rows.ok()) return Error{rows.code(), "profile uses: " + rows.error().message};
  std::vector<ProfileUse> out;
  for (int r = 0; r < rows->rows(); ++r) {
    out.push_back({.passenger_id = rows->text(r, 0), .last_flight_ms = rows->int64(r, 1)});
  }
  return out;
}

Result<std::vector<std::string>> pending_erasures(pg::Connection& db,
                                                  const std::string& aircraft_id,
                                                  std::size_t limit) {
  auto rows =
      db.run(kPendingForAircraft, {aircraft_id, pg::param(static_cast<std::int64_t>(limit))});
  if (!rows.ok()) {
    return Error{rows.code(), "erasures pending on " + aircraft_id + ": " + rows.error().message};
  }
  std::vector<std::string> out;
  for (int r = 0; r < rows->rows(); ++r) out.push_back(rows->text(r, 0));
  return out;
}

Result<std::vector<std::string>> confirm_erasures(pg::Connection& db,
                                                  const std::string& aircraft_id,
                                                  const std::vector<std::string>& passengers,
                                                  TimeMs now_ms) {
  if (passengers.empty()) return std::vector<std::string>{};
  auto rows = db.run(kConfirm, {aircraft_id, nlohmann::json(passengers).dump(), pg::param(now_ms)});
  if (!rows.ok()) {
    return Error{rows.code(), "erasures done on " + aircraft_id + ": " + rows.error().message};
  }
  std::vector<std::string> out;
  for (int r = 0; r < rows->rows(); ++r) out.push_back(rows->text(r, 0));
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fleet
