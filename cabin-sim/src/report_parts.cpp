#include "report_parts.hpp"

#include <string>

namespace cabin_sim::detail {

void AckParts::add(const AckSplit& a) {
  hub_to_seat.push_back(a.hub_to_seat_ms);
  in_seat.push_back(a.in_seat_ms);
  handoff.push_back(a.handoff_ms);
  seat_to_hub.push_back(a.seat_to_hub_ms);
}

ojson AckParts::json() const {
  return {{"hub_to_seat", summary_json(hub_to_seat)},
          {"in_seat", summary_json(in_seat)},
          {"in_seat_handoff", summary_json(handoff)},
          {"seat_to_hub", summary_json(seat_to_hub)}};
}

void add_ack_parts(const LockoutWatch& w, const AckTimings& t, AckParts& all, AckParts* bench,
                   AckParts* slowest) {
  const std::string* slowest_id = nullptr;
  double slowest_ms = -1;
  for (const auto& [id, ms] : w.seat_ack_ms) {
    if (ms > slowest_ms) {
      slowest_ms = ms;
      slowest_id = &id;
    }
    const auto it = t.find({id, w.seq});
    if (it == t.end()) continue;
    const AckSplit split = split_ack(ms, it->second);
    all.add(split);
    if (bench) bench->add(split);
  }
  if (slowest == nullptr || slowest_id == nullptr || !w.all_acked_ms) return;
  if (const auto it = t.find({*slowest_id, w.seq}); it != t.end()) {
    slowest->add(split_ack(slowest_ms, it->second));
  }
}

void VentParts::add(const VentSplit& v) {
  crossing_to_frame.push_back(v.crossing_to_frame_ms);
  in_agent.push_back(v.in_agent_ms);
  command_to_board.push_back(v.command_to_board_ms);
}

ojson VentParts::json() const {
  return {{"crossing_to_frame", summary_json(crossing_to_frame)},
          {"in_agent", summary_json(in_agent)},
          {"command_to_board", summary_json(command_to_board)}};
}

}  // namespace cabin_sim::detail
