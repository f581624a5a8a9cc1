// A seat unit's serial number: the physical seat (its mat, boards and air-springs) as its maker
// labels it, which follows the unit from one seat position or aircraft to another. One rule for
// the whole cabin and the ground: 1 to 32 characters, upper-case letters, digits and '-', starting
// with a letter or a digit ("SU-2231-0457").
//
//   if (std::string why = common::unit_serial_problem(text); !why.empty()) fail("unit_serial",
//   why);
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace common {

inline constexpr std::size_t kUnitSerialMaxChars = 32;

// Empty when `serial` is a valid serial number, else what is wrong with it.
std::string unit_serial_problem(std::string_view serial);

}  // namespace common
