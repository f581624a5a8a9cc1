#include "common/unit_serial.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

TEST(UnitSerial, TakesTheMakersLabels) {
  EXPECT_EQ(common::unit_serial_problem("SU-2231-0457"), "");
  EXPECT_EQ(common::unit_serial_problem("7"), "");
  EXPECT_EQ(common::unit_serial_problem(std::string(32, 'A')), "");
}

TEST(UnitSerial, SaysWhatIsWrong) {
  EXPECT_EQ(common::unit_serial_problem(""), "is empty");
  EXPECT_EQ(common::unit_serial_problem(std::string(33, 'A')), "has 33 characters, at most 32");
  EXPECT_EQ(common::unit_serial_problem("-SU1"), "must start with an upper-case letter or a digit");
  EXPECT_EQ(common::unit_serial_problem("su-1"), "must start with an upper-case letter or a digit");
  EXPECT_EQ(common::unit_serial_problem("SU 1"),
            "has ' ' at 2: only upper-case letters, digits and '-'");
  EXPECT_NE(common::unit_serial_problem(std::string("SU\0", 3)), "");
}

}  // namespace
