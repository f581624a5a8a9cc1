#include "cabin_sim/ack_path.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace cabin_sim {
namespace {

std::optional<double> number_after(std::string_view text, std::string_view key) {
  const std::size_t at = text.find(key);
  if (at == std::string_view::npos) return std::nullopt;
  const std::string_view rest = text.substr(at + key.size());
  double value = 0;
  const auto [end, error] = std::from_chars(rest.data(), rest.data() + rest.size(), value);
  if (error != std::errc() || end == rest.data() || !std::isfinite(value) || value < 0) {
    return std::nullopt;
  }
  return value;
}

}  // namespace

std::optional<AckTiming> parse_ack_timing(std::string_view message) {
  constexpr std::string_view kSeq = "lockout seq ";
  if (!message.starts_with(kSeq)) return std::nullopt;
  AckTiming t;
  const std::string_view digits = message.substr(kSeq.size());
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), t.seq);
  if (error != std::errc() || end == digits.data()) return std::nullopt;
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
