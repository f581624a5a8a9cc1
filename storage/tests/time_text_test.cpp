// Dates and ages as a technician types them for cabin-ctl, and times as the CLI prints them.
#include "storage/time_text.hpp"

#include <gtest/gtest.h>

using storage::ErrorCode;
using storage::kMsPerDay;
using storage::parse_age_ms;
using storage::parse_date_utc_ms;

TEST(ParseDate, ReadsAnIsoDateAsMidnightUtc) {
  EXPECT_EQ(*parse_date_utc_ms("1970-01-01"), 0);
  EXPECT_EQ(*parse_date_utc_ms("2026-03-01"), 1772323200000);  // date -u -d 2026-03-01 +%s
  EXPECT_EQ(*parse_date_utc_ms("2024-02-29") + kMsPerDay, *parse_date_utc_ms("2024-03-01"));
}

TEST(ParseDate, RejectsMonthThirteenWithAMessageNamingTheMonth) {
  const auto date = parse_date_utc_ms("2026-13-01");
  ASSERT_FALSE(date.ok());
  EXPECT_EQ(date.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(date.error().message.find("month 13"), std::string::npos) << date.error().message;
  EXPECT_NE(date.error().message.find("YYYY-MM-DD"), std::string::npos);
}

TEST(ParseDate, RejectsWordsShortFormsAndDaysThatDoNotExist) {
  for (const char* text : {"yesterday", "2026-3-1", "2026-03-01x", "", "2026/03/01", "2025-02-29",
                           "2026-04-31", "2026-00-10", "1969-12-31", "+026-03-01"}) {
    const auto date = parse_date_utc_ms(text);
    EXPECT_FALSE(date.ok()) << text;
    if (!date.ok()) {
      EXPECT_EQ(date.code(), ErrorCode::kInvalidArgument) << text;
      EXPECT_NE(date.error().message.find(std::string("\"") + text + "\""), std::string::npos)
          << date.error().message;
    }
  }
}

TEST(ParseAge, ReadsDaysHoursMinutesSecondsAndWeeks) {
  EXPECT_EQ(*parse_age_ms("90d"), 90 * kMsPerDay);  // 7 776 000 000 ms
  EXPECT_EQ(*parse_age_ms("12h"), 12 * storage::kMsPerHour);
  EXPECT_EQ(*parse_age_ms("30m"), 30 * storage::kMsPerMinute);
  EXPECT_EQ(*parse_age_ms("45s"), 45'000);
  EXPECT_EQ(*parse_age_ms("2w"), 14 * kMsPerDay);
}

TEST(ParseAge, RejectsMissingUnitsSignsFractionsAndZero) {
  for (const char* text :
       {"90", "d", "-5d", "1.5d", "0d", "90days", "", "90D", " 9d", "99999999999999999999d"}) {
    const auto age = parse_age_ms(text);
    EXPECT_FALSE(age.ok()) << text;
    if (!age.ok()) {
      EXPECT_EQ(age.code(), ErrorCode::kInvalidArgument) << text;
      EXPECT_NE(age.error().message.find("e.g. 90d"), std::string::npos);
    }
  }
}

TEST(FormatUtc, PrintsIso8601WithMillisecondsAndZ) {
  EXPECT_EQ(storage::format_utc_ms(1772323200123), "2026-03-01T00:00:00.123Z");
  EXPECT_EQ(storage::format_utc_ms(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(storage::format_utc_ms(1772323200000 + 13 * storage::kMsPerHour + 61'001),
            "2026-03-01T13:01:01.001Z");
}
