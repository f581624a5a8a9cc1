// Node names, seat ranges and seat maps, and how validity times are written and read back.
#include "pki/names.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pki/error.hpp"
#include "pki/validity.hpp"
#include "proto/validate.hpp"

namespace {

using Seats = std::vector<std::string>;

// The PkiError message of `f`, and that it is kBadInput.
template <typename F>
std::string bad_input(F f) {
  try {
    f();
  } catch (const pki::PkiError& e) {
    EXPECT_EQ(e.kind(), pki::ErrorKind::kBadInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no PkiError";
  return {};
}

TEST(SeatRange, IsRowsTimesLettersRowByRow) {
  const Seats seats = pki::parse_seat_range("1A-5F");
  ASSERT_EQ(seats.size(), 30U);
  EXPECT_EQ(seats.front(), "1A");
  EXPECT_EQ(seats[5], "1F");
  EXPECT_EQ(seats[6], "2A");
  EXPECT_EQ(seats.back(), "5F");
  EXPECT_EQ(pki::parse_seat_range("1A-2B"), (Seats{"1A", "1B", "2A", "2B"}));
  EXPECT_EQ(pki::parse_seat_range("7C"), Seats{"7C"});
  EXPECT_EQ(pki::parse_seat_range("12C-12C"), Seats{"12C"});
  EXPECT_EQ(pki::parse_seat_range("998K-999K"), (Seats{"998K", "999K"}));
}

TEST(SeatRange, BadRangesSayWhy) {
  EXPECT_EQ(bad_input([] { pki::parse_seat_range("1A-2L"); }),
            "seat range '1A-2L': '2L': the seat letter must be A..K");
  EXPECT_EQ(bad_input([] { pki::parse_seat_range("0A-2B"); }),
            "seat range '0A-2B': '0A': the row must be 1..999");
  EXPECT_EQ(bad_input([] { pki::parse_seat_range("5F-1A"); }),
            "seat range '5F-1A': the first row is after the last (write it low to high)");
  EXPECT_EQ(bad_input([] { pki::parse_seat_range("1F-2A"); }),
            "seat range '1F-2A': the first letter is after the last (write it A to K)");
  EXPECT_NE(bad_input([] { pki::parse_seat_range("01A-2B"); }).find("leading zero"),
            std::string::npos);
  EXPECT_NE(bad_input([] { pki::parse_seat_range("1000A-1000B"); }).find("1..999"),
            std::string::npos);
  EXPECT_NE(bad_input([] { pki::parse_seat_range("1a-2b"); }).find("letter must be A..K"),
            std::string::npos);
  for (const char* text : {"", "1A-", "-2B", "A1-B2", "1A-2B-3C", "1A 2B"}) {
    EXPECT_FALSE(bad_input([&] { pki::parse_seat_range(text); }).empty()) << text;
  }
}

TEST(SeatMap, OneSeatPerLineCommentsAndBlankLinesIgnored) {
  const std::string text =
      "# cabin D-ABCD, business\n"
      "1A\n"
      "\n"
      "  1B   # window\r\n"
      "\t12C\n"
      "2A";
  EXPECT_EQ(pki::parse_seat_map(text, "seats.txt"), (Seats{"1A", "1B", "12C", "2A"}));
}

TEST(SeatMap, ErrorsNameTheLine) {
  EXPECT_EQ(bad_input([] { pki::parse_seat_map("1A\n# x\n3L\n", "seats.txt"); }),
            "seats.txt:3: '3L': the seat letter must be A..K");
  EXPECT_EQ(bad_input([] { pki::parse_seat_map("0C\n", "seats.txt"); }),
            "seats.txt:1: '0C': the row must be 1..999");
  EXPECT_EQ(bad_input([] { pki::parse_seat_map("1A\n2B\n\n1A\n", "seats.txt"); }),
            "seats.txt:4: seat 1A is already on line 1");
  EXPECT_EQ(bad_input([] { pki::parse_seat_map("1A 1B\n", "seats.txt"); }),
            "seats.txt:1: '1A 1B': a seat id is a row and a letter, e.g. 12C");
  EXPECT_EQ(bad_input([] { pki::parse_seat_map("# none\n\n", "seats.txt"); }),
            "seats.txt: no seats");
}

TEST(SeatMap, AnUnreadableFileIsAFailureNotBadInput) {
  try {
    pki::read_seat_map("/nonexistent/seats.txt");
    FAIL() << "no PkiError";
  } catch (const pki::PkiError& e) {
    EXPECT_EQ(e.kind(), pki::ErrorKind::kFailed);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/seats.txt"), std::string::npos);
  }
}

TEST(NodeName, KindsAndTheirRules) {
  EXPECT_EQ(pki::node_kind("cabin-hub"), pki::NodeKind::kHub);
  EXPECT_EQ(pki::node_kind("seat-12C"), pki::NodeKind::kSeat);
  EXPECT_EQ(pki::node_kind("crew-purser"), pki::NodeKind::kCrew);
  EXPECT_EQ(pki::node_kind("crew-1"), pki::NodeKind::kCrew);
  EXPECT_EQ(pki::node_kind("tech-line-2"), pki::NodeKind::kTech);
  EXPECT_EQ(pki::node_kind("tech-" + std::string(32, 'a')), pki::NodeKind::kTech);
  for (const std::string& bad : std::vector<std::string>{
           "", "hub", "cabin-hub2", "seat-12c", "seat-0A", "seat-", "crew-", "crew-Anna",
           "crew-a_b", "tech-" + std::string(33, 'a'), "pilot-1", "seat-12C "}) {
    EXPECT_FALSE(pki::node_kind(bad).has_value()) << "'" << bad << "'";
  }
  EXPECT_EQ(pki::seat_of_node("seat-12C"), "12C");
  EXPECT_EQ(pki::seat_of_node("crew-1"), "");
  EXPECT_EQ(pki::seat_node("12C"), "seat-12C");
  EXPECT_EQ(pki::to_string(pki::NodeKind::kTech), "tech");
}

TEST(NodeName, SeatIdsFollowTheCabinsOneRule) {
  for (const char* id : {"1A", "12C", "101K", "999K", "", "A12", "12c", "12 C", "123456789", "12Z",
                         "012C", "12CD", "0A", "1000A", "1L", "-1A"}) {
    EXPECT_EQ(pki::is_valid_seat_id(id), proto::is_valid_seat_id(id)) << "'" << id << "'";
  }
}

TEST(NodeName, CabinNamesNeedNoEscapingInASubject) {
  EXPECT_TRUE(pki::is_valid_cabin_name("cabin"));
  EXPECT_TRUE(pki::is_valid_cabin_name("D-ABCD_A320.1"));
  for (const std::string& bad : std::vector<std::string>{"", "a,b", "a=b", "a b", "a+b", "#a",
                                                         "a\"b", std::string(65, 'a')}) {
    EXPECT_FALSE(pki::is_valid_cabin_name(bad)) << bad;
  }
}

TEST(Validity, TimesAreWrittenInUtc) {
  const pki::TimePoint t = pki::parse_utc("2026-01-03T04:05:06Z");
  EXPECT_EQ(pki::format_utc(t), "2026-01-03T04:05:06Z");
  EXPECT_EQ(pki::format_date(t), "2026-01-03");
  EXPECT_EQ(pki::format_permissions_time(t), "2026-01-03T04:05:06");
  const pki::Validity v = pki::Validity::days_from(t + std::chrono::milliseconds(700), 30);
  EXPECT_EQ(v.not_before, t);  // whole seconds
  EXPECT_EQ(pki::format_utc(v.not_after), "2026-02-02T04:05:06Z");
  EXPECT_TRUE(v.covers(t));
  EXPECT_FALSE(v.covers(t - std::chrono::seconds(1)));
}

TEST(Validity, ValidUntilIsTheLastSecondOfThatDay) {
  EXPECT_EQ(pki::format_utc(pki::parse_valid_until("2026-01-03")), "2026-01-03T23:59:59Z");
  for (const char* bad : {"2026-02-30", "2026-1-3x", "03.01.2026", "", "2026-01-03T00:00:00"}) {
    EXPECT_FALSE(bad_input([&] { pki::parse_valid_until(bad); }).empty()) << bad;
  }
}

}  // namespace
