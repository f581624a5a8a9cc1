// cabin-sim's pure parts: cabin scenarios (and their errors), the seated population, the board
// event timelines the report's checks read, and the order statistics it quotes.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "cabin_sim/ack_path.hpp"
#include "cabin_sim/board_events.hpp"
#include "cabin_sim/flight_scenario.hpp"
#include "cabin_sim/population.hpp"
#include "cabin_sim/stats.hpp"

namespace {

using cabin_sim::BoardTimeline;
using cabin_sim::FlightScenario;

std::string parse_error(const std::string& text) {
  try {
    (void)FlightScenario::parse(text, "test.scn");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(FlightScenario, parses_actions_in_time_order_with_arguments_and_keys) {
  const FlightScenario s = FlightScenario::parse(
      "# a comment\n"
      "300 phase taxi_out   # trailing comment\n"
      "0   board over_s=240\n"
      "2400 lockout on reason=turbulence\n"
      "2700 lockout off\n"
      "3000 decompression final_kpa=18.8 tau_s=3\n",
      "t.scn");
  ASSERT_EQ(s.actions.size(), 5U);
  EXPECT_EQ(s.actions[0].name, "board");
  EXPECT_DOUBLE_EQ(s.actions[0].number("over_s", 0), 240.0);
  EXPECT_EQ(s.actions[1].arg, "taxi_out");
  EXPECT_EQ(s.actions[1].line, 2);
  EXPECT_EQ(s.actions[2].text("reason", ""), "turbulence");
  EXPECT_EQ(s.actions[3].arg, "off");
  EXPECT_DOUBLE_EQ(s.actions[4].number("tau_s", 0), 3.0);
  EXPECT_TRUE(s.contains("decompression"));
  EXPECT_FALSE(s.contains("kill_hub"));
  EXPECT_DOUBLE_EQ(s.end_s(), 3000.0);
}

TEST(FlightScenario, a_lockout_without_a_reason_is_a_crew_lockout) {
  const FlightScenario s = FlightScenario::parse("10 lockout on\n", "t.scn");
  EXPECT_EQ(s.actions[0].text("reason", ""), "crew");
}

TEST(FlightScenario, errors_name_the_file_the_line_and_what_is_wrong) {
  EXPECT_EQ(parse_error("0 board\n5 fly_away\n").rfind("test.scn:2: unknown action 'fly_away'", 0),
            0U);
  EXPECT_NE(parse_error("x phase taxi_out\n").find("test.scn:1: 'x' is not a time"),
            std::string::npos);
  EXPECT_NE(parse_error("-5 phase taxi_out\n").find("is not a time in seconds >= 0"),
            std::string::npos);
  EXPECT_NE(parse_error("0 phase orbit\n").find("'orbit' for phase (expected one of: boarding"),
            std::string::npos);
  EXPECT_NE(parse_error("0 phase\n").find("phase needs boarding"), std::string::npos);
  EXPECT_NE(parse_error("0 board speed=3\n").find("unknown key 'speed' for board (keys: over_s)"),
            std::string::npos);
  EXPECT_NE(parse_error("0 board over_s=soon\n").find("over_s='soon' is not a number"),
            std::string::npos);
  EXPECT_NE(parse_error("0 board over_s=nan\n").find("is not a number"), std::string::npos);
  EXPECT_NE(parse_error("0 kill_hub now\n").find("unexpected 'now' for kill_hub"),
            std::string::npos);
  EXPECT_NE(parse_error("0 board over_s=1 over_s=2\n").find("given twice"), std::string::npos);
  EXPECT_NE(parse_error("# nothing\n").find("has no actions"), std::string::npos);
}

TEST(FlightScenario, every_shipped_scenario_parses) {
  int parsed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(CABIN_SCENARIOS)) {
    if (entry.path().extension() != ".scn") continue;
    EXPECT_NO_THROW((void)FlightScenario::load(entry.path().string())) << entry.path();
    ++parsed;
  }
  EXPECT_GE(parsed, 13);
  EXPECT_THROW((void)FlightScenario::load("/nonexistent.scn"), std::runtime_error);
}

TEST(FlightScenario, faults_on_the_wire_are_checked_and_need_hosts) {
  const FlightScenario s = FlightScenario::parse(
      "0 phase cruise\n10 net_loss percent=5\n20 net_cut seat=3 wall_s=30\n"
      "30 net_cut host=hub\n40 lose_node backup\n",
      "t.scn");
  ASSERT_NE(s.needing_hosts(), nullptr);
  EXPECT_EQ(s.needing_hosts()->name, "net_loss");
  EXPECT_EQ(s.actions[2].text("seat", ""), "3");
  EXPECT_EQ(FlightScenario::parse("0 phase cruise\n", "t.scn").needing_hosts(), nullptr);

  EXPECT_NE(parse_error("0 net_loss\n").find("net_loss needs percent= from 0 to 100"),
            std::string::npos);
  EXPECT_NE(parse_error("0 net_loss percent=120\n").find("from 0 to 100"), std::string::npos);
  EXPECT_NE(parse_error("0 net_loss percent=-1\n").find("from 0 to 100"), std::string::npos);
  EXPECT_NE(parse_error("0 net_cut host=galley\n")
                .find("host='galley' for net_cut (expected one of: hub, backup)"),
            std::string::npos);
  EXPECT_NE(parse_error("0 net_cut seat=2 host=hub\n").find("seat= or host=, not both"),
            std::string::npos);
  EXPECT_NE(parse_error("0 net_cut seat=2 wall_s=0\n").find("wall_s= must be above 0"),
            std::string::npos);
  EXPECT_NE(parse_error("0 lose_node hub\n").find("expected one of: backup"), std::string::npos);
}

TEST(Population, seats_rows_of_six_and_is_the_same_for_the_same_seed) {
  const auto a = cabin_sim::plan_cabin(30, 7);
  const auto b = cabin_sim::plan_cabin(30, 7);
  const auto c = cabin_sim::plan_cabin(30, 8);
  ASSERT_EQ(a.size(), 30U);
  EXPECT_EQ(a[0].seat_id, "1A");
  EXPECT_EQ(a[5].seat_id, "1F");
  EXPECT_EQ(a[6].seat_id, "2A");
  EXPECT_EQ(a[29].seat_id, "5F");
  bool differs = false;
  int female = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].passenger, b[i].passenger);
    EXPECT_EQ(a[i].passenger_id, b[i].passenger_id);
    EXPECT_GE(a[i].recline_deg, 100.0);
    EXPECT_LE(a[i].recline_deg, 115.0);
    differs = differs || a[i].passenger != c[i].passenger || a[i].recline_deg != c[i].recline_deg;
    female += a[i].passenger[0] == 'f' ? 1 : 0;
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(a[i].passenger_id, a[j].passenger_id);
  }
  EXPECT_TRUE(differs);
  EXPECT_EQ(female, 15);
  EXPECT_THROW((void)cabin_sim::plan_cabin(0, 1), std::invalid_argument);
  EXPECT_THROW((void)cabin_sim::plan_cabin(201, 1), std::invalid_argument);
}

TEST(Population, seats_are_chosen_by_number_id_or_all_and_unknown_ones_are_refused) {
  const auto plan = cabin_sim::plan_cabin(12, 1);
  EXPECT_EQ(cabin_sim::select_seats(plan, "3"), std::vector<int>{2});
  EXPECT_EQ(cabin_sim::select_seats(plan, "2B"), std::vector<int>{7});
  EXPECT_EQ(cabin_sim::select_seats(plan, "all").size(), 12U);
  try {
    (void)cabin_sim::select_seats(plan, "14C");
    FAIL() << "14C is not in a 12-seat cabin";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("seat '14C' is not in this cabin (1..12"),
              std::string::npos);
  }
  EXPECT_THROW((void)cabin_sim::select_seats(plan, "13"), std::invalid_argument);
}

constexpr const char* kEvents =
    R"({"wall_ms":1000.0,"event":"start","pid":1,"protocol":"v1","rate_hz":25.0,"pty":"/dev/pts/1"}
{"wall_ms":1100.0,"event":"actuators","valves":7,"volts":12,"watchdog_tripped":false}
{"wall_ms":1500.0,"event":"truth","cabin_kpa":78.0,"gauge_kpa":[2.0,2.1],"valves":7,"volts":12,"frames_sent":12,"frames_sent_commanded":10,"occupied":true,"brd_pct":30.5}
{"wall_ms":2000.0,"event":"actuators","valves":0,"volts":0,"watchdog_tripped":false}
{"wall_ms":2500.0,"event":"truth","cabin_kpa":60.0,"gauge_kpa":[2.6,2.4],"valves":0,"volts":0,"frames_sent":37,"frames_sent_commanded":35,"occupied":true,"brd_pct":30.0}
{"wall_ms":2940.0,"event":"cabin_below_threshold","threshold_kpa":55.2,"sampled_wall_ms":2960.0,"kpa":54.1}
{"wall_ms":2981.5,"event":"actuators","valves":24,"volts":0,"watchdog_tripped":false}
{"wall_ms":4000.0,"event":"actuators","valves":7,"volts":9,"watchdog_tripped":false}
{"wall_ms":4100.0,"event":"stop","frames":80,"frames_sent":79,"frames_sent_commanded":77,"commands_applied":70,"commands_rejected":0,"watchdog_trips":0}
{"wall_ms":4200.0,"event":"actuat)";

TEST(Population, a_file_seats_its_passengers_in_cabin_order_and_bad_lines_are_named) {
  auto plan = cabin_sim::plan_cabin(2, 1);
  cabin_sim::seat_passengers(
      plan, "# leg 2\npax-0007 m95 slouched 110\n\npax-0002 f25 upright 100\n", "leg2.txt");
  EXPECT_EQ(plan[0].passenger_id, "pax-0007");
  EXPECT_EQ(plan[0].passenger, "m95");
  EXPECT_EQ(plan[0].posture, "slouched");
  EXPECT_DOUBLE_EQ(plan[0].recline_deg, 110.0);
  EXPECT_EQ(plan[1].passenger_id, "pax-0002");
  const auto error_of = [](const std::string& text) {
    auto p = cabin_sim::plan_cabin(2, 1);
    try {
      cabin_sim::seat_passengers(p, text, "leg2.txt");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("pax-1 m50 upright 100\n"), "leg2.txt: 1 passengers for 2 seats");
  EXPECT_EQ(error_of("pax-1 m50 upright 100\npax-2 x50 upright 100\n"),
            "leg2.txt:2: 'x50' is not a body (f or m and a percentile 1..99)");
  EXPECT_EQ(error_of("pax-1 m50 upright 100\npax-2 m50 upright\n").rfind("leg2.txt:2: expected", 0),
            0U);
  EXPECT_EQ(error_of("pax-1 m50 upright 100\npax-1 f50 upright 100\n"),
            "leg2.txt:2: 'pax-1' is seated twice (at 1A)");
  EXPECT_EQ(error_of("pax-1 m50 upright 100\npax-2 f50 lying 100\n"),
            "leg2.txt:2: 'lying' is not a posture (upright, slouched)");
  EXPECT_EQ(error_of("pax-1 m50 upright 100\npax-2 f50 upright NaN\n"),
            "leg2.txt:2: 'NaN' is not a recline in 90..125 deg");
}

TEST(Population, units_are_installed_by_seat_and_a_unit_is_at_one_seat_only) {
  auto plan = cabin_sim::plan_cabin(3, 1);
  EXPECT_EQ(plan[0].unit_serial, "SIM-1A");
  cabin_sim::install_units(plan, {{"1B", "SU-1042"}});
  EXPECT_EQ(plan[1].unit_serial, "SU-1042");
  EXPECT_EQ(plan[2].unit_serial, "SIM-1C");
  EXPECT_THROW(cabin_sim::install_units(plan, {{"9Z", "SU-1"}}), std::invalid_argument);
  EXPECT_THROW(cabin_sim::install_units(plan, {{"1C", "SU-1042"}}), std::invalid_argument);
  EXPECT_THROW(cabin_sim::install_units(plan, {{"1C", ""}}), std::invalid_argument);
}

TEST(BoardTimeline, reads_the_events_and_counts_a_torn_last_line) {
  const BoardTimeline t = BoardTimeline::parse(kEvents);
  EXPECT_EQ(t.start_wall_ms, 1000.0);
  ASSERT_EQ(t.changes.size(), 4U);
  ASSERT_EQ(t.truth.size(), 2U);
  EXPECT_DOUBLE_EQ(t.truth[1].brd_pct, 30.0);
  ASSERT_EQ(t.crossings.size(), 1U);
  EXPECT_EQ(t.final_frames_sent, 79U);
  EXPECT_EQ(t.final_frames_sent_commanded, 77U);
  EXPECT_EQ(t.malformed_lines, 1);
}

TEST(BoardTimeline, vent_latency_is_from_the_crossing_to_both_vents_open) {
  const BoardTimeline t = BoardTimeline::parse(kEvents);
  ASSERT_TRUE(t.vent_latency_ms(2940.0));
  EXPECT_NEAR(*t.vent_latency_ms(2940.0), 41.5, 1e-9);
  EXPECT_EQ(t.vent_latency_ms(3000.0), 0.0);           // open already
  EXPECT_EQ(t.vent_latency_ms(4050.0), std::nullopt);  // never vented again after this
  const BoardTimeline already = BoardTimeline::parse(
      R"({"wall_ms":10.0,"event":"actuators","valves":24,"volts":0,"watchdog_tripped":false})");
  EXPECT_EQ(already.vent_latency_ms(50.0), 0.0);
}

TEST(BoardTimeline, compressor_runs_inside_a_window_are_found) {
  const BoardTimeline t = BoardTimeline::parse(kEvents);
  EXPECT_TRUE(t.compressor_runs(2100.0, 3900.0).empty());
  const auto late = t.compressor_runs(2100.0, 4050.0);
  ASSERT_EQ(late.size(), 1U);
  EXPECT_DOUBLE_EQ(late[0], 4000.0);
  const auto running = t.compressor_runs(1200.0, 1900.0);  // already running at the start
  ASSERT_EQ(running.size(), 1U);
  EXPECT_DOUBLE_EQ(running[0], 1200.0);
  EXPECT_NEAR(t.max_gauge_rise_kpa(0.0, 5000.0), 0.6, 1e-9);
  EXPECT_EQ(t.at(2500.0).valves, 0);
  EXPECT_DOUBLE_EQ(t.truth_at(2000.0)->cabin_kpa, 78.0);
  EXPECT_FALSE(t.truth_at(900.0));
}

TEST(Stats, nearest_rank_percentiles) {
  EXPECT_FALSE(cabin_sim::summarize({}));
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  const auto s = cabin_sim::summarize(v);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->count, 100U);
  EXPECT_DOUBLE_EQ(s->p50, 50.0);
  EXPECT_DOUBLE_EQ(s->p99, 99.0);
  EXPECT_DOUBLE_EQ(s->max, 100.0);
  EXPECT_DOUBLE_EQ(s->min, 1.0);
  EXPECT_DOUBLE_EQ(s->mean, 50.5);
  EXPECT_DOUBLE_EQ(cabin_sim::summarize({7.0})->p99, 7.0);
}

}  // namespace

TEST(AckPath, reads_an_agents_lockout_ack_line) {
  const auto t = cabin_sim::parse_ack_timing(
      "lockout seq 12 acknowledged: hub_to_seat_ms=2.310 in_seat_ms=0.420 handoff_ms=0.300");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->seq, 12U);
  EXPECT_DOUBLE_EQ(t->hub_to_seat_ms, 2.31);
  EXPECT_DOUBLE_EQ(t->in_seat_ms, 0.42);
  EXPECT_DOUBLE_EQ(t->handoff_ms, 0.3);
}

TEST(AckPath, other_text_and_bad_numbers_are_not_timings) {
  using cabin_sim::parse_ack_timing;
  EXPECT_FALSE(parse_ack_timing("hub lockout not applied: stopping"));
  EXPECT_FALSE(
      parse_ack_timing("lockout seq x acknowledged: hub_to_seat_ms=1 in_seat_ms=1 handoff_ms=0"));
  EXPECT_FALSE(parse_ack_timing("lockout seq 3 acknowledged: hub_to_seat_ms=1"));
  EXPECT_FALSE(parse_ack_timing("lockout seq 3 acknowledged: hub_to_seat_ms=1 in_seat_ms=1"));
  EXPECT_FALSE(
      parse_ack_timing("lockout seq 3 acknowledged: hub_to_seat_ms=nan in_seat_ms=1 handoff_ms=0"));
  // A negative delivery means the clocks are not in step: not a timing to average.
  EXPECT_FALSE(
      parse_ack_timing("lockout seq 3 acknowledged: hub_to_seat_ms=-4 in_seat_ms=1 handoff_ms=0"));
  // The hand-off is a part of the seat's time, never more than all of it.
  EXPECT_FALSE(
      parse_ack_timing("lockout seq 3 acknowledged: hub_to_seat_ms=1 in_seat_ms=1 handoff_ms=2"));
}

TEST(VentPath, reads_an_agents_safe_state_command_line) {
  const auto t = cabin_sim::parse_vent_timing(
      "depressurized: command to the board: frame_read_wall_ms=1797211266355.342 decide_ms=0.098 "
      "write_ms=0.006 queued_writes=1");
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->state, "depressurized");
  EXPECT_DOUBLE_EQ(t->frame_read_wall_ms, 1797211266355.342);
  EXPECT_DOUBLE_EQ(t->decide_ms, 0.098);
  EXPECT_DOUBLE_EQ(t->write_ms, 0.006);
  using cabin_sim::parse_vent_timing;
  EXPECT_FALSE(parse_vent_timing("safety: normal -> depressurized"));
  EXPECT_FALSE(
      parse_vent_timing(": command to the board: frame_read_wall_ms=1 decide_ms=0 "
                        "write_ms=0"));  // no state
  EXPECT_FALSE(parse_vent_timing("stale_data: command to the board: frame_read_wall_ms=1"));
  EXPECT_FALSE(parse_vent_timing(
      "depressurized: command to the board: frame_read_wall_ms=1 decide_ms=-1 write_ms=0"));
  EXPECT_FALSE(parse_vent_timing(
      "depressurized: command to the board: frame_read_wall_ms=inf decide_ms=0 write_ms=0"));
}

TEST(VentPath, the_vent_splits_into_the_frame_the_agent_and_the_way_to_the_board) {
  const cabin_sim::VentTiming agent{"depressurized", 1030.0, 0.25, 0.75};
  const auto v = cabin_sim::split_vent(1000.0, 1045.0, agent);
  EXPECT_DOUBLE_EQ(v.crossing_to_frame_ms, 30.0);
  EXPECT_DOUBLE_EQ(v.in_agent_ms, 1.0);
  EXPECT_DOUBLE_EQ(v.command_to_board_ms, 14.0);
  // The seat's own sensor crossed first: its frame came before the true crossing.
  const auto early = cabin_sim::split_vent(1040.0, 1045.0, agent);
  EXPECT_DOUBLE_EQ(early.crossing_to_frame_ms, 0.0);
  EXPECT_DOUBLE_EQ(early.command_to_board_ms, 14.0);
  EXPECT_DOUBLE_EQ(cabin_sim::split_vent(1000.0, 1030.5, agent).command_to_board_ms, 0.0);
}

TEST(AckPath, the_way_back_is_what_the_hub_measured_less_the_seats_parts) {
  const cabin_sim::AckTiming seat{7, 3.5, 1.25, 0.5};
  const auto a = cabin_sim::split_ack(9.0, seat);
  EXPECT_DOUBLE_EQ(a.hub_to_seat_ms, 3.5);
  EXPECT_DOUBLE_EQ(a.in_seat_ms, 1.25);
  EXPECT_DOUBLE_EQ(a.handoff_ms, 0.5);
  EXPECT_DOUBLE_EQ(a.seat_to_hub_ms, 4.25);
  // The hub stamps in whole ms: a remainder below zero is rounding, not time travel.
  EXPECT_DOUBLE_EQ(cabin_sim::split_ack(4.0, seat).seat_to_hub_ms, 0.0);
}
