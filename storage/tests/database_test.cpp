// The SQLite wrapper: the pragmas an opened connection runs with, typed binds and columns, the
// statement cache, transactions and savepoints, and errors that name the SQL and the file -
// including files that are not databases or are damaged inside.
#include "storage/database.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <random>

#include "storage/cabin_store.hpp"
#include "storage_test_support.hpp"

using storage::Database;
using storage::ErrorCode;
using storage::Statement;
using storage::Transaction;
using storage_test::TempDb;

namespace {

std::string pragma(Database& db, const char* sql) {
  auto stmt = db.prepare(sql);
  if (!stmt.ok()) return stmt.to_string();
  auto row = stmt->step();
  return row.ok() && *row ? stmt->column_text(0) : row.to_string();
}

std::int64_t count(Database& db, std::string_view sql) {
  auto stmt = db.cached(sql);
  if (!stmt.ok()) return -1;
  auto row = (*stmt)->step();
  return row.ok() && *row ? (*stmt)->column_int64(0) : -1;
}

void write_garbage(const std::string& path, std::size_t offset, std::size_t bytes) {
  std::mt19937 random(12345);  // fixed seed: the same garbage every run
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  if (!file) file.open(path, std::ios::out | std::ios::binary);
  file.seekp(static_cast<std::streamoff>(offset));
  for (std::size_t i = 0; i < bytes; ++i) file.put(static_cast<char>(random() & 0xff));
}

}  // namespace

TEST(Database, OpensInWalModeWithForeignKeysFullSyncAndTheBusyTimeout) {
  TempDb file;
  auto db = Database::open(file.path(), {.busy_timeout_ms = 1234});
  ASSERT_OK(db);
  EXPECT_EQ(pragma(*db, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(pragma(*db, "PRAGMA foreign_keys"), "1");
  EXPECT_EQ(pragma(*db, "PRAGMA synchronous"), "2");  // FULL: a commit outlives a power cut
  EXPECT_EQ(pragma(*db, "PRAGMA busy_timeout"), "1234");
}

TEST(Database, ProcessCrashDurabilityIsNormalSync) {
  TempDb file;
  auto db = Database::open(file.path(), {.durability = storage::Durability::kProcessCrash});
  ASSERT_OK(db);
  EXPECT_EQ(pragma(*db, "PRAGMA synchronous"), "1");  // NORMAL
}

TEST(Database, DefaultsToATwoSecondBusyTimeout) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  EXPECT_EQ(pragma(*db, "PRAGMA busy_timeout"), "2000");
}

TEST(Database, BindsEachTypeByIndexAndReadsItBack) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  ASSERT_OK(
      db->exec_script("CREATE TABLE t (i INTEGER, r REAL, s TEXT, b INTEGER, n TEXT)", "create t"));
  {
    auto insert = db->cached("INSERT INTO t VALUES (?1, ?2, ?3, ?4, ?5)");
    ASSERT_OK(insert);
    const std::optional<std::string> none;
    (*insert)->bind(1, std::int64_t{1} << 40).bind(2, 0.25).bind(3, "it's 12C").bind(4, true);
    (*insert)->bind(5, none);
    ASSERT_OK((*insert)->run());
  }
  auto select = db->cached("SELECT i, r, s, b, n FROM t");
  ASSERT_OK(select);
  auto row = (*select)->step();
  ASSERT_OK(row);
  ASSERT_TRUE(*row);
  const Statement& r = **select;
  EXPECT_EQ(r.column_int64(0), std::int64_t{1} << 40);
  EXPECT_DOUBLE_EQ(r.column_double(1), 0.25);
  EXPECT_EQ(r.column_text(2), "it's 12C");  // a quote in a bound value is just a character
  EXPECT_TRUE(r.column_bool(3));
  EXPECT_TRUE(r.column_is_null(4));
  EXPECT_EQ(r.column_optional_text(4), std::nullopt);
}

TEST(Database, PreparesEachSqlTextOnceAndResetsItWhenTheLeaseEnds) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  const Statement* first = nullptr;
  {
    auto stmt = db->cached("SELECT 1 UNION ALL SELECT 2");
    ASSERT_OK(stmt);
    first = &**stmt;
    auto row = (*stmt)->step();  // left in the middle of its rows
    ASSERT_OK(row);
  }
  auto again = db->cached("SELECT 1 UNION ALL SELECT 2");
  ASSERT_OK(again);
  EXPECT_EQ(&**again, first);
  auto row = (*again)->step();
  ASSERT_OK(row);
  EXPECT_EQ((*again)->column_int64(0), 1);  // starts from the first row again
}

TEST(Database, ASyntaxErrorNamesTheSqlAndTheFile) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  auto stmt = db->prepare("SELEKT 1");
  ASSERT_FALSE(stmt.ok());
  EXPECT_NE(stmt.error().message.find("SELEKT"), std::string::npos) << stmt.error().message;
  EXPECT_NE(stmt.error().message.find(file.path()), std::string::npos);
  EXPECT_NE(stmt.error().message.find("syntax error"), std::string::npos);
}

TEST(Database, ABindToAMissingParameterIsReportedByTheNextStep) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  auto stmt = db->prepare("SELECT ?1");
  ASSERT_OK(stmt);
  stmt->bind(5, 42);
  auto row = stmt->step();
  ASSERT_FALSE(row.ok());
  EXPECT_EQ(row.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(row.error().message.find("bind ?5"), std::string::npos) << row.error().message;
}

TEST(Database, ASecondRowWithTheSameKeyIsADuplicateAndOtherConstraintsAreConstraint) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  ASSERT_OK(db->exec_script("CREATE TABLE t (k TEXT PRIMARY KEY, n INTEGER NOT NULL)", "create"));
  ASSERT_OK(db->exec_script("INSERT INTO t VALUES ('12C', 1)", "insert"));
  const storage::Status again = db->exec_script("INSERT INTO t VALUES ('12C', 2)", "insert");
  EXPECT_EQ(again.code(), ErrorCode::kDuplicate) << again.to_string();
  const storage::Status null = db->exec_script("INSERT INTO t VALUES ('14A', NULL)", "insert");
  EXPECT_EQ(null.code(), ErrorCode::kConstraint) << null.to_string();
}

TEST(Database, ATransactionThatIsNotCommittedIsRolledBack) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  ASSERT_OK(db->exec_script("CREATE TABLE t (x INTEGER)", "create t"));
  {
    auto txn = Transaction::begin(*db);
    ASSERT_OK(txn);
    ASSERT_OK(db->exec_script("INSERT INTO t VALUES (1)", "insert"));
  }
  EXPECT_EQ(count(*db, "SELECT count(*) FROM t"), 0);
  EXPECT_FALSE(db->in_transaction());
}

TEST(Database, ANestedTransactionIsASavepointThatRollsBackOnlyItsOwnChanges) {
  TempDb file;
  auto db = Database::open(file.path());
  ASSERT_OK(db);
  ASSERT_OK(db->exec_script("CREATE TABLE t (x INTEGER)", "create t"));
  auto outer = Transaction::begin(*db);
  ASSERT_OK(outer);
  ASSERT_OK(db->exec_script("INSERT INTO t VALUES (1)", "insert"));
  {
    auto inner = Transaction::begin(*db);
    ASSERT_OK(inner);
    ASSERT_OK(db->exec_script("INSERT INTO t VALUES (2)", "insert"));
  }  // inner rolled back
  {
    auto inner = Transaction::begin(*db);
    ASSERT_OK(inner);
    ASSERT_OK(db->exec_script("INSERT INTO t VALUES (3)", "insert"));
    ASSERT_OK(inner->commit());
  }
  ASSERT_OK(outer->commit());
  EXPECT_EQ(count(*db, "SELECT group_concat(x) = '1,3' FROM t"), 1);
}

TEST(Database, AFileOfGarbageIsReportedCorruptWithItsPathNotACrash) {
  TempDb file;
  write_garbage(file.path(), 0, 8192);
  auto db = Database::open(file.path());
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.code(), ErrorCode::kCorrupt) << db.to_string();
  EXPECT_NE(db.error().message.find(file.path()), std::string::npos) << db.error().message;

  auto store = storage::CabinStore::open(file.path());
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.code(), ErrorCode::kCorrupt) << store.to_string();
}

TEST(Database, QuickCheckFindsDamageInsideADatabaseAndQueriesReportItToo) {
  TempDb file;
  {
    auto store = storage::CabinStore::open(file.path(), storage_test::hub_options());
    ASSERT_OK(store);
    ASSERT_OK(store->upsert_seat("12C", "thesis", storage_test::kNowMs));
    for (int i = 0; i < 300; ++i) {  // enough rows for several pages of audit_log
      ASSERT_OK(store->append_audit({.time_ms = storage_test::kNowMs + i,
                                     .actor = "hub",
                                     .kind = "phase",
                                     .seat_id = "12C",
                                     .detail = std::string(200, 'x')}));
    }
  }  // closing the last connection checkpoints the WAL into the file
  struct stat info {};
  ASSERT_EQ(::stat(file.path().c_str(), &info), 0);
  constexpr std::size_t kPage = 4096;
  const auto size = static_cast<std::size_t>(info.st_size);
  ASSERT_GT(size, 10 * kPage);
  write_garbage(file.path(), kPage, size - kPage);  // every page but the header page

  auto checked = Database::open(file.path(), {.quick_check = true});
  ASSERT_FALSE(checked.ok());
  EXPECT_EQ(checked.code(), ErrorCode::kCorrupt) << checked.to_string();
  EXPECT_NE(checked.error().message.find(file.path()), std::string::npos);

  auto store = storage::CabinStore::open(file.path());
  if (store.ok()) {
    auto entries = store->audit({});
    ASSERT_FALSE(entries.ok());
    EXPECT_EQ(entries.code(), ErrorCode::kCorrupt) << entries.to_string();
  } else {
    EXPECT_EQ(store.code(), ErrorCode::kCorrupt) << store.to_string();
  }
}

TEST(Database, AMissingDirectoryIsAnIoErrorNamingThePath) {
  auto db = Database::open("/tmp/storage-test-no-such-dir/x/hub.db");
  ASSERT_FALSE(db.ok());
  EXPECT_EQ(db.code(), ErrorCode::kIo) << db.to_string();
  EXPECT_NE(db.error().message.find("/tmp/storage-test-no-such-dir/x/hub.db"), std::string::npos);
}

TEST(Result, ValueOnAnErrorThrowsInsteadOfReadingGarbage) {
  storage::Result<int> r(ErrorCode::kNotFound, "seat 12C: not found");
  EXPECT_THROW((void)r.value(), storage::BadResultAccess);
  EXPECT_EQ(r.to_string(), "not_found: seat 12C: not found");
  storage::Result<int> v(7);
  EXPECT_THROW((void)v.error(), storage::BadResultAccess);
  EXPECT_EQ(storage::Status().to_string(), "OK");
}
