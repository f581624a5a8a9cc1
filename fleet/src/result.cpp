#include "fleet/result.hpp"

namespace fleet {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kUnreachable:
      return "unreachable";
    case ErrorCode::kRefused:
      return "refused";
    case ErrorCode::kRetry:
      return "retry";
    case ErrorCode::kConstraint:
      return "constraint";
    case ErrorCode::kNotFound:
      return "not_found";
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kSchemaTooNew:
      return "schema_too_new";
    case ErrorCode::kInternal:
      return "internal";
  }
  return "unknown";
}

std::string Status::to_string() const {
  if (ok()) return "OK";
  return std::string(fleet::to_string(error_.code)) + ": " + error_.message;
}

}  // namespace fleet
