#include "fleet/sync.hpp"

namespace fleet {

std::int64_t advance_confirmed(std::int64_t confirmed, std::span<const std::int64_t> stored_after) {
  for (std::int64_t seq : stored_after) {
    if (seq <= confirmed) continue;  // tolerate a caller's overlap
    if (seq != confirmed + 1) break;
    confirmed = seq;
  }
  return confirmed;
}

}  // namespace fleet
