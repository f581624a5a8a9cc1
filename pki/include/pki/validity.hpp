// Validity periods and how their times are written. Every time is UTC.
//
//   pki::Validity v = pki::Validity::days_from(now, 730);
//   pki::format_date(v.not_after);        // "2028-12-17"
//   pki::format_utc(v.not_after);         // "2028-12-17T20:55:35Z"   (nodes.json)
//   pki::format_permissions_time(t);      // "2028-12-17T20:55:35"    (permissions XML)
//   auto until = pki::parse_valid_until("2026-01-03");   // 2026-01-03T23:59:59Z
//
// Errors: parse_valid_until and parse_utc throw PkiError (kBadInput); the rest cannot fail.
#pragma once

#include <chrono>
#include <string>
#include <string_view>

namespace pki {

using Clock = std::chrono::system_clock;
using TimePoint = Clock::time_point;

struct Validity {
  TimePoint not_before;
  TimePoint not_after;

  // [now, now + days], both on whole seconds (certificates and the XML carry seconds).
  static Validity days_from(TimePoint now, int days);
  bool covers(TimePoint t) const { return not_before <= t && t <= not_after; }
};

TimePoint whole_seconds(TimePoint t);

std::string format_date(TimePoint t);  // "2028-12-17"
std::string format_utc(TimePoint t);   // "2028-12-17T20:55:35Z"
// The DDS Security permissions format (xsd:dateTime without a zone, meaning UTC), as the
// Fast DDS examples write it: "2028-12-17T20:55:35".
std::string format_permissions_time(TimePoint t);

// "YYYY-MM-DD" -> the last second of that day.
TimePoint parse_valid_until(std::string_view date);
// "YYYY-MM-DDTHH:MM:SSZ", as format_utc writes it.
TimePoint parse_utc(std::string_view text);

}  // namespace pki
