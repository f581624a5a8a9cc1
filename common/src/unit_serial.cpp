#include "common/unit_serial.hpp"

namespace common {
namespace {

bool upper_or_digit(char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); }

}  // namespace

std::string unit_serial_problem(std::string_view serial) {
  if (serial.empty()) return "is empty";
  if (serial.size() > kUnitSerialMaxChars) {
    return "has " + std::to_string(serial.size()) + " characters, at most " +
           std::to_string(kUnitSerialMaxChars);
  }
  if (!upper_or_digit(serial.front())) return "must start with an upper-case letter or a digit";
  for (std::size_t i = 0; i < serial.size(); ++i) {
    if (!upper_or_digit(serial[i]) && serial[i] != '-') {
      return "has '" + std::string(1, serial[i]) + "' at " + std::to_string(i) +
             ": only upper-case letters, digits and '-'";
    }
  }
  return {};
}

}  // namespace common
