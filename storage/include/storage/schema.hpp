// The hub database's schema as an ordered list of migrations. Migration N turns a schema of
// version N-1 into version N; PRAGMA user_version holds the version a file is at. Each migration
// runs in its own BEGIN IMMEDIATE transaction that also sets user_version, so a crash or a power
// cut leaves the file at N-1 or at N, never between. docs/storage.md shows every version.
//
//   auto db = storage::Database::open(path);
//   storage::Status s = storage::migrate(*db);  // empty -> latest, or older -> latest
//   // kSchemaTooNew: the file was written by a newer hub; this build leaves it untouched.
//
// Rules for a new migration: append, never edit a shipped one (files in the field were made by
// it); keep old columns readable; bump nothing else (kLatestSchemaVersion follows the list).
#pragma once

#include <span>
#include <string_view>

#include "storage/database.hpp"
#include "storage/result.hpp"

namespace storage {

struct Migration {
  int version = 0;                 // user_version after this step
  std::string_view description{};  // one line, for logs and docs
  std::string_view sql{};          // statements without parameters, run as one script
};

std::span<const Migration> migrations();
int latest_schema_version();

// Brings the database to `target_version` (default: the latest). A database already at or
// past the target is left alone, except that one newer than the latest known gives kSchemaTooNew
// with both numbers. Safe if two processes migrate the same file at once: each step re-reads
// user_version under the write lock.
Status migrate(Database& db, int target_version = -1);

// For a read-only connection: kSchemaTooNew / kSchemaTooOld unless the file is at the latest.
Status check_schema_version(Database& db);

}  // namespace storage
