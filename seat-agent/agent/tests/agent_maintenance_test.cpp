// SeatAgent running maintenance procedures as a pure unit, in simulated time: the frames come
// from sim::CalibrationRig (the thesis §4.2.2.2 rig on the bench mat's own sensors) with the
// pneumatics of an empty, vented seat and a v1 board that mirrors every command; the test plays
// the runtime: it applies each rig request the agent asks for and confirms it once the rig's
// actuator has reached it. Every loop is bounded by a frame count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "agent/agent.hpp"
#include "agent_test_support.hpp"
#include "sim/rig.hpp"

namespace {

using namespace agent_test;
using seat_agent::AgentLinkState;
using seat_agent::MaintenanceKind;
using seat_agent::MaintenanceOutcome;
using seat_agent::RigRequest;
using seat_agent::SeatAgent;

constexpr std::int64_t kPeriodMs = 40;

seat_agent::AgentConfig maintenance_config(bool with_rig) {
  seat_agent::AgentConfig c = test_config(fb::Protocol::kV1);
  c.lockout.initially = seat_agent::InitialLockout::kUnlocked;
  if (with_rig) c.maintenance.rig_device = "/dev/ttyRIG";
  c.maintenance.zero_check.settle_ms = 200;
  c.maintenance.zero_check.measure_ms = 600;
  return c;
}

class RigSeat {
 public:
  explicit RigSeat(seat_agent::AgentConfig config, const mat::MatSpec& unit,
                   sim::FsrParams fsr = {})
      : agent_(config, [this](const seat_agent::AgentEvent& e) { events.push_back(e); }),
        rig_(unit, fsr, /*seed=*/7) {
    agent_.on_link_state(AgentLinkState::kConnected, "test", 0);
  }

  // One frame: from the rig (or a seated back when someone sits), then the runtime's part.
  void frame() {
    t_ms += kPeriodMs;
    Readings r;
    r.status = fb::BoardStatus{applied_.seq, applied_.valves, applied_.compressor_volts, false,
                               !commanded_};
    const fb::BoardFrame board = make_frame(fb::Protocol::kV1, seq_, r);
    fb::BoardFrame f = seated ? board : rig_.step(kPeriodMs / 1000.0);
    if (!seated) {
      f.pressure_adc = board.pressure_adc;
      f.pneumatic_channels = board.pneumatic_channels;
      f.supply_adc = board.supply_adc;
      f.status = board.status;
      f.seq = seq_;
    }
    ++seq_;
    absorb(agent_.on_frame(f, t_ms));
    serve_rig();
    if (auto o = agent_.take_maintenance_outcome()) outcome = std::move(o);
  }
  // Frames until the procedure ends (bounded).
  bool run_until_done(int max_frames) {
    for (int i = 0; i < max_frames && agent_.maintenance_running(); ++i) frame();
    return !agent_.maintenance_running();
  }
  void frames(int n) {
    for (int i = 0; i < n; ++i) frame();
  }

  SeatAgent& agent() { return agent_; }
  sim::CalibrationRig& rig() { return rig_; }
  std::int64_t t_ms = 0;
  bool seated = false;
  bool rig_answers = true;
  std::vector<seat_agent::AgentEvent> events;
  std::optional<MaintenanceOutcome> outcome;
  int rig_requests = 0;

 private:
  void absorb(const std::vector<std::uint8_t>& bytes) {
    if (auto c = decode_command(bytes)) {
      applied_ = *c;
      commanded_ = true;
    }
  }
  // The runtime's part: a new request goes to the rig; its OK comes once the load is there.
  void serve_rig() {
    const std::optional<RigRequest> wanted = agent_.pending_rig_request();
    if (!wanted) return;
    if (!sent_ || !(*sent_ == *wanted)) {
      sent_ = *wanted;
      ++rig_requests;
      switch (wanted->mode) {
        case RigRequest::Mode::kNone:
          rig_.release();
          break;
        case RigRequest::Mode::kUniform:
          rig_.set_uniform_load(wanted->load_n);
          break;
        case RigRequest::Mode::kSensor:
          rig_.set_sensor_load(wanted->sensor_id, wanted->load_n);
          break;
      }
    }
    const int probe = wanted->mode == RigRequest::Mode::kSensor ? wanted->sensor_id : 1;
    const double target = wanted->mode == RigRequest::Mode::kNone ? 0.0 : wanted->load_n;
    if (rig_answers && std::abs(rig_.force_n(probe) - target) < 1e-9) {
      agent_.rig_applied(*wanted, t_ms);
    }
  }

  SeatAgent agent_;
  sim::CalibrationRig rig_;
  std::uint32_t seq_ = 0;
  fb::v1::Command applied_;
  bool commanded_ = false;
  std::optional<RigRequest> sent_;
};

bool has_event(const std::vector<seat_agent::AgentEvent>& events, const std::string& action) {
  return std::any_of(events.begin(), events.end(), [&](const seat_agent::AgentEvent& e) {
    const auto* a = e.field("action");
    return e.name == "maintenance" && a != nullptr && std::get<std::string>(*a) == action;
  });
}

TEST(SeatAgentMaintenance, zero_check_on_an_empty_seat_passes_without_a_rig) {
  RigSeat seat(maintenance_config(false), mat::MatSpec::thesis());
  seat.frames(10);
  ASSERT_EQ(seat.agent().status().safety_state, safety::SafetyState::kNormal);
  const seat_agent::CommandResult r =
      seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms, "local");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(seat.agent().status().maintenance.running);
  EXPECT_FALSE(seat.agent().pending_rig_request()) << "the zero check needs no rig";
  seat.frame();
  // The controller is idle and the air-springs are vented; the supervisor passes that on.
  EXPECT_EQ(seat.agent().status().controller_request.valves, safety::kVentBoth);
  EXPECT_EQ(seat.agent().status().controller_request.compressor_volts, 0);
  ASSERT_TRUE(seat.run_until_done(100));
  ASSERT_TRUE(seat.outcome);
  const seat_agent::MaintenanceRecord& rec = seat.outcome->record;
  EXPECT_EQ(rec.kind, MaintenanceKind::kZeroCheck);
  EXPECT_TRUE(rec.passed) << rec.summary;
  EXPECT_EQ(rec.sensors.size(), 72U);
  EXPECT_GE(rec.duration_ms(), 800.0);
  EXPECT_EQ(seat.outcome->origin, "local");
  EXPECT_FALSE(seat.outcome->calibration);
  EXPECT_EQ(seat.rig_requests, 0);
  const nlohmann::json j = nlohmann::json::parse(rec.to_json_text());
  EXPECT_EQ(j["kind"], "zero_check");
  EXPECT_EQ(j["passed"], true);
  EXPECT_EQ(seat.agent().status().maintenance.records, 1U);
  EXPECT_TRUE(seat.agent().status().maintenance.last_passed);
  EXPECT_TRUE(has_event(seat.events, "finished"));
  // Afterwards the controller runs again.
  seat.frame();
  EXPECT_FALSE(seat.agent().status().maintenance.running);
}

TEST(SeatAgentMaintenance, refused_when_occupied_locked_without_a_rig_or_already_running) {
  RigSeat seat(maintenance_config(false), mat::MatSpec::thesis());
  seat.seated = true;
  seat.frames(10);
  seat_agent::CommandResult r =
      seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("the seat is occupied"), std::string::npos) << r.error;

  seat.seated = false;
  seat.frames(30);
  r = seat.agent().start_maintenance(MaintenanceKind::kNormalization, seat.t_ms);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no rig configured (maintenance.rig_device)"), std::string::npos)
      << r.error;

  seat.agent().set_lockout(true, safety::LockoutReason::kTaxi);
  seat.frames(2);
  r = seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("the lockout is on (taxi)"), std::string::npos) << r.error;
  seat.agent().set_lockout_unknown("test");
  seat.frames(2);
  r = seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms);
  EXPECT_NE(r.error.find("the lockout is unknown"), std::string::npos) << r.error;

  seat.agent().set_lockout(false, safety::LockoutReason::kNone);
  seat.frames(30);  // out of the lockout state (vented and closed)
  r = seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms);
  ASSERT_TRUE(r.ok) << r.error;
  r = seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("is running (started by local)"), std::string::npos) << r.error;
  EXPECT_TRUE(has_event(seat.events, "refused"));
}

TEST(SeatAgentMaintenance, a_lockout_aborts_the_procedure_with_a_failed_record) {
  RigSeat seat(maintenance_config(false), mat::MatSpec::thesis());
  seat.frames(10);
  ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms, "hub").ok);
  seat.frames(5);
  seat.agent().set_lockout(true, safety::LockoutReason::kTurbulence, 3, "hub");
  seat.frame();
  EXPECT_FALSE(seat.agent().maintenance_running());
  ASSERT_TRUE(seat.outcome);
  EXPECT_FALSE(seat.outcome->record.passed);
  EXPECT_EQ(seat.outcome->origin, "hub");
  EXPECT_NE(seat.outcome->record.summary.find("zero_check aborted: lockout on (turbulence)"),
            std::string::npos)
      << seat.outcome->record.summary;
  const nlohmann::json details = nlohmann::json::parse(seat.outcome->record.details_json);
  EXPECT_EQ(details["aborted"], "lockout on (turbulence)");
  EXPECT_TRUE(has_event(seat.events, "aborted"));
}

TEST(SeatAgentMaintenance, someone_sitting_down_or_a_link_loss_aborts_it) {
  RigSeat seat(maintenance_config(false), mat::MatSpec::thesis());
  seat.frames(10);
  ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms).ok);
  seat.frames(3);
  seat.seated = true;
  seat.frame();
  ASSERT_TRUE(seat.outcome);
  EXPECT_NE(seat.outcome->record.summary.find("someone sat down"), std::string::npos)
      << seat.outcome->record.summary;

  seat.seated = false;
  seat.outcome.reset();
  seat.frames(30);
  ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kZeroCheck, seat.t_ms).ok);
  seat.frames(3);
  seat.agent().on_link_state(AgentLinkState::kDisconnected, "read failed", seat.t_ms);
  ASSERT_TRUE(seat.outcome = seat.agent().take_maintenance_outcome());
  EXPECT_NE(seat.outcome->record.summary.find("board link disconnected: read failed"),
            std::string::npos)
      << seat.outcome->record.summary;
}

TEST(SeatAgentMaintenance, normalization_on_the_rig_applies_new_gains) {
  // Another mat unit of the same design: its true gains are off the thesis's by ~15 %.
  const mat::MatSpec unit = sim::make_mat_unit(mat::MatSpec::thesis(), 0.15, 11);
  seat_agent::AgentConfig config = maintenance_config(true);
  config.unit_serial = "SU-2231-0457";
  RigSeat seat(config, unit);
  seat.frames(10);
  const seat_agent::CalibrationSet before = seat.agent().calibration();
  ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kNormalization, seat.t_ms).ok);
  ASSERT_TRUE(seat.agent().pending_rig_request());
  EXPECT_EQ(seat.agent().pending_rig_request()->mode, RigRequest::Mode::kUniform);
  ASSERT_TRUE(seat.run_until_done(1000));
  ASSERT_TRUE(seat.outcome);
  const seat_agent::MaintenanceRecord& rec = seat.outcome->record;
  EXPECT_TRUE(rec.passed) << rec.summary;
  EXPECT_EQ(seat.rig_requests, 3) << "one uniform load per load point";
  ASSERT_TRUE(seat.outcome->calibration);
  EXPECT_EQ(seat.outcome->calibration->id, "normalized seat 12C");
  EXPECT_EQ(seat.outcome->calibration->unit_serial, "SU-2231-0457") << "measured on this unit";
  // Applied to the pipeline: the agent now measures with the new gains.
  EXPECT_EQ(seat.agent().calibration().id, "normalized seat 12C");
  EXPECT_EQ(seat.agent().calibration().load_points_n,
            config.maintenance.normalization.load_points_n);
  // It is the seat's own now: a hub copy (a replaced seat computer's restore) never replaces it.
  EXPECT_EQ(seat.agent().status().calibration.source, seat_agent::CalibrationSource::kMaintenance);
  EXPECT_FALSE(seat.agent().wants_hub_calibration());
  EXPECT_FALSE(
      seat.agent().restore_calibration({"12C-1-1-cal", 1, 0, before.to_json_text()}, seat.t_ms).ok);
  EXPECT_EQ(seat.agent().calibration().id, "normalized seat 12C");
  // What goes to the hub: the set as compact JSON, within cabin.idl's CALIBRATION_JSON_MAX
  // (32768) with room to spare.
  const std::string compact =
      nlohmann::json::parse(seat.outcome->calibration->to_json_text()).dump();
  std::printf("normalized 72-sensor set, 3 load points: %zu bytes of compact JSON (%zu pretty)\n",
              compact.size(), seat.outcome->calibration->to_json_text().size());
  EXPECT_LT(compact.size(), 32768U / 2);
  // The fitted gains follow the unit's true gains, not the thesis default's.
  double moved = 0;
  for (std::size_t i = 0; i < 72; ++i) {
    moved =
        std::max(moved, std::abs(seat.agent().calibration().gain(i, 1) / before.gain(i, 0) - 1.0));
  }
  EXPECT_GT(moved, 0.1);
  // The record fits the hub's 8192-byte details, as valid JSON.
  const std::string bounded = rec.to_json_text_within(8192);
  EXPECT_LE(bounded.size(), 8192U);
  EXPECT_FALSE(nlohmann::json::parse(bounded, nullptr, false).is_discarded());
  const std::string tiny = rec.to_json_text_within(400);
  EXPECT_LE(tiny.size(), 400U);
  EXPECT_FALSE(nlohmann::json::parse(tiny, nullptr, false).is_discarded()) << tiny;
}

TEST(SeatAgentMaintenance, a_rig_that_does_not_answer_leaves_the_procedure_waiting_then_aborted) {
  RigSeat seat(maintenance_config(true), mat::MatSpec::thesis());
  seat.rig_answers = false;
  seat.frames(10);
  ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kPreconditioning, seat.t_ms).ok);
  seat.frames(50);
  // No frame is used until the rig confirms: the procedure waits (the runtime's timeout ends it).
  EXPECT_TRUE(seat.agent().maintenance_running());
  EXPECT_TRUE(seat.agent().status().maintenance.waiting_for_rig);
  ASSERT_TRUE(seat.agent().abort_maintenance("rig not answering on /dev/ttyRIG", seat.t_ms).ok);
  ASSERT_TRUE(seat.outcome = seat.agent().take_maintenance_outcome());
  EXPECT_EQ(seat.outcome->record.kind, MaintenanceKind::kPreconditioning);
  EXPECT_NE(seat.outcome->record.summary.find("rig not answering on /dev/ttyRIG"),
            std::string::npos);
}

TEST(SeatAgentMaintenance, preconditioning_and_recalibration_run_on_the_rig) {
  seat_agent::AgentConfig config = maintenance_config(true);
  {
    RigSeat seat(config, mat::MatSpec::thesis());
    seat.frames(10);
    ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kPreconditioning, seat.t_ms).ok);
    ASSERT_TRUE(seat.run_until_done(3000));
    ASSERT_TRUE(seat.outcome);
    EXPECT_TRUE(seat.outcome->record.passed) << seat.outcome->record.summary;
    EXPECT_EQ(seat.rig_requests, 12);  // 6 cycles high / low
    EXPECT_FALSE(seat.outcome->calibration);
  }
  {
    // Ideal sensors: the fits are exact enough to pass (docs/sensing.md).
    RigSeat seat(config, mat::MatSpec::thesis(), sim::FsrParams{.effects = false});
    seat.frames(10);
    ASSERT_TRUE(seat.agent().start_maintenance(MaintenanceKind::kRecalibration, seat.t_ms).ok);
    ASSERT_TRUE(seat.run_until_done(20000));
    ASSERT_TRUE(seat.outcome);
    EXPECT_TRUE(seat.outcome->record.passed) << seat.outcome->record.summary;
    ASSERT_TRUE(seat.outcome->calibration);
    EXPECT_EQ(seat.agent().calibration().id, "recalibrated seat 12C");
  }
}

}  // namespace
