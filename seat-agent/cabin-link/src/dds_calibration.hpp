// The DDS link's calibration request and restore. A seat that starts on its mat's factory default
// (no calibration file of its own: a replaced seat computer) asks the hub for the set the hub
// stored for this seat, and applies the answer through the agent (kRestoreCalibration). An
// unanswered request is repeated, the period doubling from the resend period up to 30 s, and at
// once when a hub (re)appears; it is withdrawn when the seat gets a calibration of its own.
//
//   dds_link::CalibrationRequester requester({seat_id, mat_name, 1000ms, boot_ms}, write, log);
//   requester.start(status.calibration.source, Clock::now());
//   requester.on_tick(status.calibration.source, writer.matched(), Clock::now());
//   requester.on_restore(agent, restore);  // the hub's CalibrationRestore
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "cabinPubSubTypes.h"
#include "cabin_link/agent_cabin_link.hpp"
#include "dds_link_parts.hpp"

namespace seat_agent::dds_link {

class CalibrationRequester {
 public:
  struct Options {
    std::string seat_id;
    std::string mat_name;  // named in the request
    std::chrono::milliseconds resend_period{1000};
    std::int64_t boot_ms = 0;  // makes the request id unique to this run of the agent
  };
  CalibrationRequester(Options options, Write<cabin::CalibrationRequest> write, Log log);

  // At start: asks when the seat runs on its mat's factory default.
  void start(CalibrationSource source, Clock::time_point now);
  // Every control tick. hub_readers: the hub readers the request's writer has matched.
  void on_tick(CalibrationSource source, std::size_t hub_readers, Clock::time_point now);
  // The hub's answer to the open request, or a later found answer to a request it answered
  // "none" (others are ignored).
  void on_restore(AgentPort& agent, const cabin::CalibrationRestore& m);

 private:
  void write_request();

  Options options_;
  Write<cabin::CalibrationRequest> write_;
  Log log_;
  std::optional<std::string> open_;           // the request id, until answered or withdrawn
  std::optional<std::string> answered_none_;  // the request the hub had no set for
  Clock::time_point next_{};
  std::chrono::milliseconds backoff_{0};
  std::size_t hub_readers_ = 0;  // at the last tick
};

}  // namespace seat_agent::dds_link
