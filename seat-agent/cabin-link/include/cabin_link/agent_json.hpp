// The agent's status and the control protocol as JSON (docs/seat-agent.md "Control socket"):
// one request object per line, one response object per line.
//
//   std::variant<AgentRequest, std::string> r = seat_agent::parse_request(json::parse(line));
//   nlohmann::ordered_json out = seat_agent::reply_to_json(port.handle(request, "local"));
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "agent/agent.hpp"
#include "cabin_link/agent_cabin_link.hpp"

namespace seat_agent {

nlohmann::ordered_json status_to_json(const AgentStatus& status, const RecordingInfo& recording);
// A request, or what is wrong with it ("lockout: \"active\" must be true or false").
std::variant<AgentRequest, std::string> parse_request(const nlohmann::json& request);
nlohmann::ordered_json reply_to_json(const AgentReply& reply);

}  // namespace seat_agent
