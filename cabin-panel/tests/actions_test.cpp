// Actions as control-socket requests, by role.
#include "cabin_panel/actions.hpp"

#include <gtest/gtest.h>

namespace cabin_panel {
namespace {

using nlohmann::json;

json request_of(const std::variant<json, ActionRefusal>& r) {
  if (const auto* refusal = std::get_if<ActionRefusal>(&r)) {
    ADD_FAILURE() << refusal->message;
    return {};
  }
  return std::get<json>(r);
}

ActionRefusal refusal_of(const std::variant<json, ActionRefusal>& r) {
  if (const auto* refusal = std::get_if<ActionRefusal>(&r)) return *refusal;
  ADD_FAILURE() << "not refused: " << std::get<json>(r).dump();
  return {};
}

TEST(Actions, CrewSetsTheLockoutAsItselfWithADeadline) {
  const json r = request_of(control_request_for(
      Action::kLockout, {{"on", true}, {"reason", "turbulence"}}, "", "fa2", Role::kCrew, 123));
  EXPECT_EQ(r, json({{"cmd", "lockout"},
                     {"actor", "panel:fa2"},
                     {"deadline_ms", 123},
                     {"on", true},
                     {"reason", "turbulence"}}));
  const json off =
      request_of(control_request_for(Action::kLockout, {{"on", false}}, "", "fa2", Role::kCrew, 1));
  EXPECT_FALSE(off.contains("reason"));
  const json phase = request_of(
      control_request_for(Action::kPhase, {{"phase", "taxi_out"}}, "", "fa2", Role::kCrew, 1));
  EXPECT_EQ(phase["phase"], "taxi_out");
}

TEST(Actions, AViewerMayDoNothingAndCrewNoMaintenance) {
  ActionRefusal r =
      refusal_of(control_request_for(Action::kLockout, {{"on", false}}, "", "v", Role::kViewer, 1));
  EXPECT_EQ(r.http_status, 403);
  EXPECT_EQ(r.message, "'lockout' needs the crew role; v has viewer");
  r = refusal_of(control_request_for(Action::kReset, json::object(), "12C", "fa2", Role::kCrew, 1));
  EXPECT_EQ(r.http_status, 403);
  EXPECT_EQ(r.error, "forbidden");
}

TEST(Actions, ATechnicianStartsAProcedureOnASeat) {
  const json r = request_of(control_request_for(Action::kMaintain, {{"kind", "zero_check"}}, "12C",
                                                "tech", Role::kMaintenance, 1));
  EXPECT_EQ(r["seat"], "12C");
  EXPECT_EQ(r["kind"], "zero_check");
  EXPECT_EQ(r["actor"], "panel:tech");
  EXPECT_EQ(request_of(control_request_for(Action::kPhase, {{"phase", "cruise"}}, "", "tech",
                                           Role::kMaintenance, 1))["cmd"],
            "phase");  // maintenance includes crew
}

TEST(Actions, BadBodiesAreRefusedNamingTheField) {
  EXPECT_EQ(
      refusal_of(control_request_for(Action::kLockout, {{"on", true}}, "", "fa2", Role::kCrew, 1))
          .message,
      "field 'reason' must be turbulence, emergency or crew");
  EXPECT_EQ(
      refusal_of(control_request_for(Action::kLockout, {{"on", "yes"}}, "", "fa2", Role::kCrew, 1))
          .http_status,
      400);
  EXPECT_EQ(refusal_of(control_request_for(Action::kMaintain, {{"kind", "polish"}}, "12C", "t",
                                           Role::kMaintenance, 1))
                .error,
            "bad_request");
  EXPECT_EQ(refusal_of(control_request_for(Action::kReset, json::object(), "12Z", "t",
                                           Role::kMaintenance, 1))
                .message,
            "'12Z' is not a seat id (row 1..999, letter A..K)");
  EXPECT_EQ(
      refusal_of(control_request_for(Action::kPhase, json::array(), "", "t", Role::kMaintenance, 1))
          .http_status,
      400);
}

TEST(Actions, HubErrorsMapToHttpStatuses) {
  EXPECT_EQ(http_status_for_hub_error("refused"), 409);
  EXPECT_EQ(http_status_for_hub_error("forbidden"), 403);
  EXPECT_EQ(http_status_for_hub_error("unknown_seat"), 404);
  EXPECT_EQ(http_status_for_hub_error("deadline_exceeded"), 503);
  EXPECT_EQ(http_status_for_hub_error("storage"), 502);
}

}  // namespace
}  // namespace cabin_panel
