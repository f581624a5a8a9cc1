// The cabin view, the layout, the alarms and the trend, built from hub status values.
#include "cabin_panel/cabin_view.hpp"

#include <gtest/gtest.h>

#include "cabin_panel/alarm_book.hpp"
#include "cabin_panel/pressure_trend.hpp"
#include "cabin_panel/seat_layout.hpp"

namespace cabin_panel {
namespace {

using nlohmann::json;

json heard(const std::string& seat, const std::string& mode, bool compliant = true) {
  return {{"seat", seat},
          {"heard", true},
          {"mode", mode},
          {"silent", false},
          {"compliant", compliant},
          {"acknowledged", compliant},
          {"faults", json::array()},
          {"latched_faults", json::array()},
          {"drifting", false},
          {"occupied", false},
          {"passenger", ""},
          {"last_heard_ms_ago", 120}};
}

// A hub status as docs/cabin-hub.md describes it: 12A and 12C heard, 14C silent.
json status_with(json seats, bool lockout = false) {
  return {{"hub_time_ms", 1000},
          {"phase", "boarding"},
          {"phase_since_ms", 0},
          {"lockout",
           {{"active", lockout},
            {"reason", lockout ? "turbulence" : ""},
            {"seats", 3},
            {"compliant", 2},
            {"longest_pending_ms", 1624}}},
          {"cabin",
           {{"pressure_valid", true},
            {"pressure_kpa", 77.9},
            {"altitude_ft", 7096.0},
            {"climb_fpm", 0.0},
            {"depressurized", false}}},
          {"alarms", json::array()},
          {"seats", std::move(seats)}};
}

TEST(SeatLayout, RowsAndLettersComeFromTheSeatsAislesFromTheSpec) {
  const SeatLayout l = make_layout({"14C", "12A", "12C", "12D"}, "ABC-DEF");
  EXPECT_EQ(l.rows, (std::vector<int>{12, 14}));
  ASSERT_EQ(l.groups.size(), 2u);
  EXPECT_EQ(l.groups[0], (std::vector<std::string>{"A", "B", "C"}));
  EXPECT_EQ(l.seats, (std::vector<std::string>{"12A", "12C", "12D", "14C"}));
}

TEST(SeatLayout, WithoutASpecTheLettersSplitAtTheMiddleOrThreeFourThree) {
  EXPECT_EQ(make_layout({"1A", "1B", "1C", "1D", "1E", "1F"}).groups.size(), 2u);
  const SeatLayout wide = make_layout({"1A", "1B", "1C", "1D", "1E", "1F", "1G", "1H", "1J", "1K"});
  ASSERT_EQ(wide.groups.size(), 3u);
  EXPECT_EQ(wide.groups[1], (std::vector<std::string>{"D", "E", "F", "G"}));
}

TEST(SeatLayout, ABadSpecOrASeatOutsideItIsRefusedWithTheReason) {
  EXPECT_THROW(make_layout({"1A"}, "AB--C"), LayoutError);
  EXPECT_THROW(make_layout({"1A"}, "ABZ"), LayoutError);
  EXPECT_THROW(make_layout({"1A"}, "AAB"), LayoutError);
  try {
    make_layout({"1K"}, "ABC-DEF");
    FAIL();
  } catch (const LayoutError& e) {
    EXPECT_STREQ(e.what(), "seat 1K: letter K is not in the layout 'ABC-DEF'");
  }
  EXPECT_THROW(make_layout({"0A"}), LayoutError);
}

TEST(CabinView, EverySeatOfTheLayoutIsThereInOrderWithModeAndState) {
  json silent = heard("14C", "auto");
  silent["silent"] = true;
  const json status = status_with(json::array({heard("12A", "locked"), silent}), true);
  const SeatLayout layout = make_layout({"12A", "12C", "14C"}, "ABC");
  const json view = cabin_view(status, layout, json::array());
  ASSERT_EQ(view["seats"].size(), 3u);
  EXPECT_EQ(view["seats"][0]["seat"], "12A");
  EXPECT_EQ(view["seats"][0]["mode"], "locked");
  EXPECT_EQ(view["seats"][0]["state"], "ok");
  EXPECT_EQ(view["seats"][0]["row"], 12);
  EXPECT_EQ(view["seats"][0]["letter"], "A");
  EXPECT_EQ(view["seats"][1]["mode"], "unknown");  // 12C: in the layout, not in the hub
  EXPECT_EQ(view["seats"][2]["state"], "silent");
  EXPECT_FALSE(view["seats"][0].contains("last_heard_ms_ago"));  // an age is no change
  EXPECT_EQ(view["phase"], "boarding");
  EXPECT_EQ(view["lockout"]["compliant"], 2);
  EXPECT_EQ(view["cabin"]["altitude_ft"], 7096.0);
  EXPECT_TRUE(view["hub"]["reachable"]);
}

TEST(CabinView, TheStateMarksTheFirstThingThatApplies) {
  json s = heard("1A", "auto", false);
  EXPECT_EQ(seat_state(s, true), "pending");
  EXPECT_EQ(seat_state(s, false), "ok");
  s["drifting"] = true;
  EXPECT_EQ(seat_state(s, true), "drifting");
  s["latched_faults"] = json::array({"air_spring"});
  EXPECT_EQ(seat_state(s, true), "fault");
  s["silent"] = true;
  EXPECT_EQ(seat_state(s, true), "silent");
  EXPECT_EQ(seat_state({{"seat", "1A"}, {"heard", false}}, true), "unheard");
}

TEST(CabinView, TheSameStatusAtAnotherAgeGivesTheSameView) {
  json a = heard("1A", "auto");
  json b = a;
  b["last_heard_ms_ago"] = 900;
  const SeatLayout layout = make_layout({"1A"});
  EXPECT_EQ(cabin_view(status_with(json::array({a})), layout, json::array()),
            cabin_view(status_with(json::array({b})), layout, json::array()));
}

TEST(CabinView, UnreachableShowsTheLayoutUnknownAndWhy) {
  const json view = unreachable_view("not running", make_layout({"1A", "1B"}), json::array());
  EXPECT_FALSE(view["hub"]["reachable"]);
  EXPECT_EQ(view["hub"]["error"], "not running");
  EXPECT_EQ(view["seats"][1]["mode"], "unknown");
}

TEST(CabinView, SeatDetailHasTheHubsFieldsOrNothing) {
  const json status = status_with(json::array({heard("12A", "auto")}));
  const auto d = seat_detail(status, "12A");
  ASSERT_TRUE(d);
  EXPECT_EQ((*d)["last_heard_ms_ago"], 120);
  EXPECT_EQ((*d)["state"], "ok");
  EXPECT_FALSE(seat_detail(status, "99K"));
}

TEST(AlarmBook, AnAlarmStaysUntilAcknowledgedAfterItsCauseHasGone) {
  AlarmBook book;
  json silent = heard("14C", "auto");
  silent["silent"] = true;
  book.update(status_with(json::array({silent})), 1000);
  ASSERT_EQ(book.alarms().size(), 1u);
  const std::string id = book.alarms()[0].id;
  EXPECT_EQ(id, "silent-14C-1");
  EXPECT_EQ(book.alarms()[0].kind, "silent");
  book.update(status_with(json::array({heard("14C", "auto")})), 2000);  // heard again
  ASSERT_EQ(book.alarms().size(), 1u);                                  // still shown, now cleared
  EXPECT_FALSE(book.alarms()[0].active);
  EXPECT_EQ(book.alarms()[0].cleared_ms, 2000);
  EXPECT_EQ(book.acknowledge(id, "fa2", 3000), AckResult::kAcknowledged);
  EXPECT_TRUE(book.alarms().empty());
  EXPECT_EQ(book.acknowledge(id, "fa2", 3000), AckResult::kUnknown);
}

TEST(AlarmBook, AcknowledgedWhileActiveItStaysMarkedUntilTheCauseGoes) {
  AlarmBook book;
  json status = status_with(json::array());
  status["cabin"]["depressurized"] = true;
  status["cabin"]["depressurization_cause"] = "level";
  book.update(status, 1000);
  ASSERT_EQ(book.alarms().size(), 1u);
  EXPECT_EQ(book.alarms()[0].text, "cabin depressurization (level)");
  EXPECT_EQ(book.acknowledge("depressurization-1", "fa2", 1500), AckResult::kAcknowledged);
  EXPECT_EQ(book.acknowledge("depressurization-1", "fa2", 1600), AckResult::kAlready);
  book.update(status, 2000);
  ASSERT_EQ(book.alarms().size(), 1u);
  EXPECT_TRUE(book.alarms()[0].acknowledged);
  EXPECT_EQ(book.alarms()[0].acknowledged_by, "fa2");
  status["cabin"]["depressurized"] = false;
  book.update(status, 3000);
  EXPECT_TRUE(book.alarms().empty());
  status["cabin"]["depressurized"] = true;  // a new episode
  book.update(status, 4000);
  ASSERT_EQ(book.alarms().size(), 1u);
  EXPECT_EQ(book.alarms()[0].id, "depressurization-2");
}

TEST(AlarmBook, AFlappingSeatIsOneEpisodeUntilSomeoneLooks) {
  AlarmBook book;
  json drifting = heard("3B", "auto");
  drifting["drifting"] = true;
  for (int i = 0; i < 5; ++i) {
    book.update(status_with(json::array({drifting})), 1000 * i);
    book.update(status_with(json::array({heard("3B", "auto")})), 1000 * i + 500);
  }
  ASSERT_EQ(book.alarms().size(), 1u);
  EXPECT_EQ(book.alarms()[0].id, "drift-3B-1");
}

TEST(AlarmBook, HubAlarmsAndAnUnreachableHub) {
  AlarmBook book;
  json status = status_with(json::array());
  status["alarms"] = json::array({{{"alarm", "storage"}, {"cause", "disk full"}}});
  book.update(status, 1000);
  book.hub_unreachable("not running", 2000);
  ASSERT_EQ(book.alarms().size(), 2u);
  EXPECT_TRUE(book.alarms()[0].active);  // what the hub last said stays as it was
  EXPECT_EQ(book.alarms()[1].kind, "hub_unreachable");
  book.update(status_with(json::array()), 3000);  // back, storage fine
  EXPECT_FALSE(book.alarms()[0].active);
  EXPECT_FALSE(book.alarms()[1].active);
}

TEST(PressureTrend, OneSampleAPeriodThirtyMinutesKept) {
  PressureTrend trend({.span_ms = 30 * 60 * 1000, .sample_period_ms = 5000});
  const json cabin = {{"pressure_valid", true},
                      {"pressure_kpa", 80.0},
                      {"altitude_ft", 6000.0},
                      {"climb_fpm", 10.0}};
  EXPECT_TRUE(trend.add(0, cabin));
  EXPECT_FALSE(trend.add(4999, cabin));  // within the period
  EXPECT_TRUE(trend.add(5000, cabin));
  EXPECT_FALSE(trend.add(10'000, {{"pressure_valid", false}}));
  for (std::int64_t t = 10'000; t <= 40 * 60 * 1000; t += 5000) trend.add(t, cabin);
  EXPECT_EQ(trend.size(), 361u);  // 30 min / 5 s, both ends
  EXPECT_EQ(trend.to_json()[0][0], 10 * 60 * 1000);
  EXPECT_EQ(trend.to_json()[0][2], 6000.0);
}

}  // namespace
}  // namespace cabin_panel
