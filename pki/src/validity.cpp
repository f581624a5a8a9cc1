#include "pki/validity.hpp"

#include <ctime>
#include <iomanip>
#include <sstream>

#include "pki/error.hpp"

namespace pki {
namespace {

std::string format(TimePoint t, const char* pattern) {
  const std::time_t seconds = Clock::to_time_t(t);
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  char text[32];
  const std::size_t n = std::strftime(text, sizeof text, pattern, &utc);
  return std::string(text, n);
}

// Parses `text` as `pattern` (std::get_time) in full, as UTC; throws PkiError naming `what`.
TimePoint parse(std::string_view text, const char* pattern, std::string_view what) {
  std::tm utc{};
  std::istringstream in{std::string(text)};
  in >> std::get_time(&utc, pattern);
  if (in.fail() || in.peek() != std::char_traits<char>::eof()) {
    throw PkiError("'" + std::string(text) + "' is not a " + std::string(what),
                   ErrorKind::kBadInput);
  }
  const int day = utc.tm_mday;
  const std::time_t seconds = ::timegm(&utc);
  // timegm normalises 2026-02-30 to March 2nd: refuse dates that do not exist.
  if (seconds == static_cast<std::time_t>(-1) || utc.tm_mday != day) {
    throw PkiError("'" + std::string(text) + "' is not a " + std::string(what),
                   ErrorKind::kBadInput);
  }
  return Clock::from_time_t(seconds);
}

}  // namespace

TimePoint whole_seconds(TimePoint t) { return std::chrono::floor<std::chrono::seconds>(t); }

Validity Validity::days_from(TimePoint now, int days) {
  const TimePoint start = whole_seconds(now);
  return {start, start + std::chrono::days(days)};
}

std::string format_date(TimePoint t) { return format(t, "%Y-%m-%d"); }
std::string format_utc(TimePoint t) { return format(t, "%Y-%m-%dT%H:%M:%SZ"); }
std::string format_permissions_time(TimePoint t) { return format(t, "%Y-%m-%dT%H:%M:%S"); }

TimePoint parse_valid_until(std::string_view date) {
  return parse(date, "%Y-%m-%d", "date (YYYY-MM-DD)") + std::chrono::days(1) -
         std::chrono::seconds(1);
}

TimePoint parse_utc(std::string_view text) {
  return parse(text, "%Y-%m-%dT%H:%M:%SZ", "UTC time (YYYY-MM-DDTHH:MM:SSZ)");
}

}  // namespace pki
