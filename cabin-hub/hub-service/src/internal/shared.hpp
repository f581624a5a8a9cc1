// What the hub service's source files share: the hub's own actor name, a failed Reply, which
// database errors are worth a retry, and the check every message from a seat passes before it
// is used. Private to cabin_hub_service.
//
//   if (std::string why = detail::why_unusable(status, "SeatStatus"); !why.empty()) ...
//   return detail::failure(RequestError::kRefused, "no depressurization is latched");
#pragma once

#include <string>
#include <string_view>

#include "hub_service/hub_service.hpp"
#include "proto/validate.hpp"
#include "storage/cabin_store.hpp"

namespace cabin_hub::detail {

// The audit trail's actor for what the hub does by itself (restart, emergency lockout, findings).
inline constexpr std::string_view kHubActor = "hub";

Reply failure(RequestError error, std::string message);

// The storage's trouble, not the write's: busy, locked, an I/O error (disk full, read-only),
// damage found at run time, a bug. The write stays queued and is retried; a seat is never told
// to drop a record for it. The other codes (constraint, conflict, invalid, ...) are the write's
// own fault: retrying cannot help.
bool storage_fault(storage::ErrorCode code);

// Why a seat's message cannot be used: proto::validate()'s reason, or "<type>: <why>" when its
// seat id breaks storage's rule (row 1..999, letter A..K); empty when it can be used.
template <typename Message>
std::string why_unusable(const Message& message, std::string_view type) {
  if (std::string why = proto::validate(message); !why.empty()) return why;
  if (storage::Status s = storage::validate_seat_id(message.seat_id().to_string()); !s.ok()) {
    return std::string(type) + ": " + s.error().message;
  }
  return {};
}

}  // namespace cabin_hub::detail
