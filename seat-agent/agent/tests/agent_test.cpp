// SeatAgent as a pure unit: hand-made board frames, a fake clock in milliseconds, the bytes it
// returns decoded as the board would. Timelines read top to bottom, 40 ms per frame (25 Hz).
#include "agent/agent.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "agent_test_support.hpp"
#include "firmware_bridge/thesis_protocol.hpp"

namespace {

using namespace agent_test;
using safety::SafetyState;
using seat_agent::AgentLinkState;
using seat_agent::ControlMode;
using seat_agent::SeatAgent;

constexpr std::int64_t kPeriodMs = 40;
constexpr std::uint8_t kFillBoth = safety::kInlet | safety::kFill[0] | safety::kFill[1];

// A seat whose v1 board mirrors every command it gets into the next frame's status (a mock
// board, as ros2_control's generic_system mirrors commands into states).
class Seat {
 public:
  explicit Seat(fb::Protocol protocol = fb::Protocol::kV1)
      : protocol_(protocol), agent_(test_config(protocol), [this](const seat_agent::AgentEvent& e) {
          events.push_back(e);
        }) {
    agent_.on_link_state(AgentLinkState::kConnected, "test", 0);
  }

  // One frame at the next period; returns what the agent sent.
  std::vector<std::uint8_t> frame() {
    t_ms += kPeriodMs;
    Readings r = readings;
    if (protocol_ == fb::Protocol::kV1) {
      r.status =
          fb::BoardStatus{applied.seq, applied.valves, applied.compressor_volts, false, !commanded};
    }
    last_bytes = agent_.on_frame(make_frame(protocol_, seq_++, r), t_ms);
    absorb(last_bytes);
    return last_bytes;
  }
  void frames(int n) {
    for (int i = 0; i < n; ++i) frame();
  }
  std::vector<std::uint8_t> tick(std::int64_t dt_ms) {
    t_ms += dt_ms;
    auto bytes = agent_.on_tick(t_ms);
    absorb(bytes);
    return bytes;
  }
  std::vector<std::uint8_t> step_now(std::int64_t dt_ms) {
    t_ms += dt_ms;
    auto bytes = agent_.step_now(t_ms);
    absorb(bytes);
    return bytes;
  }
  fb::v1::Command command() const { return *decode_command(last_bytes); }
  SeatAgent& agent() { return agent_; }
  seat_agent::AgentStatus status() const { return agent_.status(); }

  Readings readings;
  std::int64_t t_ms = 0;
  std::vector<seat_agent::AgentEvent> events;
  std::vector<std::uint8_t> last_bytes;
  fb::v1::Command applied;
  bool commanded = false;

 private:
  void absorb(const std::vector<std::uint8_t>& bytes) {
    if (protocol_ != fb::Protocol::kV1 || bytes.empty()) return;
    last_bytes = bytes;
    if (auto c = decode_command(bytes)) {
      applied = *c;
      commanded = true;
    }
  }
  fb::Protocol protocol_;
  SeatAgent agent_;
  std::uint32_t seq_ = 0;
};

// Lockout off, manual level 6 (3.3 kPa set-points), until the controller runs the compressor.
void unlock_and_fill(Seat& seat) {
  ASSERT_TRUE(seat.agent().set_lockout(false, safety::LockoutReason::kNone).ok);
  ASSERT_TRUE(seat.agent().set_mode(ControlMode::kManual, 6).ok);
  for (int i = 0; i < 50 && seat.command().compressor_volts == 0; ++i) seat.frame();
  ASSERT_EQ(seat.status().safety_state, SafetyState::kNormal);
  ASSERT_GT(seat.command().compressor_volts, 0);
}

TEST(SeatAgent, starts_locked_with_no_lockout_known_and_sends_compressor_off) {
  Seat seat;
  for (int i = 0; i < 25; ++i) {
    seat.frame();
    const fb::v1::Command c = seat.command();
    EXPECT_EQ(c.compressor_volts, 0);
    EXPECT_EQ(c.valves & (safety::kFill[0] | safety::kFill[1]), 0);
    EXPECT_EQ(c.watchdog_ms, 250);
  }
  const auto s = seat.status();
  EXPECT_EQ(s.safety_state, SafetyState::kLockout);
  EXPECT_NE(safety::fault_names(s.faults).find("lockout_unknown"), std::string::npos);
  EXPECT_FALSE(s.acked_lockout_seq.has_value());
  EXPECT_EQ(s.frames, 25u);
}

TEST(SeatAgent, commands_carry_an_incrementing_sequence_number) {
  Seat seat;
  seat.frame();
  const std::uint16_t first = seat.command().seq;
  seat.frame();
  EXPECT_EQ(seat.command().seq, static_cast<std::uint16_t>(first + 1));
  seat.frame();
  EXPECT_EQ(seat.status().command_seq, static_cast<std::uint16_t>(first + 2));
}

TEST(SeatAgent, local_lockout_off_then_manual_level_lets_the_request_pass) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  const fb::v1::Command c = seat.command();
  EXPECT_EQ(c.valves & kFillBoth, kFillBoth);
  EXPECT_EQ(seat.status().mode, ControlMode::kManual);
  EXPECT_EQ(seat.status().manual_level, 6);
  EXPECT_EQ(seat.status().command.compressor_volts, c.compressor_volts);
}

TEST(SeatAgent, lockout_on_stops_the_compressor_in_the_very_next_command_then_reports_compliance) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  seat.readings.gauge_kpa = {2.0, 2.0};
  seat.frame();
  ASSERT_TRUE(seat.agent().set_lockout(true, safety::LockoutReason::kTurbulence, 7).ok);
  seat.frame();
  EXPECT_EQ(seat.command().compressor_volts, 0);
  EXPECT_EQ(seat.command().valves, safety::kVentBoth);  // vent to the take-off/landing state
  EXPECT_EQ(seat.status().safety_state, SafetyState::kLockout);
  EXPECT_EQ(seat.status().acked_lockout_seq, 7u);
  EXPECT_FALSE(seat.status().lockout_compliant);  // still 2 kPa in the air-springs
  seat.readings.gauge_kpa = {0.0, 0.0};
  seat.frame();
  EXPECT_TRUE(seat.status().lockout_compliant);
  EXPECT_EQ(seat.command().valves, 0);  // empty: hold closed
}

TEST(SeatAgent, step_now_applies_a_lockout_between_frames_and_acknowledges_it) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  ASSERT_TRUE(seat.agent().set_lockout(true, safety::LockoutReason::kTakeoff, 9).ok);
  const auto bytes = seat.step_now(3);  // 3 ms after the frame, not a period later
  ASSERT_FALSE(bytes.empty());
  EXPECT_EQ(seat.command().compressor_volts, 0);
  EXPECT_EQ(seat.command().valves & kFillBoth, 0);
  EXPECT_EQ(seat.status().acked_lockout_seq, 9u);
  EXPECT_EQ(seat.status().command.compressor_volts, 0);  // what the hub's ack reports
}

TEST(SeatAgentThesis, step_now_sends_nothing_between_lines_and_reports_the_compressor_as_running) {
  Seat seat(fb::Protocol::kThesis);
  seat.frame();
  seat.agent().set_lockout(false, safety::LockoutReason::kNone);
  seat.agent().set_mode(ControlMode::kManual, 8);
  for (int i = 0; i < 50 && seat.status().command.compressor_volts == 0; ++i) seat.frame();
  ASSERT_GT(seat.status().command.compressor_volts, 0);
  seat.agent().set_lockout(true, safety::LockoutReason::kTakeoff, 4);
  EXPECT_TRUE(seat.step_now(3).empty());  // the sketch reads two bytes per line it prints
  EXPECT_GT(seat.status().command.compressor_volts, 0);  // "11" is still what the board runs
  const auto bytes = seat.frame();
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "00");
  EXPECT_EQ(seat.status().command.compressor_volts, 0);
}

TEST(SeatAgent, stale_frames_close_the_valves_and_stop_the_compressor) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  // No frame for 300 ms; the timer ticks every 10 ms.
  for (int i = 0; i < 30; ++i) seat.tick(10);
  const fb::v1::Command c = seat.command();
  EXPECT_EQ(c.valves, 0);
  EXPECT_EQ(c.compressor_volts, 0);
  const auto s = seat.status();
  EXPECT_EQ(s.safety_state, SafetyState::kStaleData);
  EXPECT_NE(safety::fault_names(s.faults).find("stale_mat"), std::string::npos);
  EXPECT_EQ(s.last_frame_age_ms, 300);
}

TEST(SeatAgent, a_tick_between_timely_frames_sends_nothing_extra) {
  Seat seat;
  seat.frame();
  EXPECT_TRUE(seat.tick(20).empty());   // half a period after the frame
  EXPECT_FALSE(seat.tick(40).empty());  // 1.5 periods without a frame: a step of its own
}

TEST(SeatAgent, disconnected_link_gets_no_bytes_from_ticks) {
  Seat seat;
  seat.agent().on_link_state(AgentLinkState::kDisconnected, "unplugged", 0);
  EXPECT_TRUE(seat.tick(100).empty());
  EXPECT_EQ(seat.status().link, AgentLinkState::kDisconnected);
}

TEST(SeatAgent, overvoltage_in_a_v1_frame_turns_everything_off_latched_until_reset) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  seat.readings.supply_volts = 25.0;
  seat.frame();
  EXPECT_EQ(seat.command().valves, 0);
  EXPECT_EQ(seat.command().compressor_volts, 0);
  EXPECT_EQ(seat.status().safety_state, SafetyState::kOvervoltage);
  seat.readings.supply_volts = 20.0;
  seat.frames(10);
  EXPECT_EQ(seat.status().safety_state, SafetyState::kOvervoltage);  // latched
  EXPECT_EQ(seat.command().compressor_volts, 0);
  ASSERT_TRUE(seat.agent().reset().ok);
  seat.frame();
  EXPECT_EQ(seat.status().safety_state, SafetyState::kNormal);
}

TEST(SeatAgent, cabin_below_55_2_kpa_vents_and_latches) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  seat.readings.cabin_kpa = 50.0;
  seat.frame();
  EXPECT_EQ(seat.status().safety_state, SafetyState::kDepressurized);
  EXPECT_EQ(seat.command().valves, safety::kVentBoth);
  EXPECT_EQ(seat.command().compressor_volts, 0);
}

TEST(SeatAgent, over_pressure_vents_that_air_spring) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  seat.readings.gauge_kpa = {6.5,
                             0.0};  // air-spring 2 below its set-point: the controller fills it
  seat.frame();
  const fb::v1::Command c = seat.command();
  EXPECT_NE(c.valves & safety::kVent[0], 0);
  EXPECT_EQ(c.valves & safety::kFill[0], 0);
  EXPECT_EQ(c.valves & safety::kVent[1], 0);
}

TEST(SeatAgent, emergency_stop_vents_until_reset) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  seat.agent().emergency_stop();
  seat.frame();
  EXPECT_EQ(seat.status().safety_state, SafetyState::kEmergencyStop);
  EXPECT_EQ(seat.command().valves, safety::kVentBoth);
  seat.frames(5);
  EXPECT_EQ(seat.status().safety_state, SafetyState::kEmergencyStop);
  seat.agent().reset();
  seat.frame();
  EXPECT_EQ(seat.status().safety_state, SafetyState::kNormal);
}

TEST(SeatAgent, every_safety_event_is_logged_with_its_cause) {
  Seat seat;
  seat.frames(3);
  unlock_and_fill(seat);
  for (int i = 0; i < 30; ++i) seat.tick(10);
  int safety_events = 0;
  for (const auto& e : seat.events) {
    if (e.name != "safety") continue;
    ++safety_events;
    const auto* cause = e.field("cause");
    ASSERT_NE(cause, nullptr);
    EXPECT_FALSE(std::get<std::string>(*cause).empty());
    EXPECT_NE(e.field("from"), nullptr);
    EXPECT_NE(e.field("to"), nullptr);
  }
  EXPECT_GE(safety_events, 2);  // lockout -> normal, normal -> stale_data
}

TEST(SeatAgent, manual_level_outside_the_range_is_refused) {
  Seat seat;
  const auto r = seat.agent().set_mode(ControlMode::kManual, 11);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "level 11 is outside 0..10");
}

TEST(SeatAgent, clean_stop_sends_the_safe_command_until_the_board_shows_it) {
  Seat seat;
  seat.frames(5);
  unlock_and_fill(seat);
  const auto bytes = seat.agent().begin_stop(seat.t_ms);
  const auto c = decode_command(bytes);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->valves, 0);
  EXPECT_EQ(c->compressor_volts, 0);
  EXPECT_FALSE(seat.agent().stop_confirmed());
  seat.applied = *c;                  // the board applies it; its next frame says so
  EXPECT_TRUE(seat.frame().empty());  // nothing after it: the board shows the last command sent
  EXPECT_TRUE(seat.agent().stop_confirmed());
  EXPECT_EQ(seat.status().command_seq, c->seq);
  EXPECT_EQ(seat.status().command.valves, 0);
  EXPECT_EQ(seat.status().command.compressor_volts, 0);
}

TEST(SeatAgentThesis, command_bytes_follow_the_decision) {
  Seat seat(fb::Protocol::kThesis);
  auto& agent = seat.agent();
  const auto text = [&](const safety::ActuatorCommand& c) {
    const auto b = agent.encode(c);
    return std::string(b.begin(), b.end());
  };
  EXPECT_EQ(text({}), "00");
  EXPECT_EQ(text({safety::kVentBoth, 0}), "01");
  EXPECT_EQ(text({safety::kVent[1], 0}), "01");
  EXPECT_EQ(text({kFillBoth, 9}), "11");
  // The thesis link cannot fill one air-spring while venting the other: vent wins.
  EXPECT_EQ(
      text({static_cast<std::uint8_t>(safety::kInlet | safety::kFill[0] | safety::kVent[1]), 9}),
      "01");
  EXPECT_EQ(text({kFillBoth, 0}), "00");  // valves open without the pump move no air
}

TEST(SeatAgentThesis, sends_two_bytes_per_line_and_nothing_on_ticks) {
  Seat seat(fb::Protocol::kThesis);
  const auto bytes = seat.frame();
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "00");  // locked, air-springs empty
  EXPECT_TRUE(seat.tick(200).empty());
  seat.agent().set_lockout(false, safety::LockoutReason::kNone);
  seat.agent().set_mode(ControlMode::kManual, 8);
  std::string sent;
  for (int i = 0; i < 50 && sent != "11"; ++i) {
    const auto b = seat.frame();
    sent.assign(b.begin(), b.end());
  }
  EXPECT_EQ(sent, "11");
  EXPECT_FALSE(seat.status().supply_volts.has_value());  // thesis boards have no supply monitor
  EXPECT_FALSE(seat.status().board.has_value());
}

TEST(SeatAgentThesis, clean_stop_is_confirmed_one_line_after_the_00) {
  Seat seat(fb::Protocol::kThesis);
  seat.frames(3);
  EXPECT_TRUE(seat.agent().begin_stop(seat.t_ms).empty());  // only after a line end
  const auto b = seat.frame();
  EXPECT_EQ(std::string(b.begin(), b.end()), "00");
  EXPECT_FALSE(seat.agent().stop_confirmed());
  seat.frame();
  EXPECT_TRUE(seat.agent().stop_confirmed());
}

TEST(SeatAgent, pneumatics_come_from_the_frame_as_gauge_over_cabin) {
  Seat seat;
  seat.readings.gauge_kpa = {1.0, 2.0};
  seat.frame();
  const auto s = seat.status();
  // One ADC count of the MPXHZ6130A on 5 V is about 0.125 kPa.
  EXPECT_NEAR(s.cabin_kpa, 101.325, 0.13);
  EXPECT_NEAR(s.gauge_kpa[0], 1.0, 0.26);
  EXPECT_NEAR(s.gauge_kpa[1], 2.0, 0.26);
  ASSERT_TRUE(s.supply_volts.has_value());
  EXPECT_NEAR(*s.supply_volts, 20.0, 0.1);
  EXPECT_TRUE(s.has_contact);
  EXPECT_GT(s.peak_kpa, 0.0);
}

}  // namespace

// ---- Calibration at start-up: the hub's stored set (docs/seat-agent.md) -----------------------

namespace {

using seat_agent::CalibrationSet;
using seat_agent::CalibrationSource;
using seat_agent::StoredCalibration;

// The thesis set with every gain doubled, as the hub would have stored it for seat 12C.
StoredCalibration hub_set(double gain_factor = 2.0) {
  CalibrationSet cal = CalibrationSet::from_mat(mat::MatSpec::thesis());
  cal.id = "normalized seat 12C";
  for (double& g : cal.gains) g *= gain_factor;
  return {"12C-1700000000000-4-cal", 3, 1'700'000'000'000, cal.to_json_text()};
}

const seat_agent::AgentEvent* last_event(const std::vector<seat_agent::AgentEvent>& events,
                                         const std::string& name) {
  for (auto it = events.rbegin(); it != events.rend(); ++it) {
    if (it->name == name) return &*it;
  }
  return nullptr;
}

TEST(SeatAgentCalibration, on_the_factory_default_the_hubs_set_is_applied_and_reported) {
  Seat seat;
  seat.agent().set_lockout(false, safety::LockoutReason::kNone);
  seat.frames(5);
  EXPECT_EQ(seat.status().calibration.source, CalibrationSource::kFactory);
  EXPECT_EQ(seat.status().calibration.id, "thesis-default");
  EXPECT_TRUE(seat.agent().wants_hub_calibration());
  const double force_before = seat.status().total_force_n;
  ASSERT_GT(force_before, 0.0);

  const seat_agent::CommandResult r = seat.agent().restore_calibration(hub_set(), seat.t_ms);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_NE(r.note.find("hub version 3"), std::string::npos) << r.note;
  const seat_agent::CalibrationStatus c = seat.status().calibration;
  EXPECT_EQ(c.source, CalibrationSource::kHub);
  EXPECT_EQ(c.id, "normalized seat 12C");
  EXPECT_EQ(c.set_id, "12C-1700000000000-4-cal");
  EXPECT_EQ(c.hub_version, 3U);
  EXPECT_EQ(c.created_ms, 1'700'000'000'000);
  EXPECT_FALSE(seat.agent().wants_hub_calibration());
  // The pipeline measures with it from the next frame: doubled gains, about twice the force.
  seat.frames(2);
  EXPECT_NEAR(seat.status().total_force_n / force_before, 2.0, 0.05);
  const seat_agent::AgentEvent* e = last_event(seat.events, "calibration");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(std::get<std::string>(*e->field("action")), "restored");

  // Once it has a set, a later (or repeated) hub copy changes nothing.
  const seat_agent::CommandResult again = seat.agent().restore_calibration(hub_set(3.0), seat.t_ms);
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.error.find("the seat has its own calibration (hub)"), std::string::npos)
      << again.error;
  EXPECT_DOUBLE_EQ(seat.agent().calibration().gains[0],
                   2.0 * CalibrationSet::from_mat(mat::MatSpec::thesis()).gains[0]);
}

TEST(SeatAgentCalibration, a_seat_with_its_own_calibration_file_never_takes_the_hubs_copy) {
  seat_agent::AgentConfig config = test_config(fb::Protocol::kV1);
  CalibrationSet own = CalibrationSet::from_mat(config.mat);
  own.id = "bench set 12C";
  config.calibration = own;
  SeatAgent agent(config);
  EXPECT_EQ(agent.status().calibration.source, CalibrationSource::kFile);
  EXPECT_FALSE(agent.wants_hub_calibration());
  const seat_agent::CommandResult r = agent.restore_calibration(hub_set(), 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("own calibration (file)"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("the seat keeps 'bench set 12C'"), std::string::npos) << r.error;
  EXPECT_EQ(agent.calibration().id, "bench set 12C");
}

TEST(SeatAgentCalibration, a_set_measured_on_another_unit_is_refused) {
  seat_agent::AgentConfig config = test_config(fb::Protocol::kV1);
  config.unit_serial = "SU-2231-0457";
  const auto stamped = [](const std::string& unit) {
    StoredCalibration set = hub_set();
    CalibrationSet cal = CalibrationSet::from_json_text(set.json_text, "t");
    cal.unit_serial = unit;
    set.json_text = cal.to_json_text();
    return set;
  };
  SeatAgent agent(config);
  const seat_agent::CommandResult r = agent.restore_calibration(stamped("SU-2231-0999"), 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("it was measured on unit SU-2231-0999, this seat is unit SU-2231-0457"),
            std::string::npos)
      << r.error;
  EXPECT_EQ(agent.calibration().id, "thesis-default");
  // Its own unit's set goes in, and so would one that names no unit (made before units were named).
  EXPECT_TRUE(agent.restore_calibration(stamped("SU-2231-0457"), 0).ok);
  SeatAgent unnamed_set(config);
  EXPECT_TRUE(unnamed_set.restore_calibration(hub_set(), 0).ok);
}

TEST(SeatAgentCalibration, a_malformed_or_foreign_set_is_refused_and_the_factory_default_stays) {
  Seat seat;
  seat.frames(2);
  StoredCalibration bad = hub_set();
  const auto expect_refused = [&](const StoredCalibration& set, const std::string& why) {
    const seat_agent::CommandResult r = seat.agent().restore_calibration(set, seat.t_ms);
    EXPECT_FALSE(r.ok) << why;
    EXPECT_NE(r.error.find(why), std::string::npos) << r.error;
    EXPECT_NE(r.error.find("the seat keeps 'thesis-default'"), std::string::npos) << r.error;
    EXPECT_EQ(seat.status().calibration.source, CalibrationSource::kFactory);
    EXPECT_EQ(seat.agent().calibration().id, "thesis-default");
    const seat_agent::AgentEvent* e = last_event(seat.events, "calibration");
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(e->level, seat_agent::EventLevel::kWarn);
    EXPECT_EQ(std::get<std::string>(*e->field("action")), "refused");
  };
  bad.json_text = "{\"format\": \"seat-calibration\", \"vers";
  expect_refused(bad, "not valid JSON");
  // A NaN gain: printed as null, refused by the parser.
  CalibrationSet nan_gain = CalibrationSet::from_mat(mat::MatSpec::thesis());
  nan_gain.gains[5] = std::nan("");
  bad.json_text = nan_gain.to_json_text();
  expect_refused(bad, "field 'gains' has the wrong type (array)");
  CalibrationSet negative = CalibrationSet::from_mat(mat::MatSpec::thesis());
  negative.gains[5] = -1.0;
  bad.json_text = negative.to_json_text();
  expect_refused(bad, "sensor 6: gains must be finite and > 0");
  // Another mat: a different sensor count, or the same count under another name.
  CalibrationSet small = CalibrationSet::from_mat(mat::MatSpec::thesis());
  small.curve_of_sensor.resize(10);
  small.gains.resize(10);
  bad.json_text = small.to_json_text();
  expect_refused(bad, "has 10 sensors but mat '" + mat::MatSpec::thesis().name + "' has 72");
  CalibrationSet renamed = CalibrationSet::from_mat(mat::MatSpec::thesis());
  renamed.mat_name = "other-mat";
  bad.json_text = renamed.to_json_text();
  expect_refused(bad, "it belongs to mat 'other-mat'");
  // And a good one still goes in afterwards.
  EXPECT_TRUE(seat.agent().restore_calibration(hub_set(), seat.t_ms).ok);
}

}  // namespace
