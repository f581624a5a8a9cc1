// SeatAgent and the sensors that can lie: what sensing and the pneumatics board report reaches
// the supervisor's faults, with hand-made frames and a fake clock.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "agent/agent.hpp"
#include "agent_test_support.hpp"

namespace {

using namespace agent_test;
using safety::SafetyState;
using seat_agent::AgentLinkState;
using seat_agent::SeatAgent;

seat_agent::AgentConfig unlocked_config() {
  seat_agent::AgentConfig config = test_config(fb::Protocol::kV1);
  config.lockout.initially = seat_agent::InitialLockout::kUnlocked;
  return config;
}

// Frames every 40 ms from `from` to `to`, each changed by `edit`, from a board that applies every
// command (its echo follows); returns the last command.
template <typename Edit>
std::vector<std::uint8_t> feed(SeatAgent& agent, std::uint32_t& seq, std::int64_t from,
                               std::int64_t to, Edit edit) {
  std::vector<std::uint8_t> bytes;
  for (std::int64_t t = from; t <= to; t += 40) {
    Readings r;
    if (const auto c = decode_command(bytes)) {
      r.status = fb::BoardStatus{};
      r.status->applied_command_seq = c->seq;
      r.status->valves = c->valves;
      r.status->compressor_volts = c->compressor_volts;
    }
    fb::BoardFrame f = make_frame(fb::Protocol::kV1, seq++, r);
    edit(f);
    bytes = agent.on_frame(f, t);
  }
  return bytes;
}

void keep(fb::BoardFrame&) {}

}  // namespace

TEST(SeatAgentSensorFaults, a_shorted_cell_for_a_second_raises_the_mat_fault_and_clears_after) {
  SeatAgent agent(unlocked_config());
  agent.on_link_state(AgentLinkState::kConnected, "test", 0);
  std::uint32_t seq = 1;
  const auto shorted = [](fb::BoardFrame& f) {
    (*f.fsr_adc)[10] = 1023;  // full scale: R_fsr near 0
    f.conductance_us[10] = static_cast<float>(fb::conductance_us_from_adc(1023));
  };
  feed(agent, seq, 0, 400, shorted);
  EXPECT_FALSE(agent.decision().faults & safety::kFaultMatSensor);  // one glitch is no fault
  feed(agent, seq, 440, 1200, shorted);
  EXPECT_TRUE(agent.decision().faults & safety::kFaultMatSensor);
  EXPECT_EQ(agent.decision().state, SafetyState::kNormal);  // the cell is excluded, no more
  feed(agent, seq, 1240, 2400, keep);
  EXPECT_FALSE(agent.decision().faults & safety::kFaultMatSensor);
}

TEST(SeatAgentSensorFaults, an_absent_calibration_file_raises_the_calibration_fault) {
  seat_agent::AgentConfig config = unlocked_config();
  config.calibration_file = "/nonexistent/seat.calibration.json";
  config.calibration_file_absent = true;  // the loader's finding: the factory default in use
  SeatAgent agent(config);
  agent.on_link_state(AgentLinkState::kConnected, "test", 0);
  std::uint32_t seq = 1;
  feed(agent, seq, 0, 80, keep);
  EXPECT_TRUE(agent.decision().faults & safety::kFaultCalibration);
  EXPECT_EQ(agent.decision().state, SafetyState::kNormal);

  SeatAgent own(unlocked_config());  // no file configured: the factory default is what was asked
  own.on_link_state(AgentLinkState::kConnected, "test", 0);
  seq = 1;
  feed(own, seq, 0, 80, keep);
  EXPECT_FALSE(own.decision().faults & safety::kFaultCalibration);
}

TEST(SeatAgentSensorFaults, a_broken_cabin_sensor_line_latches_no_depressurization_and_vents) {
  SeatAgent agent(unlocked_config());
  agent.on_link_state(AgentLinkState::kConnected, "test", 0);
  std::uint32_t seq = 1;
  feed(agent, seq, 0, 80, keep);
  const auto bytes = feed(agent, seq, 120, 200, [](fb::BoardFrame& f) { f.pressure_adc[0] = 0; });
  EXPECT_FALSE(agent.decision().faults & safety::kFaultDepressurization);
  EXPECT_TRUE(agent.decision().faults & safety::kFaultCabinSensorRange);
  EXPECT_EQ(agent.decision().state, SafetyState::kFaultSafe);
  const auto command = decode_command(bytes);
  ASSERT_TRUE(command);
  EXPECT_EQ(command->valves, safety::kVentBoth);
  EXPECT_EQ(command->compressor_volts, 0);
}

TEST(SeatAgentSensorFaults, stale_pneumatics_while_the_hub_reports_a_decompression_vent) {
  SeatAgent agent(unlocked_config());
  agent.on_link_state(AgentLinkState::kConnected, "test", 0);
  std::uint32_t seq = 1;
  feed(agent, seq, 0, 80, keep);
  // The board goes on sending mat frames but no pneumatic channels: stale after 200 ms.
  const auto no_pneumatics = [](fb::BoardFrame& f) { f.pneumatic_channels = 0; };
  feed(agent, seq, 120, 480, no_pneumatics);
  EXPECT_EQ(agent.decision().state, SafetyState::kStaleData);
  agent.set_hub_depressurized(true);
  const auto bytes = feed(agent, seq, 520, 520, no_pneumatics);
  EXPECT_EQ(agent.decision().state, SafetyState::kDepressurized);
  EXPECT_TRUE(agent.decision().faults & safety::kFaultStalePneumatics);  // still reported
  const auto command = decode_command(bytes);
  ASSERT_TRUE(command);
  EXPECT_EQ(command->valves, safety::kVentBoth);
  EXPECT_EQ(command->compressor_volts, 0);
}
