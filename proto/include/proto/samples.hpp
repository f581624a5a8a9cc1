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
// A calibration set of seat_id made by the procedure record_id: set_id "<record_id>-cal", format
// 1, the document's own "mat". The document is the caller's (a seat sends its mat's whole set);
// minimal_calibration_json() is a small one validate() accepts, for tests and tools.
cabin::CalibrationSetMsg make_calibration_set(const std::string& seat_id,
                                              const std::string& record_id, std::int64_t created_ms,
                                              const std::string& calibration_json);
// One curve, one sensor, one load point: {"format":"seat-calibration","version":1,...}.
std::string minimal_calibration_json(const std::string& mat_name = "thesis",
                                     const std::string& id = "sample", double gain = 1.0);

// Milliseconds since the Unix epoch on this host's clock (the cabin's timestamps).
std::int64_t wall_clock_ms();

}  // namespace proto
