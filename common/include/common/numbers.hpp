// Numbers from text, the whole text or nothing: "12.5" is 12.5, "12.5 kPa", "" and "nan" are
// std::nullopt. Locale-independent (std::from_chars), so a configuration reads the same on every
// seat computer.
//
//   std::optional<double> kpa = common::parse_number<double>(cell);
//   std::optional<std::uint64_t> ns = common::parse_number<std::uint64_t>(field);
#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>
#include <type_traits>

namespace common {

// Integers in base 10 and finite floating-point numbers; a leading '+' is accepted, surrounding
// white space is not (trim first where a format allows it: trim_spaces below).
template <typename T>
std::optional<T> parse_number(std::string_view text) {
  static_assert(std::is_arithmetic_v<T>);
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc{} || ptr != end) return std::nullopt;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) return std::nullopt;
  }
  return value;
}

// The same, for parsers that test and assign in one condition: true and `out` set, or false and
// `out` untouched.
template <typename T>
bool parse_number(std::string_view text, T& out) {
  const std::optional<T> value = parse_number<T>(text);
  if (value) out = *value;
  return value.has_value();
}

// The text without leading and trailing spaces and tabs.
std::string_view trim_spaces(std::string_view text);

}  // namespace common
