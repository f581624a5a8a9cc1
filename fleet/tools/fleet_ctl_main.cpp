// fleet-ctl: the maintenance organisation's questions to the fleet database (docs/fleet.md
// "fleet-ctl"). Read only. Every answer as aligned text, --json or --csv.
//
//   fleet-ctl --db "host=/run/postgresql dbname=fleet" due --older-than 90d
//   fleet-ctl --db ... findings --aircraft C-GSEA --since 2026-03-01 --csv
//   fleet-ctl --db ... history SU-1042 --json
//   fleet-ctl --db ... sync
//   fleet-ctl --db ... drift --limit 20
//   fleet-ctl --db ... forget p-7f3a        # erased on the ground; each aircraft pending or done
//   fleet-ctl --db ... retention --older-than 730d [--dry-run]   # forget profiles unused that long
//
// Exit codes: 0 answered (perhaps with no rows); 1 bad arguments; 2 the database not reachable
// or refusing; 3 an unknown aircraft, unit or passenger; 4 any other failure.
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>

#include "common/version.hpp"
#include "fleet/erasure.hpp"
#include "fleet/fleet_queries.hpp"
#include "fleet/pg.hpp"
#include "storage/time_text.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitUnreachable = 2;
constexpr int kExitNotFound = 3;
constexpr int kExitFailed = 4;

int fail(const fleet::Error& e) {
  std::cerr << "fleet-ctl: " << e.message << "\n";
  switch (e.code) {
    case fleet::ErrorCode::kUnreachable:
    case fleet::ErrorCode::kRefused:
      return kExitUnreachable;
    case fleet::ErrorCode::kNotFound:
      return kExitNotFound;
    case fleet::ErrorCode::kInvalidArgument:
      return kExitUsage;
    default:
      return kExitFailed;
  }
}

// A date option ("2026-03-01", midnight UTC) as ms; exits 1 naming the option when it is not one.
std::optional<std::int64_t> date_option(const std::string& text, const char* option) {
  if (text.empty()) return std::nullopt;
  auto ms = storage::parse_date_utc_ms(text);
  if (!ms.ok()) {
    std::cerr << "fleet-ctl: " << option << " '" << text << "': " << ms.error().message << "\n";
    std::exit(kExitUsage);
  }
  return *ms;
}

std::optional<std::string> optional_option(const std::string& text) {
  return text.empty() ? std::nullopt : std::optional<std::string>(text);
}

// forget's and retention's answer: one row per aircraft that carried the passenger, "pending"
// until its hub has erased the profile and its gate-sync said so, then "done".
fleet::ReportTable erasure_table() {
  return {{{"passenger_id"}, {"contributions_deleted", true}, {"aircraft_id"}, {"erasure"}}};
}

void add_erasure_rows(fleet::ReportTable& t, const fleet::Erasure& erased) {
  const std::string deleted = std::to_string(erased.contributions_deleted);
  const std::string& p = erased.passenger_id;
  for (const auto& a : erased.pending_aircraft) t.rows.push_back({p, deleted, a, "pending"});
  for (const auto& a : erased.done_aircraft) t.rows.push_back({p, deleted, a, "done"});
  if (erased.pending_aircraft.empty() && erased.done_aircraft.empty()) {
    t.rows.push_back({p, deleted, std::nullopt, std::nullopt});
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet-ctl: the fleet database's maintenance queries"};
  common::add_version_flag(app, "fleet-ctl");
  app.require_subcommand(1);
  std::string db;
  bool json = false;
  bool csv = false;
  if (const char* env = std::getenv("FLEET_DB")) db = env;
  app.add_option("--db", db, "libpq connection string (default: $FLEET_DB)");
  auto* json_flag = app.add_flag("--json", json, "print JSON (an array of objects)");
  app.add_flag("--csv", csv, "print CSV")->excludes(json_flag);

  std::string older_than = "90d";
  std::string aircraft;
  std::string seat;
  std::string unit;
  std::string since;
  std::string until;
  int limit = 50;
  auto* due = app.add_subcommand("due", "seat positions whose recalibration is due");
  due->add_option("--older-than", older_than, "last passed recalibration older than (90d)");
  due->add_option("--aircraft", aircraft, "one aircraft only");
  auto* findings = app.add_subcommand("findings", "findings and fault records over a period");
  findings->add_option("--aircraft", aircraft, "of this aircraft");
  findings->add_option("--seat", seat, "at this position (with --aircraft or across aircraft)");
  findings->add_option("--unit", unit, "at the positions this seat unit sat at, while there");
  findings->add_option("--since", since, "from this day (YYYY-MM-DD, UTC)");
  findings->add_option("--until", until, "before this day (YYYY-MM-DD, UTC)");
  auto* history = app.add_subcommand("history", "a seat unit's whole history across aircraft");
  history->add_option("UNIT", unit, "the unit's serial number")->required();
  auto* sync = app.add_subcommand("sync", "each aircraft's last sync and what is pending");
  sync->add_option("AIRCRAFT", aircraft, "one aircraft only");
  std::string passenger;
  auto* forget = app.add_subcommand(
      "forget", "erase a passenger's profile on the ground; lists each aircraft, pending or done");
  forget->add_option("PASSENGER", passenger, "the pseudonymous passenger id")->required();
  std::string unused_for;
  bool dry_run = false;
  auto* retention = app.add_subcommand(
      "retention", "forget every passenger whose latest flight is older than the period");
  retention->add_option("--older-than", unused_for, "e.g. 730d (two years)")->required();
  retention->add_flag("--dry-run", dry_run, "list them, forget nothing");
  auto* drift = app.add_subcommand("drift", "the fleet's sensor-drift findings, ranked");
  drift->add_option("--limit", limit, "positions at most")->check(CLI::Range(1, 100000));
  CLI11_PARSE(app, argc, argv);

  if (db.empty()) {
    std::cerr << "fleet-ctl: --db or $FLEET_DB is needed\n";
    return kExitUsage;
  }
  auto connection = fleet::pg::Connection::connect(db);
  if (!connection.ok()) return fail(connection.error());
  fleet::FleetQueries queries(*connection);

  fleet::Result<fleet::ReportTable> answer = fleet::Error{fleet::ErrorCode::kInternal, "none"};
  if (due->parsed()) {
    auto age = storage::parse_age_ms(older_than);
    if (!age.ok()) {
      std::cerr << "fleet-ctl: --older-than '" << older_than << "': " << age.error().message
                << "\n";
      return kExitUsage;
    }
    answer = queries.due(storage::system_now_ms(), *age, optional_option(aircraft));
  } else if (findings->parsed()) {
    answer = queries.events({.aircraft_id = optional_option(aircraft),
                             .seat_id = optional_option(seat),
                             .unit_serial = optional_option(unit),
                             .since_ms = date_option(since, "--since"),
                             .until_ms = date_option(until, "--until")});
  } else if (history->parsed()) {
    answer = queries.unit_history(unit);
  } else if (sync->parsed()) {
    answer = queries.sync_status(optional_option(aircraft));
  } else if (drift->parsed()) {
    answer = queries.drift_ranking(limit);
  } else if (forget->parsed()) {
    auto erased = fleet::forget_passenger(*connection, passenger, storage::system_now_ms());
    if (!erased.ok()) return fail(erased.error());
    fleet::ReportTable t = erasure_table();
    add_erasure_rows(t, *erased);
    answer = std::move(t);
  } else if (retention->parsed()) {
    auto period = storage::parse_age_ms(unused_for);
    auto rule = period.ok() ? fleet::RetentionRule::make(*period)
                            : fleet::Result<fleet::RetentionRule>(fleet::Error{
                                  fleet::ErrorCode::kInvalidArgument, period.error().message});
    if (!rule.ok()) {
      std::cerr << "fleet-ctl: --older-than '" << unused_for << "': " << rule.error().message
                << "\n";
      return kExitUsage;
    }
    auto uses = fleet::profile_uses(*connection);
    if (!uses.ok()) return fail(uses.error());
    fleet::ReportTable t = erasure_table();
    for (const std::string& p : rule->expired_passengers(*uses, storage::system_now_ms())) {
      if (dry_run) {
        t.rows.push_back({p, std::nullopt, std::nullopt, std::string("expired")});
        continue;
      }
      auto erased = fleet::forget_passenger(*connection, p, storage::system_now_ms());
      if (!erased.ok()) return fail(erased.error());
      add_erasure_rows(t, *erased);
    }
    answer = std::move(t);
  }
  if (!answer.ok()) return fail(answer.error());
  std::cout << (json  ? fleet::to_json(*answer)
                : csv ? fleet::to_csv(*answer)
                      : fleet::to_text(*answer));
  return kExitOk;
}
