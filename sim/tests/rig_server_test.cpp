// sim::RigServer: the calibration rig's line protocol on the simulated seat (docs/seat-agent.md
// "Maintenance rig protocol"), in simulated time. Loops are bounded by a step count.
#include "sim/rig_server.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "firmware_bridge/electrical.hpp"

namespace {

std::vector<std::string> send(sim::RigServer& rig, const std::string& text) {
  return rig.receive({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
}

sim::SeatModel empty_seat() {
  sim::SeatConfig config;
  config.passenger.reset();
  return sim::SeatModel(config, 3);
}

// Steps the model until the rig answers (at most max_steps of 40 ms).
std::vector<std::string> step_until_answer(sim::SeatModel& seat, sim::RigServer& rig,
                                           int max_steps = 100) {
  for (int i = 0; i < max_steps; ++i) {
    seat.step(0.04, {});
    if (auto out = rig.poll(); !out.empty()) return out;
  }
  return {};
}

TEST(RigLine, requests_parse_and_bad_ones_say_why) {
  std::string why;
  auto c = sim::parse_rig_line("LOAD UNIFORM 1.57", why);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->kind, sim::RigCommand::Kind::kUniform);
  EXPECT_DOUBLE_EQ(c->load_n, 1.57);
  c = sim::parse_rig_line("LOAD SENSOR 61 5", why);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->sensor_id, 61);
  EXPECT_FALSE(sim::parse_rig_line("LOAD UNIFORM lots", why));
  EXPECT_EQ(why, "bad request: load 'lots' is not a number");
  EXPECT_FALSE(sim::parse_rig_line("LOAD UNIFORM 120", why));
  EXPECT_EQ(why, "load 120.000 N is outside the rig's 0..98.1 N");
  EXPECT_FALSE(sim::parse_rig_line("PRESS", why));
}

TEST(RigServer, a_uniform_load_reaches_every_sensor_and_is_answered_once_reached) {
  sim::SeatModel seat = empty_seat();
  sim::RigServer rig(seat);
  EXPECT_EQ(send(rig, "PING\r\n"), std::vector<std::string>{"OK PING\n"});
  EXPECT_TRUE(send(rig, "LOAD UNIFORM 5\n").empty()) << "answered once the load is there";
  seat.step(0.04, {});
  EXPECT_TRUE(rig.poll().empty()) << "5 N at 20 N/s takes 250 ms";
  EXPECT_EQ(step_until_answer(seat, rig), std::vector<std::string>{"OK LOAD UNIFORM 5.000\n"});
  EXPECT_DOUBLE_EQ(seat.truth().rig_force_n[0], 5.0);
  EXPECT_DOUBLE_EQ(seat.truth().force_n[71], 5.0);
  // The sensors read it: every FSR conducts.
  const sim::RawSample raw = seat.sample();
  for (const std::uint16_t adc : raw.fsr_adc) EXPECT_GT(adc, 50);
  EXPECT_TRUE(send(rig, "LOAD SENSOR 61 2\n").empty());
  EXPECT_EQ(step_until_answer(seat, rig), std::vector<std::string>{"OK LOAD SENSOR 61 2.000\n"});
  EXPECT_DOUBLE_EQ(seat.truth().rig_force_n[60], 2.0);
  EXPECT_DOUBLE_EQ(seat.truth().rig_force_n[0], 0.0);
  EXPECT_TRUE(send(rig, "LOAD NONE\n").empty());
  EXPECT_EQ(step_until_answer(seat, rig), std::vector<std::string>{"OK LOAD NONE\n"});
  EXPECT_EQ(send(rig, "LOAD SENSOR 99 1\n")[0].rfind("ERR no sensor 99", 0), 0U);
}

TEST(RigServer, it_refuses_an_occupied_seat_and_drops_a_load_someone_sits_on) {
  sim::SeatModel seat(sim::SeatConfig{}, 3);  // m50 seated
  sim::RigServer rig(seat);
  EXPECT_EQ(send(rig, "LOAD UNIFORM 1\n"),
            std::vector<std::string>{"ERR seat occupied: the rig loads only an empty seat\n"});
  EXPECT_EQ(send(rig, "LOAD NONE\n"), std::vector<std::string>{});  // releasing is always fine

  sim::SeatModel empty = empty_seat();
  sim::RigServer held(empty);
  send(held, "LOAD UNIFORM 1\n");
  ASSERT_EQ(step_until_answer(empty, held).size(), 1U);
  empty.sit_down(sim::Passenger::preset("f05"), sim::Posture::kUpright);
  EXPECT_EQ(held.poll(), std::vector<std::string>{"ABORT seat occupied: load released\n"});
  EXPECT_FALSE(held.holding_load());
}

}  // namespace
