#include "common/numbers.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using common::parse_number;

TEST(ParseNumber, ReadsTheWholeTextAsANumber) {
  EXPECT_EQ(parse_number<double>("12.5"), 12.5);
  EXPECT_EQ(parse_number<double>("+0.25"), 0.25);
  EXPECT_EQ(parse_number<double>("-3e2"), -300.0);
  EXPECT_EQ(parse_number<int>("-42"), -42);
  EXPECT_EQ(parse_number<std::uint64_t>("18446744073709551615"), UINT64_MAX);
}

TEST(ParseNumber, RefusesAnythingElse) {
  for (const char* bad : {"", " 1", "1 ", "12.5 kPa", "+", "++1", "+-1", "nan", "inf", "0x10"}) {
    EXPECT_EQ(parse_number<double>(bad), std::nullopt) << '"' << bad << '"';
  }
  EXPECT_EQ(parse_number<int>("1.5"), std::nullopt);
  EXPECT_EQ(parse_number<std::uint8_t>("256"), std::nullopt);
  EXPECT_EQ(parse_number<unsigned>("-1"), std::nullopt);
}

TEST(TrimSpaces, DropsSpacesAndTabsAtBothEnds) {
  EXPECT_EQ(common::trim_spaces(" \t 1.5 \t"), "1.5");
  EXPECT_EQ(common::trim_spaces("   "), "");
  EXPECT_EQ(common::trim_spaces("a b"), "a b");
}

}  // namespace
