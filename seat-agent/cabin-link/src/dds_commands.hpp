// The DDS link's command dispatch: a hub's SeatCommand -> an AgentRequest on the agent, and one
// CommandResult back per command_id saying what was done or why not. A command seen before (the
// hub repeats one it has no result for) is not run again; one past its valid_until_ms is refused.
//
//   dds_link::CommandDispatch commands({seat_id, manual_levels, max_setpoint_kpa}, passenger,
//                                      [&](const cabin::CommandResult& r) { writer.write(r); },
//                                      log);
//   commands.on_command(agent, command);  // on the io_context's thread
#pragma once

#include <cstddef>
#include <deque>
#include <string>

#include "cabinPubSubTypes.h"
#include "cabin_link/agent_cabin_link.hpp"
#include "dds_link_parts.hpp"
#include "dds_status.hpp"

namespace seat_agent::dds_link {

class CommandDispatch {
 public:
  struct Options {
    std::string seat_id;
    int manual_levels = 10;  // to turn a manual kPa into the agent's level
    double max_setpoint_kpa = 5.5;
  };
  // passenger: set by assign / clear passenger, for the status to report.
  CommandDispatch(Options options, Passenger& passenger, Write<cabin::CommandResult> write,
                  Log log);

  void on_command(AgentPort& agent, const cabin::SeatCommand& c);

 private:
  bool seen_before(const std::string& command_id);
  void run(AgentPort& agent, const cabin::SeatCommand& c);
  void assign_passenger(AgentPort& agent, const cabin::SeatCommand& c);
  void clear_passenger(AgentPort& agent, const cabin::SeatCommand& c);
  void set_mode(AgentPort& agent, const cabin::SeatCommand& c);
  void start_maintenance(AgentPort& agent, const cabin::SeatCommand& c);
  // The agent's note when it did it, its error when not.
  void request(AgentPort& agent, const cabin::SeatCommand& c, const AgentRequest& r);
  void answer(const cabin::SeatCommand& c, bool ok, const std::string& message);

  Options options_;
  Passenger& passenger_;
  Write<cabin::CommandResult> write_;
  Log log_;
  std::deque<std::string> seen_;  // the latest command ids, newest last
};

}  // namespace seat_agent::dds_link
