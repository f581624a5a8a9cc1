// The hub writes while cabin-ctl reads from another connection or another process: WAL lets the
// reader see every committed row and never an uncommitted one, without waiting. A writer that
// finds the write lock held longer than its busy timeout gets kBusy, retries, and loses nothing.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "storage/cabin_store.hpp"
#include "storage_test_support.hpp"

extern char** environ;

using storage::CabinStore;
using storage::ErrorCode;
using storage::MaintenanceKind;
using storage::Transaction;
using storage_test::kNowMs;
using storage_test::record;
using storage_test::TempDb;

namespace {

constexpr int kRecordsWritten = 200;

storage::StoreOptions reader_options() {
  storage::StoreOptions options;
  options.database.read_only = true;
  return options;
}

std::string record_id(int i) { return "12C-b1-" + std::to_string(i); }

// The reader probe as a child process, its output in a log next to the test's database; waits
// are bounded and the child is killed if it outlives them. (tests/support's ChildProcess keeps
// its log under a name of its own; this one is removed with the test.)
class ProbeProcess {
 public:
  ProbeProcess(std::vector<std::string> argv, std::string log_path)
      : argv_(std::move(argv)), log_path_(std::move(log_path)) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
    std::vector<char*> args;
    for (auto& arg : argv_) args.push_back(arg.data());
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &actions, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~ProbeProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    ::unlink(log_path_.c_str());
  }
  ProbeProcess(const ProbeProcess&) = delete;
  ProbeProcess& operator=(const ProbeProcess&) = delete;

  bool started() const { return pid_ > 0 || exited_; }
  std::string output() const {
    std::ifstream in(log_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  bool running() {
    if (pid_ <= 0) return false;
    if (::waitpid(pid_, &status_, WNOHANG) == pid_) {
      pid_ = -1;
      exited_ = true;
    }
    return pid_ > 0;
  }
  // The wait status once the child has exited within `limit`; killed (SIGKILL) otherwise.
  int wait(std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (running() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (running()) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status_, 0);
      pid_ = -1;
    }
    return status_;
  }

 private:
  std::vector<std::string> argv_;
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = 0;
};

std::size_t history_size(CabinStore& store) {
  auto history = store.history({.seat_id = "12C"});
  return history.ok() ? history->size() : static_cast<std::size_t>(-1);
}

}  // namespace

TEST(Concurrency, AReaderSeesCommittedRowsAndNotAnOpenWriteTransactionWithoutWaiting) {
  TempDb file;
  auto hub = CabinStore::open(file.path(), storage_test::hub_options());
  ASSERT_OK(hub);
  ASSERT_OK(hub->upsert_seat("12C", "thesis", kNowMs));
  ASSERT_OK(
      hub->record_maintenance(record(record_id(0), "12C", MaintenanceKind::kZeroCheck, kNowMs)));
  auto reader = CabinStore::open(file.path(), reader_options());
  ASSERT_OK(reader);

  auto txn = hub->begin();
  ASSERT_OK(txn);
  ASSERT_OK(
      hub->record_maintenance(record(record_id(1), "12C", MaintenanceKind::kZeroCheck, kNowMs)));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(history_size(*reader), 1u);  // the open transaction is invisible ...
  EXPECT_LT(std::chrono::steady_clock::now() - start,
            std::chrono::milliseconds(500));  // ... and no wait
  ASSERT_OK(txn->commit());
  EXPECT_EQ(history_size(*reader), 2u);
}

TEST(Concurrency, AReaderThreadWithItsOwnConnectionReadsWhileTheHubWrites) {
  TempDb file;
  auto hub = CabinStore::open(file.path(), storage_test::hub_options());
  ASSERT_OK(hub);
  ASSERT_OK(hub->upsert_seat("12C", "thesis", kNowMs));

  std::atomic<bool> started{false};
  std::atomic<int> failures{0};
  std::atomic<int> went_backwards{0};
  std::atomic<std::size_t> last_seen{0};
  std::thread reader_thread([&] {
    auto reader = CabinStore::open(file.path(), reader_options());
    if (!reader.ok()) {
      ++failures;
      started = true;
      return;
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::size_t last = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      auto history = reader->history({.seat_id = "12C"});
      started = true;
      if (!history.ok()) {
        ++failures;
        break;
      }
      if (history->size() < last) ++went_backwards;
      last = history->size();
      last_seen = last;
      if (last == static_cast<std::size_t>(kRecordsWritten)) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  for (int spin = 0; !started && spin < 5000; ++spin) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (int i = 0; i < kRecordsWritten; ++i) {
    ASSERT_OK(hub->record_maintenance(
        record(record_id(i), "12C", MaintenanceKind::kZeroCheck, kNowMs + i)));
  }
  reader_thread.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(went_backwards.load(), 0);
  EXPECT_EQ(last_seen.load(), static_cast<std::size_t>(kRecordsWritten));
}

TEST(Concurrency, ASecondProcessReadsTheHistoryWhileTheHubWritesIt) {
  TempDb file;
  auto hub = CabinStore::open(file.path(), storage_test::hub_options());
  ASSERT_OK(hub);
  ASSERT_OK(hub->upsert_seat("12C", "thesis", kNowMs));

  ProbeProcess reader(
      {STORAGE_READER_PROBE, file.path(), "12C", std::to_string(kRecordsWritten), "20000"},
      file.path() + ".probe.log");
  ASSERT_TRUE(reader.started());
  const auto ready_by = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (reader.output().find("ready") == std::string::npos &&
         std::chrono::steady_clock::now() < ready_by && reader.running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_NE(reader.output().find("ready count=0"), std::string::npos) << reader.output();

  for (int i = 0; i < kRecordsWritten; ++i) {
    ASSERT_OK(hub->record_maintenance(
        record(record_id(i), "12C", MaintenanceKind::kZeroCheck, kNowMs + i)));
    if (i % 10 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const int status = reader.wait(std::chrono::seconds(20));
  ASSERT_TRUE(WIFEXITED(status)) << reader.output();
  EXPECT_EQ(WEXITSTATUS(status), 0) << reader.output();
  EXPECT_NE(reader.output().find("done reads="), std::string::npos) << reader.output();
}

TEST(Concurrency, AWriterBlockedPastItsBusyTimeoutGetsBusyThenRetriesWithNothingLost) {
  TempDb file;
  auto hub = CabinStore::open(file.path(), storage_test::hub_options());
  ASSERT_OK(hub);
  storage::StoreOptions impatient = storage_test::hub_options();
  impatient.database.busy_timeout_ms = 100;
  auto other = CabinStore::open(file.path(), impatient);
  ASSERT_OK(other);

  {
    // Another connection holds the write lock for longer than 100 ms.
    auto txn = hub->begin();
    ASSERT_OK(txn);
    ASSERT_OK(hub->upsert_seat("12C", "thesis", kNowMs));

    const auto start = std::chrono::steady_clock::now();
    const storage::Status blocked = other->upsert_seat("14A", "thesis", kNowMs);
    const auto waited = std::chrono::steady_clock::now() - start;
    ASSERT_FALSE(blocked.ok());
    EXPECT_EQ(blocked.code(), ErrorCode::kBusy) << blocked.to_string();
    EXPECT_NE(blocked.error().message.find("upsert seat 14A"), std::string::npos)
        << blocked.error().message;
    EXPECT_NE(blocked.error().message.find(file.path()), std::string::npos);
    EXPECT_GE(waited, std::chrono::milliseconds(90));
    EXPECT_LT(waited, std::chrono::milliseconds(1500));

    auto also_blocked =
        other->record_maintenance(record("14A-1", "14A", MaintenanceKind::kZeroCheck, kNowMs));
    EXPECT_EQ(also_blocked.code(), ErrorCode::kBusy) << also_blocked.to_string();
    // Reading is not blocked.
    ASSERT_OK(other->seats());
    ASSERT_OK(txn->commit());
  }
  // The caller retries once the lock is free.
  ASSERT_OK(other->upsert_seat("14A", "thesis", kNowMs));
  EXPECT_EQ(*other->record_maintenance(record("14A-1", "14A", MaintenanceKind::kZeroCheck, kNowMs)),
            storage::InsertOutcome::kInserted);
  auto seats = hub->seats();
  ASSERT_OK(seats);
  EXPECT_EQ(seats->size(), 2u);
  ASSERT_OK(hub->maintenance_record("14A-1"));
}
