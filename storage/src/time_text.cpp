#include "storage/time_text.hpp"

#include <chrono>
#include <cstdio>
#include <limits>

namespace storage {

namespace {

constexpr int kMinYear = 1970;
constexpr int kMaxYear = 9999;

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Digits only (no sign, no space); false if empty or not all digits.
bool parse_digits(std::string_view text, std::int64_t& out) {
  if (text.empty()) return false;
  std::int64_t value = 0;
  for (char c : text) {
    if (!is_digit(c)) return false;
    if (value > (std::numeric_limits<std::int64_t>::max() - (c - '0')) / 10) return false;
    value = value * 10 + (c - '0');
  }
  out = value;
  return true;
}

Error bad_date(std::string_view text, std::string_view why) {
  return Error{ErrorCode::kInvalidArgument, "date \"" + std::string(text) +
                                                "\": " + std::string(why) +
                                                " (expected YYYY-MM-DD, e.g. 2026-03-01, UTC)"};
}

}  // namespace

Result<std::int64_t> parse_date_utc_ms(std::string_view text) {
  constexpr std::size_t kLength = 10;  // YYYY-MM-DD
  if (text.size() != kLength || text[4] != '-' || text[7] != '-') {
    return bad_date(text, "not a date");
  }
  std::int64_t year = 0, month = 0, day = 0;
  if (!parse_digits(text.substr(0, 4), year) || !parse_digits(text.substr(5, 2), month) ||
      !parse_digits(text.substr(8, 2), day)) {
    return bad_date(text, "not a date");
  }
  if (year < kMinYear || year > kMaxYear) {
    return bad_date(text, "year " + std::to_string(year) + " is not " + std::to_string(kMinYear) +
                              ".." + std::to_string(kMaxYear));
  }
  if (month < 1 || month > 12) {
    return bad_date(text, "month " + std::to_string(month) + " is not 01..12");
  }
  const std::chrono::year_month_day ymd{std::chrono::year{static_cast<int>(year)},
                                        std::chrono::month{static_cast<unsigned>(month)},
                                        std::chrono::day{static_cast<unsigned>(day)}};
  if (!ymd.ok()) {
    return bad_date(text, "day " + std::to_string(day) + " does not exist in that month");
  }
  const auto days = std::chrono::sys_days{ymd}.time_since_epoch().count();
  return static_cast<std::int64_t>(days) * kMsPerDay;
}

Result<std::int64_t> parse_age_ms(std::string_view text) {
  const auto bad = [&](std::string_view why) {
    return Error{ErrorCode::kInvalidArgument,
                 "age \"" + std::string(text) + "\": " + std::string(why) +
                     " (expected a whole number and a unit s, m, h, d or w, e.g. 90d)"};
  };
  if (text.size() < 2) return bad("too short");
  std::int64_t unit_ms = 0;
  switch (text.back()) {
    case 's':
      unit_ms = kMsPerSecond;
      break;
    case 'm':
      unit_ms = kMsPerMinute;
      break;
    case 'h':
      unit_ms = kMsPerHour;
      break;
    case 'd':
      unit_ms = kMsPerDay;
      break;
    case 'w':
      unit_ms = 7 * kMsPerDay;
      break;
    default:
      return bad("no unit");
  }
  std::int64_t count = 0;
  if (!parse_digits(text.substr(0, text.size() - 1), count)) return bad("not a whole number");
  if (count == 0) return bad("must be more than zero");
  if (count > std::numeric_limits<std::int64_t>::max() / unit_ms) return bad("too large");
  return count * unit_ms;
}

std::string format_utc_ms(std::int64_t ms_since_epoch) {
  using namespace std::chrono;
  const sys_time<milliseconds> t{milliseconds{ms_since_epoch}};
  const sys_days day = floor<days>(t);
  const year_month_day ymd{day};
  const hh_mm_ss<milliseconds> hms{t - day};
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%04d-%02u-%02uT%02d:%02d:%02d.%03dZ",
                static_cast<int>(ymd.year()), static_cast<unsigned>(ymd.month()),
                static_cast<unsigned>(ymd.day()), static_cast<int>(hms.hours().count()),
                static_cast<int>(hms.minutes().count()), static_cast<int>(hms.seconds().count()),
                static_cast<int>(hms.subseconds().count()));
  return buffer;
}

std::int64_t system_now_ms() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

}  // namespace storage
