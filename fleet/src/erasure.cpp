#include "fleet/erasure.hpp"

namespace fleet {

namespace {

constexpr std::string_view kPassengerExists =
    "SELECT 1 FROM passengers WHERE passenger_id = $1 FOR UPDATE";
constexpr std::string_view kRequest = R"sql(
INSERT INTO erasures (passenger_id, requested_ms) VALUES ($1, $2)
ON CONFLICT (passenger_id) DO NOTHING RETURNING 1)sql";
constexpr std::string_view kPending = R"sql(
INSERT INTO erasure_pending (passenger_id, aircraft_id)
SELECT DISTINCT passenger_id, aircraft_id FROM profile_contributions WHERE passenger_id = $1
ON CONFLICT DO NOTHING)sql";
constexpr std::string_view kDelete =
    "DELETE FROM profile_contributions WHERE passenger_id = $1 RETURNING 1";
constexpr std::string_view kListPending =
    "SELECT aircraft_id FROM erasure_pending WHERE passenger_id = $1 ORDER BY aircraft_id";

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
  if (auto s = txn->commit(); !s.ok()) return in_context(s.error(), passenger_id);
  return out;
}

}  // namespace fleet
