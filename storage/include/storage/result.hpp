// Errors as values for the storage layer: an ErrorCode, a message that says what failed and where
// (SQLite's message, the operation, the database file), and Status / Result<T> to carry them.
//
// Why not exceptions: the hub must keep serving its cabin when the database is busy, full or
// damaged, and a caller has to decide per call whether to retry (kBusy), report (kConflict) or
// give up (kCorrupt). Why not std::expected: the project is C++20 and GCC 12 ships it only in
// C++23 mode. Status and Result<T> follow absl::Status / absl::StatusOr: [[nodiscard]], cheap to
// move, and value() on an error is a programming error that throws BadResultAccess (the same
// contract as std::expected's bad_expected_access), never undefined behaviour.
//
//   storage::Result<storage::Seat> seat = store.seat("12C");
//   if (!seat.ok()) {
//     if (seat.code() == storage::ErrorCode::kBusy) retry_later();
//     log(seat.error().message);  // "seat 12C: not found in /var/lib/cabin/hub.db"
//   }
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace storage {

enum class ErrorCode : std::uint8_t {
  kBusy,             // another connection holds the write lock longer than busy_timeout: retry
  kLocked,           // a conflict inside this connection (SQLITE_LOCKED): a statement is in use
  kCorrupt,          // the file is not a database, or quick_check found damage
  kConstraint,       // CHECK, NOT NULL, FOREIGN KEY or an append-only trigger rejected the row
  kNotFound,         // no such seat, profile, calibration set or record
  kInvalidArgument,  // the caller's value is malformed (seat id "12Z", date "2026-13-01", ...)
  kDuplicate,        // a UNIQUE / PRIMARY KEY value already exists where a new one was required
  kConflict,         // the same exactly-once id arrived again with different content
  kIo,               // the disk said no (SQLITE_IOERR, SQLITE_CANTOPEN, SQLITE_FULL, read-only)
  kSchemaTooNew,     // the file's user_version is newer than this build's migrations
  kSchemaTooOld,     // a read-only connection found a schema it would have to migrate
  kInternal,         // misuse of the SQLite API or anything else: a bug here
};

std::string_view to_string(ErrorCode code);  // "busy", "corrupt", ...

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message{};
};

// Thrown by value() / error() used the wrong way round: a bug in the caller, never a database
// condition.
class BadResultAccess : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

class [[nodiscard]] Status {
 public:
  Status() = default;                                               // OK
  Status(Error error) : error_(std::move(error)), failed_(true) {}  // NOLINT: implicit by design
  Status(ErrorCode code, std::string message) : Status(Error{code, std::move(message)}) {}

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  ErrorCode code() const { return error().code; }
  const Error& error() const {
    if (!failed_) throw BadResultAccess("storage::Status::error() on an OK status");
    return error_;
  }
  // "OK" or "<code>: <message>", for logs and test failure output.
  std::string to_string() const;

 private:
  Error error_;
  bool failed_ = false;
};

inline Status ok_status() { return {}; }

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}      // NOLINT: implicit
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT: implicit
  Result(ErrorCode code, std::string message) : Result(Error{code, std::move(message)}) {}
  // An error Status becomes an error Result (for `return status;` after a failed step).
  Result(const Status& status) : Result(status.error()) {}  // NOLINT: implicit

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    check();
    return std::get<0>(v_);
  }
  const T& value() const& {
    check();
    return std::get<0>(v_);
  }
  T&& value() && {
    check();
    return std::get<0>(std::move(v_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const {
    if (ok()) throw BadResultAccess("storage::Result::error() on a value");
    return std::get<1>(v_);
  }
  ErrorCode code() const { return error().code; }
  Status status() const { return ok() ? Status() : Status(error()); }
  std::string to_string() const { return status().to_string(); }

 private:
  void check() const {
    if (!ok()) {
      const Error& e = std::get<1>(v_);
      throw BadResultAccess("storage::Result::value() on an error: " +
                            std::string(storage::to_string(e.code)) + ": " + e.message);
    }
  }
  std::variant<T, Error> v_;
};

}  // namespace storage
