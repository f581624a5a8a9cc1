// Shared pieces of the storage tests: a database file of its own under /tmp for each test
// (removed with its -wal and -shm afterwards), a fixed hub clock, and record builders.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "storage/cabin_store.hpp"
#include "storage/time_text.hpp"
#include "test_support/child_process.hpp"

// Fails the test with the error's code and message unless `expr` (a Status or Result) is OK.
#define ASSERT_OK(expr)                                       \
  do {                                                        \
    const auto& storage_ok_ = (expr);                         \
    ASSERT_TRUE(storage_ok_.ok()) << storage_ok_.to_string(); \
  } while (0)

namespace storage_test {

class TempDb {
 public:
  TempDb() : path_(test_support::unique_tmp_path("storage-test") + ".db") { remove(); }
  ~TempDb() { remove(); }
  TempDb(const TempDb&) = delete;
  TempDb& operator=(const TempDb&) = delete;
  const std::string& path() const { return path_; }

 private:
  void remove() const {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
      ::unlink((path_ + suffix).c_str());
    }
  }
  std::string path_;
};

// 2026-03-01T00:00:00Z, the "now" of most tests.
inline constexpr std::int64_t kNowMs = 1772323200000;

inline storage::StoreOptions hub_options(std::int64_t now_ms = kNowMs) {
  storage::StoreOptions options;
  options.now_ms = [now_ms] { return now_ms; };
  return options;
}

inline storage::StoredRecord record(const std::string& id, const std::string& seat,
                                    storage::MaintenanceKind kind, std::int64_t finished_ms,
                                    bool passed = true) {
  storage::StoredRecord r;
  r.record_id = id;
  r.seat_id = seat;
  r.kind = kind;
  r.started_ms = finished_ms - 90'000;
  r.finished_ms = finished_ms;
  r.passed = passed;
  r.summary = passed ? "all 72 sensors within limits" : "sensor 29 out of limits";
  r.details_json = R"({"sensors":[{"id":29,"gain":1.04}]})";
  r.duration_ms = 90'000;
  return r;
}

}  // namespace storage_test
