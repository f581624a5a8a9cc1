#include "common/hex.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

TEST(Hex, TwoLowerCaseDigitsABytePaddedWithZero) {
  EXPECT_EQ(common::to_hex(""), "");
  EXPECT_EQ(common::to_hex(std::string("\x00\x0f\xa0\xff", 4)), "000fa0ff");
}

}  // namespace
