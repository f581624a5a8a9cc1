// The control socket's requests (docs/seat-agent.md "Control socket"), read and screened without
// the socket or the agent: one JSON object per line, {"cmd": ..., <the command's keys>}, becomes
// an AgentRequest, or the answer line that says what is wrong with it; then the caller's
// permission and the request's deadline decide whether it runs. LocalCabinLink::handle_line
// hands what passes to the agent.
//
//   auto parsed = seat_agent::parse_request_line(line);
//   if (const auto* answer = std::get_if<std::string>(&parsed)) return *answer;
//   const seat_agent::RequestLine& request = std::get<seat_agent::RequestLine>(parsed);
//   if (auto refused = seat_agent::refusal(request, peer, policy, common::wall_clock_ms())) ...
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "cabin_link/agent_cabin_link.hpp"
#include "common/local_control.hpp"

namespace seat_agent {

// A request, or what is wrong with it ("lockout: \"active\" must be true or false").
std::variant<AgentRequest, std::string> parse_request(const nlohmann::json& request);

struct RequestLine {
  nlohmann::json document;  // the whole line: its "id" goes back in the answer, "actor" to the log
  AgentRequest request;
};
// One line (without its newline): the request, or the answer line that refuses it, not being
// JSON or not a request: {"ok":false,"error":...}.
std::variant<RequestLine, std::string> parse_request_line(std::string_view line);

// What a request needs (docs/seat-agent.md "Who may do what").
common::Permission needed_permission(AgentRequest::Kind kind);

// Why a parsed request is answered without running, checked in this order: the caller may not
// (the policy), its "deadline_ms" is not an integer, or it has passed at wall_ms.
struct Refusal {
  std::string answer;   // the response line
  std::string event;    // what the log calls it ("control_forbidden"); empty: not logged
  std::string message;  // the log's message
};
std::optional<Refusal> refusal(const RequestLine& line,
                               const std::optional<common::PeerCredentials>& peer,
                               const common::PermissionPolicy& policy, std::int64_t wall_ms);

}  // namespace seat_agent
