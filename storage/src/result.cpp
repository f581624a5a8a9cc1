#include "storage/result.hpp"

namespace storage {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBusy:
      return "busy";
    case ErrorCode::kLocked:
      return "locked";
    case ErrorCode::kCorrupt:
      return "corrupt";
    case ErrorCode::kConstraint:
      return "constraint";
    case ErrorCode::kNotFound:
      return "not_found";
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kDuplicate:
      return "duplicate";
    case ErrorCode::kConflict:
      return "conflict";
    case ErrorCode::kIo:
      return "io";
    case ErrorCode::kSchemaTooNew:
      return "schema_too_new";
    case ErrorCode::kSchemaTooOld:
      return "schema_too_old";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "unknown";
}

std::string Status::to_string() const {
  if (ok()) return "OK";
  return std::string(storage::to_string(error_.code)) + ": " + error_.message;
}

}  // namespace storage
