// Sync bookkeeping per aircraft, pure. The aircraft numbers its batches 1, 2, 3, ...; the ground
// confirms the highest n such that batches 1..n are all stored, so a sender may forget
// everything up to n. A batch that arrives early (n + 2 before n + 1) is stored at once (its
// items are exactly-once on their own ids) but confirmed only once the gap is filled.
//
//   fleet::advance_confirmed(4, {5, 6, 8})  // 6: 7 is missing
#pragma once

#include <cstdint>
#include <span>

namespace fleet {

// confirmed: the aircraft's confirmed batch so far (0: none). stored_after: seqs of stored
// batches greater than confirmed, ascending.
std::int64_t advance_confirmed(std::int64_t confirmed, std::span<const std::int64_t> stored_after);

}  // namespace fleet
