// The fleet database's schema as an ordered list of migrations, as storage/ does for the cabin:
// migration N turns version N-1 into N, and the table fleet_schema lists the versions applied.
// Each migration runs in its own transaction (PostgreSQL's DDL is transactional) under an
// advisory lock, re-reading the version once it holds the lock, so two servers starting on the
// same empty database migrate it once and a failed step leaves the version before it.
//
//   auto db = fleet::pg::Connection::connect(conninfo);
//   fleet::Status s = fleet::migrate(*db);  // empty -> latest, older -> latest
//   // kSchemaTooNew: a newer build migrated it; this one leaves it untouched.
//
// Rules: append, never edit a shipped migration (databases in service were made by it).
#pragma once

#include <span>
#include <string_view>

#include "fleet/pg.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct Migration {
  int version = 0;
  std::string_view description{};
  std::string_view sql{};  // statements without parameters, run as one script
};

std::span<const Migration> migrations();
int latest_schema_version();

// Brings the database to target_version (default: the latest).
Status migrate(pg::Connection& db, int target_version = -1);

// The version the database is at (0: never migrated).
Result<int> schema_version(pg::Connection& db);

}  // namespace fleet
