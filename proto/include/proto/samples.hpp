// Valid starting points for the cabin messages: every field set to a value validate() accepts,
// so a sender changes only what it means to send.
//
//   cabin::SeatStatus s = proto::make_seat_status("12C", now_ms);
//   s.acked_lockout_seq(7);
#pragma once

#include <cstdint>
#include <string>

#include "cabinPubSubTypes.h"

namespace proto {

cabin::CabinState make_cabin_state(std::int64_t hub_time_ms);
cabin::SeatStatus make_seat_status(const std::string& seat_id, std::int64_t agent_time_ms);

// Milliseconds since the Unix epoch on this host's clock (the cabin's timestamps).
std::int64_t wall_clock_ms();

}  // namespace proto
