// What the cabin hub stored since the uplink's marks, read from the hub's SQLite file
// (docs/storage.md) on a read-only connection of the reader's own: WAL lets the hub write while
// this reads, and neither waits for the other.
//
//   auto reader = fleet::CabinReader::open("/var/lib/cabin/hub.db");
//   auto delta = reader->read_since("C-GSEA", uplink.planner().state().marks, 5000);
//   (void)uplink.enqueue(delta->items, delta->marks);
//
// What travels, from which table (one snapshot for all three):
//   maintenance_records -> records; a record of kind "finding" (the hub's drift findings) also
//                          as a finding, its id the record's, code "pressure_drift" for the
//                          hub's drift records, else "finding"
//   calibration_sets    -> calibration sets, the hub's version as cabin_version; not the sets
//                          brought from another aircraft (fleet::is_imported_set_id)
//   audit_log           -> audit rows
//   seat_installations  -> installations (by installation_id), and a removal once an
//                          installation has ended (to_ms written); the key is
//                          "<aircraft>/<seat>/<unit>/<from_ms>"
// Errors: the storage layer's, as fleet errors: a busy or unreadable file kUnreachable (tried
// again at the next sync), a file not at the hub's schema kInvalidArgument.
#pragma once

#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/items.hpp"
#include "fleet/result.hpp"
#include "fleet/sync_planner.hpp"
#include "fleet/unit_calibrations.hpp"
#include "storage/database.hpp"

namespace fleet {

// The crew's latest manifest handed to the hub (cabin-ctl manifest: its audit row "manifest").
struct HubManifest {
  std::int64_t audit_id = 0;  // which one: a new manifest is a new row
  std::vector<std::string> passengers{};
};

struct CabinDelta {
  Batch items{};       // aircraft_id set, batch_seq 0: the uplink numbers the batches
  CabinMarks marks{};  // how far this read went
};

class CabinReader {
 public:
  static Result<CabinReader> open(const std::string& hub_db_path);

  // At most `limit` rows of each table past the marks, in the order the hub stored them.
  Result<CabinDelta> read_since(std::string_view aircraft_id, const CabinMarks& marks,
                                std::size_t limit);

  // Which of these passengers the hub's profiles table holds now (for the erasures).
  Result<std::set<std::string>> profiles_held(const std::vector<std::string>& passenger_ids);
  // The latest manifest the crew handed the hub; none before the first.
  Result<std::optional<HubManifest>> latest_manifest();
  // For a unit's calibration set on the way down: what the hub restores to each of these units
  // now, and the documents it holds under these ids.
  Result<HubUnitSets> unit_sets(const std::vector<std::string>& units,
                                const std::vector<std::string>& set_ids);

 private:
  explicit CabinReader(storage::Database db) : db_(std::move(db)) {}
  Status read_installations(std::string_view aircraft_id, std::int64_t limit, CabinDelta& out);
  storage::Database db_;
};

}  // namespace fleet
