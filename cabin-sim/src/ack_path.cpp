#include "cabin_sim/ack_path.hpp"

#include <algorithm>

#include "common/numbers.hpp"

namespace cabin_sim {
namespace {

// The word from the start of the text to its first space (or its end).
std::string_view first_word(std::string_view text) { return text.substr(0, text.find(' ')); }

// The number after `key` (up to the next space): finite and >= 0, else nullopt.
std::optional<double> number_after(std::string_view text, std::string_view key) {
  const std::size_t at = text.find(key);
  if (at == std::string_view::npos) return std::nullopt;
  const std::optional<double> value =
      common::parse_number<double>(first_word(text.substr(at + key.size())));
  if (!value || *value < 0) return std::nullopt;
  return value;
}

}  // namespace

std::optional<AckTiming> parse_ack_timing(std::string_view message) {
  constexpr std::string_view kSeq = "lockout seq ";
  if (!message.starts_with(kSeq)) return std::nullopt;
  const std::optional<std::uint32_t> seq =
      common::parse_number<std::uint32_t>(first_word(message.substr(kSeq.size())));
  if (!seq) return std::nullopt;
  AckTiming t;
  t.seq = *seq;
  const auto hub_to_seat = number_after(message, "hub_to_seat_ms=");
  const auto in_seat = number_after(message, "in_seat_ms=");
  const auto handoff = number_after(message, "handoff_ms=");
  if (!hub_to_seat || !in_seat || !handoff || *handoff > *in_seat) return std::nullopt;
  t.hub_to_seat_ms = *hub_to_seat;
  t.in_seat_ms = *in_seat;
  t.handoff_ms = *handoff;
  return t;
}

AckSplit split_ack(double hub_measured_ms, const AckTiming& seat) {
  return {seat.hub_to_seat_ms, seat.in_seat_ms, seat.handoff_ms,
          std::max(0.0, hub_measured_ms - seat.hub_to_seat_ms - seat.in_seat_ms)};
}

std::optional<VentTiming> parse_vent_timing(std::string_view message) {
  constexpr std::string_view kWhat = ": command to the board: ";
  const std::size_t at = message.find(kWhat);
  if (at == std::string_view::npos || at == 0) return std::nullopt;
  const auto read = number_after(message, "frame_read_wall_ms=");
  const auto decide = number_after(message, "decide_ms=");
  const auto write = number_after(message, "write_ms=");
  if (!read || !decide || !write) return std::nullopt;
  return VentTiming{std::string(message.substr(0, at)), *read, *decide, *write};
}

VentSplit split_vent(double crossing_wall_ms, double applied_wall_ms, const VentTiming& agent) {
  const double handed_on = agent.frame_read_wall_ms + agent.decide_ms + agent.write_ms;
  return {std::max(0.0, agent.frame_read_wall_ms - crossing_wall_ms),
          agent.decide_ms + agent.write_ms, std::max(0.0, applied_wall_ms - handed_on)};
}

}  // namespace cabin_sim
