// The agent's status and its replies as JSON (docs/seat-agent.md "Control socket", "Status"):
// one response object per line; the requests are read in agent_request.hpp.
//
//   nlohmann::ordered_json out = seat_agent::reply_to_json(port.handle(request, "local"));
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "agent/agent.hpp"
#include "cabin_link/agent_cabin_link.hpp"

namespace seat_agent {

nlohmann::ordered_json status_to_json(const AgentStatus& status, const RecordingInfo& recording);
nlohmann::ordered_json reply_to_json(const AgentReply& reply);

}  // namespace seat_agent
