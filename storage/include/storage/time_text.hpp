// Times as the storage API keeps them (int64 milliseconds since the Unix epoch, UTC) and as a
// technician types them on the cabin-ctl command line: dates "YYYY-MM-DD" (midnight UTC) and
// ages "90d". Bad text gives kInvalidArgument with what was expected.
//
//   auto since = storage::parse_date_utc_ms("2026-03-01");   // 1772323200000
//   auto age = storage::parse_age_ms("90d");                  // 7776000000
//   storage::parse_date_utc_ms("2026-13-01");  // error: month 13 is not 01..12
//   std::string text = storage::format_utc_ms(*since);        // "2026-03-01T00:00:00.000Z"
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "storage/result.hpp"

namespace storage {

inline constexpr std::int64_t kMsPerSecond = 1000;
inline constexpr std::int64_t kMsPerMinute = 60 * kMsPerSecond;
inline constexpr std::int64_t kMsPerHour = 60 * kMsPerMinute;
inline constexpr std::int64_t kMsPerDay = 24 * kMsPerHour;

// "YYYY-MM-DD" (years 1970..9999, a real calendar day) -> ms at 00:00:00 UTC that day.
Result<std::int64_t> parse_date_utc_ms(std::string_view text);

// "<positive integer><unit>", unit one of s, m, h, d, w (seconds .. weeks): "90d", "12h".
Result<std::int64_t> parse_age_ms(std::string_view text);

// "YYYY-MM-DDTHH:MM:SS.mmmZ" (ISO 8601, UTC).
std::string format_utc_ms(std::int64_t ms_since_epoch);

// Now, from the system clock (UTC ms). The store takes its clock as a parameter so tests do not
// depend on this.
std::int64_t system_now_ms();

}  // namespace storage
