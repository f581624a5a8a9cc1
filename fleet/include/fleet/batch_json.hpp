// The gate link's wire format: a fleet::Batch as JSON (what the aircraft POSTs to
// /v1/batches) and the ground's reply (what was stored, and the aircraft's confirmed batch).
// Pure: text in, values out. docs/fleet.md "The gate link" shows a document.
//
//   std::string body = fleet::batch_to_json(batch);
//   fleet::Result<fleet::Batch> back = fleet::batch_from_json(body);  // == batch
//   if (!back.ok()) reply_400(back.error().message);  // "batch: records[3]: missing field ..."
//
// Every field of every item travels; an optional seat is null when absent. The JSON fields of
// the items (details, calibration) travel as text, byte for byte: the ground's canonical form
// (fleet/content.hpp) decides what counts as the same content, not this codec.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "fleet/ingest_plan.hpp"
#include "fleet/items.hpp"
#include "fleet/result.hpp"

namespace fleet {

inline constexpr std::string_view kBatchFormat = "fleet-batch";  // the document's "format"
inline constexpr std::string_view kReplyFormat = "fleet-batch-reply";

std::string batch_to_json(const Batch& batch);
// kInvalidArgument naming the field: "batch: records[3]: field 'passed' has the wrong type
// (string)". The items' own checks (seat ids, kinds) are the ingest's (canonical_items).
Result<Batch> batch_from_json(std::string_view text);

// The ground's answer to one stored batch.
struct BatchReply {
  std::string aircraft_id{};
  std::int64_t batch_seq = 0;
  IngestCounts counts{};
  bool batch_was_new = false;
  std::int64_t confirmed_seq = 0;  // the aircraft may forget batches 1..confirmed_seq
  friend bool operator==(const BatchReply&, const BatchReply&) = default;
};

std::string reply_to_json(const BatchReply& reply);
Result<BatchReply> reply_from_json(std::string_view text);

}  // namespace fleet
