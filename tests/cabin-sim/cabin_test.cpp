// The simulated cabin end to end (docs/cabin-sim.md): cabin-sim as a process, on the shipped
// scenario files, with a few seats; each test reads cabin-sim's JSON report and asserts what
// the crew and the technicians rely on. cabin-sim starts and stops the hub, the agents and the
// board simulators itself (by PID; PR_SET_PDEATHSIG if it dies), each test on its own DDS
// domain. Figures (latencies, venting times) are printed, never asserted: that is the system
// benchmark's job (scripts/cabin-bench.sh).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cabin_run_support.hpp"
#include "https_client.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

using namespace cabin_test;

bool any_transition(const json& seat, const std::string& to, const std::string& cause_part) {
  for (const json& t : seat["safety"]) {
    if ((to.empty() || t.value("to", "") == to) &&
        t.value("cause", "").find(cause_part) != std::string::npos) {
      return true;
    }
  }
  return false;
}

void print_figures(const char* what, const CabinRun& r) {
  if (!r.report.is_object()) return;
  std::printf("[ %s ] lockout ack (all seats) %s ms, compliance %s ms, vent %s ms, frames %s\n",
              what, r.report["lockout_ack_ms"].dump().c_str(),
              r.report["lockout_compliance_ms"].dump().c_str(), r.report["vent_ms"].dump().c_str(),
              r.report["frames"].dump().c_str());
}

// A fault scenario on a few seats at 90x: a few minutes of wall time at most.
CabinRun scenario_at_90x(const std::string& name, int seats, int domain_offset) {
  return cabin_sim(
      {"--seats", std::to_string(seats), "--speed", "90", "--scenario", scenario(name.c_str())},
      domain_offset, std::chrono::seconds(240));
}

TEST(Cabin, NormalFlightLocksComfortsLearnsAndLosesNothing) {
  // The embedded default scenario, as the README's main job runs it.
  const CabinRun r = cabin_sim({"--seats", "4", "--speed", "60"}, 13, std::chrono::seconds(360));
  expect_cabin_sound(r);
  for (const char* name : {"profiles_applied", "learned_settings_stored", "no_frame_lost"}) {
    expect_check(r, name);
  }
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  // Not vacuous: lockouts were long enough for every seat to reach its take-off state.
  EXPECT_GE(r.report["checks"]["lockouts_compliant"].value("judged_lockouts", 0), 2) << explain(r);
  EXPECT_GE(r.report["lockout_ack_ms"].value("count", 0), 7) << explain(r);
  // Every seat's acknowledgement of every change is explained by that seat's log: the way there,
  // the seat's own part, the way back.
  const json& path = r.report["lockout_ack_path_ms"];
  ASSERT_TRUE(path["in_seat"].is_object()) << explain(r);
  EXPECT_EQ(path["hub_to_seat"].value("count", 0),
            r.report["lockout_ack_ms_per_seat"].value("count", -1))
      << path.dump();
  EXPECT_GE(path["hub_to_seat"].value("min", -1.0), 0.0) << path.dump();
  EXPECT_GT(path["in_seat"].value("min", -1.0), 0.0) << path.dump();
  EXPECT_GT(r.report["frames"].value("processed", 0), 10000) << explain(r);
  ASSERT_TRUE(r.report["brd_reduction_pct"].is_object()) << explain(r);
  EXPECT_EQ(r.report["database"].value("profiles_learned", 0), 4) << explain(r);
  print_figures("normal flight", r);
}

TEST(Cabin, RapidDecompressionVentsEverySeatAndTheHubBroadcastsIt) {
  const CabinRun r = scenario_at_90x("decompression", 4, 14);
  expect_cabin_sound(r);
  expect_check(r, "vented_after_decompression");
  ASSERT_TRUE(r.report["vent_ms"].is_object()) << explain(r);
  EXPECT_EQ(r.report["vent_ms"].value("seats", 0), 4) << explain(r);
  bool emergency = false;
  for (const json& l : r.report["lockouts"]) emergency = emergency || l["reason"] == "emergency";
  EXPECT_TRUE(emergency) << "the hub orders an emergency lockout\n" << explain(r);
  // Every seat that vented after its crossing has its agent's part of it in the report.
  int vented_after = 0;
  for (const json& seat : r.report["per_seat"]) {
    EXPECT_TRUE(any_transition(seat, "depressurized", "")) << seat.dump();
    if (seat.value("vent_ms", 0.0) > 0) {
      ++vented_after;
      EXPECT_TRUE(seat.contains("vent_path_ms")) << seat.dump();
    }
  }
  const json& in_agent = r.report["vent_path_ms"]["in_agent"];
  EXPECT_EQ(in_agent.is_object() ? in_agent.value("count", -1) : 0, vented_after) << explain(r);
  print_figures("decompression", r);
}

TEST(Cabin, ADriftingCabinSensorIsAFindingAndTheCabinPressureStaysRight) {
  const CabinRun r = scenario_at_90x("cabin-sensor-drift", 4, 15);
  expect_cabin_sound(r);
  expect_check(r, "drift_reported");
  ASSERT_TRUE(r.report.contains("hub_final")) << explain(r);
  EXPECT_NEAR(r.report["hub_final"]["cabin"].value("pressure_kpa", 0.0), 77.9, 1.0) << explain(r);
  EXPECT_FALSE(r.report["hub_final"]["cabin"].value("depressurized", true)) << explain(r);
}

TEST(Cabin, AnUnpluggedBoardMakesItsSeatSafeAndItRecoversWhenPluggedBack) {
  const CabinRun r = scenario_at_90x("board-unplug", 3, 16);
  expect_cabin_sound(r);
  const json& seat = r.report["per_seat"][1];
  ASSERT_EQ(seat["seat"], "1B");
  EXPECT_TRUE(any_transition(seat, "stale_data", "")) << seat.dump();
  // Plugged back in: fresh data again, and the seat follows the lockout off.
  EXPECT_TRUE(any_transition(seat, "", "fresh again")) << seat.dump();
  print_figures("board unplugged", r);
}

TEST(Cabin, AHubKilledMidFlightGetsTheRecordMadeWhileItWasDownExactlyOnce) {
  const CabinRun r = scenario_at_90x("hub-restart", 3, 17);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report["database"].contains("records")) << explain(r);
  EXPECT_GE(r.report["database"]["records"].value("fault", 0), 1) << explain(r);
  // While the hub was silent every seat held itself locked.
  for (const json& seat : r.report["per_seat"]) {
    EXPECT_TRUE(any_transition(seat, "", "lockout state unknown")) << seat.dump();
  }
  for (const json& e : r.report["events"]) {
    EXPECT_EQ(e["what"].get<std::string>().find("went back"), std::string::npos) << e.dump();
  }
}

TEST(Cabin, ASeatAgentKilledAndRestartedGetsTheLockoutAndItsPassengerBack) {
  const CabinRun r = scenario_at_90x("agent-restart", 3, 18);
  expect_cabin_sound(r);
  expect_check(r, "profiles_applied");
  EXPECT_EQ(r.report["per_seat"][1].value("agent_starts", 0), 2) << explain(r);
}

TEST(Cabin, CtrlCStopsEveryProcessItStartedAndStillReports) {
  const std::string dir = test_support::unique_tmp_path("cabin-test-int");
  const std::string report = dir + ".report.json";
  json r;
  {
    // Not --quiet: its progress says when the flight has started.
    ChildProcess child({CABIN_SIM, "--seats", "2", "--domain",
                        std::to_string(proto_test::test_domain(26)), "--work-dir", dir, "--report",
                        report});
    // Until the flight has started (the hub is up and both seats are heard), at most 60 s.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (child.running() && std::chrono::steady_clock::now() < deadline &&
           child.output().find("flight starts") == std::string::npos) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    ASSERT_TRUE(child.running()) << child.output();
    std::this_thread::sleep_for(std::chrono::seconds(3));
    child.signal(SIGINT);
    const auto stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (child.running() && std::chrono::steady_clock::now() < stop_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_FALSE(child.running()) << "cabin-sim did not stop on SIGINT\n" << child.output();
    std::ifstream in(report);
    r = json::parse(in, nullptr, false);
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::filesystem::remove(report, ignored);
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["checks"]["no_process_left"].value("passed", false)) << r["checks"].dump();
  bool stopped = false;
  for (const json& e : r["events"]) {
    stopped = stopped || e["what"].get<std::string>().find("stopped by a signal") == 0;
  }
  EXPECT_TRUE(stopped) << r["events"].dump(1);
}

// cabin-sim --panel: the panel's URL in panel.json answers, its demo crew login logs in, and
// the seats' own pressure maps reach the seat detail through the secured cabin (crew-1).
TEST(Cabin, ThePanelBesideTheCabinAnswersAtTheUrlItsPanelJsonNames) {
  const std::string dir = test_support::unique_tmp_path("cabin-test-panel");
  const std::string report = dir + ".report.json";
  json panel;
  json detail;
  int login_status = 0;
  int cabin_status = 0;
  json r;
  {
    ChildProcess child({CABIN_SIM, "--seats", "2", "--domain",
                        std::to_string(proto_test::test_domain(27)), "--work-dir", dir, "--report",
                        report, "--panel", "127.0.0.1:0", "--quiet"});
    ASSERT_TRUE(test_support::wait_until(
        [&] {
          std::ifstream in(dir + "/panel.json");
          panel = json::parse(in, nullptr, false);
          return panel.is_object() || !child.running();
        },
        std::chrono::seconds(60), std::chrono::milliseconds(200)))
        << child.output();
    ASSERT_TRUE(panel.is_object()) << child.output();
    const std::string url = panel.value("url", "");
    ASSERT_EQ(url.rfind("https://127.0.0.1:", 0), 0U) << panel.dump();
    const auto port = static_cast<std::uint16_t>(std::stoi(url.substr(url.rfind(':') + 1)));
    const std::string cert = panel.value("certificate", "");
    const panel_test::Reply login =
        panel_test::Https(port, cert)
            .request("POST", "/login",
                     json{{"user", panel["user"]}, {"password", panel["password"]}}.dump());
    login_status = login.status;
    const std::string set_cookie =
        login.headers.count("Set-Cookie") ? login.headers.at("Set-Cookie") : "";
    const std::string cookie = set_cookie.substr(0, set_cookie.find(';'));
    cabin_status =
        panel_test::Https(port, cert).request("GET", "/api/cabin", "", {{"Cookie", cookie}}).status;
    // The seat's map: once the hub knows the seat and the panel has read a map (1 a second).
    test_support::wait_until(
        [&] {
          const panel_test::Reply d =
              panel_test::Https(port, cert)
                  .request("GET", "/api/seats/1A", "", {{"Cookie", cookie}});
          detail = d.json();
          return d.status == 200 && detail.contains("pressure_map");
        },
        std::chrono::seconds(60), std::chrono::milliseconds(500));
    child.signal(SIGINT);
    const auto stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (child.running() && std::chrono::steady_clock::now() < stop_deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    EXPECT_FALSE(child.running()) << child.output();
    std::ifstream in(report);
    r = json::parse(in, nullptr, false);
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::filesystem::remove(report, ignored);
  EXPECT_EQ(panel.value("user", ""), "demo-crew");
  EXPECT_EQ(panel.value("role", ""), "crew");
  EXPECT_GE(panel.value("password", "").size(), 12U);
  EXPECT_EQ(login_status, 200);
  EXPECT_EQ(cabin_status, 200);
  EXPECT_TRUE(detail.contains("pressure_map")) << detail.dump();
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["checks"]["no_process_left"].value("passed", false)) << r["checks"].dump();
}

TEST(Cabin, AMaintenanceCampaignRecalibratesEverySeatWithOneRecordEach) {
  const CabinRun r =
      cabin_sim({"--seats", "2", "--speed", "60", "--scenario", scenario("maintenance-campaign")},
                19, std::chrono::seconds(360));
  expect_cabin_sound(r);
  expect_check(r, "maintenance_zero_check");
  expect_check(r, "maintenance_recalibrate");
  EXPECT_EQ(r.report["database"]["records"].value("recalibrate", 0), 2) << explain(r);
  EXPECT_EQ(r.report["database"]["records"].value("zero_check", 0), 2) << explain(r);
  EXPECT_EQ(r.exit_code, 0) << explain(r);
}

}  // namespace
