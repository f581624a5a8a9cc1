// Each ingest item as the exactly-once rule sees it: its kind, its key (the id its maker gave
// it), its content in canonical form and the SHA-256 of that content. Two items with the same
// kind and key are the same item resent when their hashes are equal, and a conflict otherwise.
//
//   auto items = fleet::canonical_items(batch);  // validates every field first
//   if (!items.ok()) return items.status();      // kInvalidArgument: which item, which field
//   (*items)[0].content;  // {"aircraft_id":"C-GSEA","details":{...},"kind":"zero_check",...}
//
// Canonical form: a JSON object with every field the maker sent (and the batch's aircraft),
// keys sorted, no whitespace, JSON fields parsed and re-written the same way; so a resend with
// other spacing or key order in details_json hashes the same. Pure: no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/items.hpp"
#include "fleet/result.hpp"

namespace fleet {

// In the order a batch is stored (docs/fleet.md "Concurrency": one global lock order).
enum class ItemKind : std::uint8_t {
  kRecord,
  kCalibrationSet,
  kFinding,
  kAuditRow,
  kContribution,
  kInstallation,
  kRemoval,
};
inline constexpr int kItemKindCount = 7;
std::string_view to_string(ItemKind kind);  // "record", "calibration_set", ...
Result<ItemKind> parse_item_kind(std::string_view text);

struct ContentItem {
  ItemKind kind = ItemKind::kRecord;
  // The maker's id; for the composite keys (audit rows, contributions) a JSON array of the
  // parts, e.g. ["C-GSEA",41], so no separator can be forged inside a part.
  std::string key{};
  std::string content{};  // canonical JSON object
  std::string sha256{};   // of content, 64 lower-case hex digits
};

// Every item of the batch in canonical form, in batch order (records, calibration sets,
// findings, audit rows, contributions, installations, removals; each in the order given).
// kInvalidArgument names the first bad item and field.
Result<std::vector<ContentItem>> canonical_items(const Batch& batch);

// SHA-256 of bytes as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

// The checks canonical_items applies, for callers that take ids from elsewhere.
Status validate_aircraft_id(std::string_view aircraft_id);  // 1..16 of A-Z, 0-9, '-'
Status validate_seat_id(std::string_view seat_id);          // "12C", as the cabin prints it
Status validate_item_id(std::string_view id, std::string_view field);  // 1..128 bytes

}  // namespace fleet
