// Errors as values for the fleet side: an ErrorCode, a message that says what failed and where
// (the server's own words, the operation, the item), and Status / Result<T> to carry them. The
// same shape and contract as storage/result.hpp (absl::Status / StatusOr: [[nodiscard]],
// value() on an error throws BadResultAccess), with the codes a PostgreSQL server can give.
//
//   fleet::Result<fleet::IngestReport> report = store->ingest(batch);
//   if (!report.ok()) {
//     if (report.code() == fleet::ErrorCode::kUnreachable) retry_later();
//     log(report.error().message);
//   }
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace fleet {

enum class ErrorCode : std::uint8_t {
  kUnreachable,      // no server answered at the address, or the connection was lost
  kRefused,          // the server answered and refused: authentication, no such database
  kRetry,            // serialization failure or deadlock that outlasted the bounded retries
  kConstraint,       // CHECK, NOT NULL, FOREIGN KEY, UNIQUE rejected a row: a bug or bad data
  kNotFound,         // no such aircraft, passenger, item
  kInvalidArgument,  // the caller's value is malformed (seat id "12Z", batch seq 0, ...)
  kSchemaTooNew,     // the database's schema version is newer than this build's migrations
  kInternal,         // SQL errors and API misuse: a bug here
};

std::string_view to_string(ErrorCode code);  // "unreachable", "refused", ...

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message{};
};

// Thrown by value() / error() used the wrong way round: a bug in the caller.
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
    if (!failed_) throw BadResultAccess("fleet::Status::error() on an OK status");
    return error_;
  }
  // "OK" or "<code>: <message>", for logs and test failure output.
  std::string to_string() const;

 private:
  Error error_;
  bool failed_ = false;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}      // NOLINT: implicit
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT: implicit
  Result(ErrorCode code, std::string message) : Result(Error{code, std::move(message)}) {}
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
    if (ok()) throw BadResultAccess("fleet::Result::error() on a value");
    return std::get<1>(v_);
  }
  ErrorCode code() const { return error().code; }
  Status status() const { return ok() ? Status() : Status(error()); }
  std::string to_string() const { return status().to_string(); }

 private:
  void check() const {
    if (!ok()) {
      const Error& e = std::get<1>(v_);
      throw BadResultAccess("fleet::Result::value() on an error: " +
                            std::string(fleet::to_string(e.code)) + ": " + e.message);
    }
  }
  std::variant<T, Error> v_;
};

}  // namespace fleet
