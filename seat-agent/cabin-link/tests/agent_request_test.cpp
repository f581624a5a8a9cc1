// The control socket's requests read and screened (cabin_link/agent_request.hpp), without the
// socket or the agent.
#include "cabin_link/agent_request.hpp"

#include <gtest/gtest.h>

#include <string>
#include <variant>

namespace {

using seat_agent::AgentRequest;

// The request the line is read as; fails the test if it is refused.
AgentRequest accepted(const std::string& line) {
  const auto parsed = seat_agent::parse_request_line(line);
  if (const auto* answer = std::get_if<std::string>(&parsed)) {
    ADD_FAILURE() << line << " refused: " << *answer;
    return {};
  }
  return std::get<seat_agent::RequestLine>(parsed).request;
}

// The answer that refuses the line; empty (and the test fails) if it is accepted.
std::string refused(const std::string& line) {
  const auto parsed = seat_agent::parse_request_line(line);
  const auto* answer = std::get_if<std::string>(&parsed);
  EXPECT_NE(answer, nullptr) << line << " accepted";
  return answer != nullptr ? *answer : std::string();
}

TEST(AgentRequest, numbers_too_large_for_their_field_are_refused_not_cut_to_fit) {
  // Cut to fit, 2^32 + 7 would be seq 7 and 2^32 + 4 level 4.
  EXPECT_EQ(
      refused(R"({"cmd":"lockout","active":true,"seq":4294967303})"),
      R"({"ok":false,"error":"lockout: \"seq\" must be a whole number from 0 to 4294967295, got 4294967303"})");
  EXPECT_EQ(
      refused(R"({"cmd":"level","level":4294967300})"),
      R"({"ok":false,"error":"level: \"level\" must be a whole number from 0 to 2147483647, got 4294967300"})");
  refused(R"({"cmd":"mode","mode":"manual","level":18446744073709551615})");
  refused(R"({"cmd":"lockout","active":true,"seq":-1})");
  refused(R"({"cmd":"lockout","active":true,"seq":7.5})");

  EXPECT_EQ(accepted(R"({"cmd":"lockout","active":true,"seq":4294967295})").seq, 4294967295U);
  EXPECT_EQ(accepted(R"({"cmd":"lockout","active":false,"seq":-0})").seq, 0U);
  EXPECT_EQ(accepted(R"({"cmd":"level","level":2147483647})").level, 2147483647);
  EXPECT_EQ(accepted(R"({"cmd":"mode","mode":"manual","level":4})").level, 4);
}

TEST(AgentRequest, a_bad_maintenance_kind_is_answered_with_the_names_it_takes) {
  EXPECT_EQ(accepted(R"({"cmd":"maintain","kind":"zero_check"})").maintenance,
            seat_agent::MaintenanceKind::kZeroCheck);
  // "zero" is not a kind: the answer must not offer it.
  const std::string answer = refused(R"({"cmd":"maintain","kind":"zero"})");
  EXPECT_NE(answer.find("must be zero_check, precondition, normalize or recalibrate"),
            std::string::npos)
      << answer;
}

}  // namespace
