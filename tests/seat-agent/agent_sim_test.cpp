// seat-agent against the physics-backed seat-board-sim on a pseudo-terminal, in real time.
//
// 1. Closed loop, both protocols: a passenger sits down, the automatic controller searches and
//    converges (holding), the passenger reclines, the controller searches again and reconverges.
// 2. Each safety rule, by injecting its event in the simulator (scenario file) or the process
//    (SIGSTOP, SIGUSR1, control socket), and checking the commands that reach the board.
//
// How "within one control period" is measured: an agent_sim::WireTap (agent_sim_support.hpp) sits
// between the two processes on a second pty and time-stamps every frame it forwards to the agent
// and every command it forwards to the board (steady_clock, sub-millisecond). For each rule the
// latency is from the first forwarded frame that shows the event's effect (as the agent decodes
// it: cabin below 55.2 kPa, supply above 23 V, air-spring above its limit, or for stale data the
// last frame before the board went quiet) to the first command that is safe. The bound is one
// control period (40 ms at 25 Hz: the agent answers every frame, so the command after the frame
// that shows the effect must already be safe) plus kSchedulingMargin for process scheduling on
// a loaded two-core CI machine. Requests over the control socket are timed from the response.
//
// Every wait is bounded, children are stopped by PID, temporary files are removed.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "agent_sim_support.hpp"
#include "test_support/agent_socket.hpp"
#include "test_support/child_process.hpp"

namespace {

using namespace std::chrono_literals;
using agent_sim::Clock;
using agent_sim::ms_between;
using agent_sim::TapCommand;
using agent_sim::TapFrame;
using agent_test::ask;
using agent_test::status_of;
using nlohmann::json;
using test_support::ChildProcess;
namespace fb = firmware_bridge;

constexpr double kPeriodMs = 40.0;          // 25 Hz
constexpr double kSchedulingMargin = 40.0;  // ms: process wake-ups on a shared CI machine
constexpr double kStaleAfterMs = 200.0;     // the agent's default stale_after_ms
constexpr double kReactionBoundMs = kPeriodMs + kSchedulingMargin;

// SEAT_AGENT_BIN / SEAT_BOARD_SIM_BIN in the environment run the test against other builds.
std::string binary(const char* variable, const char* built) {
  const char* value = std::getenv(variable);
  return value != nullptr && *value != '\0' ? value : built;
}

using test_support::wait_until;

std::string str(const json& j, const char* a, const char* b) {
  if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_string()) return "";
  return j[a][b].get<std::string>();
}

double num(const json& j, const char* a, const char* b, double fallback = -1) {
  if (!j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number())
    return fallback;
  return j[a][b].get<double>();
}

struct Options {
  std::string protocol = "v1";
  std::string scenario;          // scenario file text; empty: none
  json config = json::object();  // the agent's config file
  bool tap = true;               // a WireTap between the processes
  bool empty_seat = false;
};

// Removes its files when it goes, also when the constructor that filled it throws.
struct TempFiles {
  std::vector<std::string> paths;
  ~TempFiles() {
    for (const auto& path : paths) std::remove(path.c_str());
  }
};

// seat-board-sim with the m50 passenger at 100 deg (physics), a wire tap, and seat-agent.
struct SimSeat {
  explicit SimSeat(Options o)
      : options(std::move(o)),
        protocol(options.protocol == "v1" ? fb::Protocol::kV1 : fb::Protocol::kThesis),
        sim_link(test_support::unique_tmp_path("agent-sim-pty")),
        agent_link(test_support::unique_tmp_path("agent-sim-tap")),
        socket(test_support::unique_tmp_path("agent-sim") + ".sock"),
        status_file(test_support::unique_tmp_path("agent-sim") + ".status.json"),
        config_file(test_support::unique_tmp_path("agent-sim-config") + ".json"),
        scenario_file(test_support::unique_tmp_path("agent-sim-scenario") + ".scn") {
    files.paths = {status_file, status_file + ".tmp", socket, config_file, scenario_file};
    std::vector<std::string> sim_argv{binary("SEAT_BOARD_SIM_BIN", SEAT_BOARD_SIM),
                                      "--protocol",
                                      options.protocol,
                                      "--pty-link",
                                      sim_link,
                                      "--rate",
                                      "25",
                                      "--seed",
                                      "7",
                                      "--passenger",
                                      "m50",
                                      "--recline",
                                      "100"};
    if (options.protocol == "thesis") sim_argv.insert(sim_argv.end(), {"--baud", "115200"});
    if (options.empty_seat) sim_argv.emplace_back("--empty");
    if (!options.scenario.empty()) {
      std::ofstream(scenario_file) << options.scenario;
      sim_argv.insert(sim_argv.end(), {"--scenario", scenario_file});
    }
    std::ofstream(config_file) << options.config.dump(2);
    sim = std::make_unique<ChildProcess>(sim_argv);
    started = Clock::now();
    if (!test_support::wait_for_path(sim_link, 5s)) {
      ADD_FAILURE() << "no pty from seat-board-sim: " << sim->output();
      return;
    }
    if (options.tap) tap = std::make_unique<agent_sim::WireTap>(protocol, sim_link, agent_link);
    std::vector<std::string> agent_argv{binary("SEAT_AGENT_BIN", SEAT_AGENT),
                                        "--seat-id",
                                        "12C",
                                        "--device",
                                        options.tap ? agent_link : sim_link,
                                        "--protocol",
                                        options.protocol,
                                        "--config",
                                        config_file,
                                        "--control-socket",
                                        socket,
                                        "--status-file",
                                        status_file};
    if (options.protocol == "thesis") agent_argv.insert(agent_argv.end(), {"--baud", "115200"});
    agent = std::make_unique<ChildProcess>(agent_argv);
    if (!test_support::wait_for_path(socket, 5s))
      ADD_FAILURE() << "no control socket: " << agent->output();
  }
  ~SimSeat() {
    if (agent) agent->stop();
    tap.reset();
    if (sim) sim->stop();
  }
  // Seconds since seat-board-sim started (its scenario clock, within a few ms).
  double sim_s() const { return ms_between(started, Clock::now()) / 1000.0; }
  void wait_for_sim_s(double t) const {
    const double left = t - sim_s();
    if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
  }
  bool frames_flowing(std::chrono::milliseconds limit = 8s) {
    return wait_until(
        [&] {
          const json s = status_of(socket);
          return str(s, "link", "state") == "connected" && num(s, "frames", "processed", 0) >= 10;
        },
        limit);
  }
  json request(const json& r) {
    const json reply = ask(socket, r);
    EXPECT_EQ(reply.value("ok", false), true) << r.dump() << " -> " << reply.dump();
    return reply;
  }
  // Lockout released locally and manual mode at this level: the board is being told to fill.
  void fill_manually(int level) {
    request({{"cmd", "lockout"}, {"active", false}});
    request({{"cmd", "mode"}, {"mode", "manual"}, {"level", level}});
  }
  std::string diagnostics() {
    std::ostringstream out;
    out << "status: " << status_of(socket).dump() << "\nagent log (tail):\n";
    const std::string log = agent ? agent->output() : "";
    out << log.substr(log.size() > 4000 ? log.size() - 4000 : 0) << "\nsim log:\n"
        << (sim ? sim->output() : "");
    return out.str();
  }

  TempFiles files;  // first: destroyed last, after the children have stopped
  Options options;
  fb::Protocol protocol;
  std::string sim_link, agent_link, socket, status_file, config_file, scenario_file;
  std::unique_ptr<ChildProcess> sim, agent;
  std::unique_ptr<agent_sim::WireTap> tap;
  Clock::time_point started;
};

bool is_off(const TapCommand& c) { return c.valves == 0 && c.volts == 0; }
bool fills(const TapCommand& c) { return c.volts > 0 && (c.valves & agent_sim::kInlet) != 0; }
bool vents_both(const TapCommand& c) {
  return c.volts == 0 && (c.valves & agent_sim::kVentBoth) == agent_sim::kVentBoth &&
         (c.valves & agent_sim::kFillBits) == 0;
}

// The first command from `from` on that breaks pred; nullopt if all keep it.
std::optional<TapCommand> first_breaking(const std::vector<TapCommand>& commands,
                                         Clock::time_point from,
                                         const std::function<bool(const TapCommand&)>& pred) {
  for (const auto& c : commands)
    if (c.t >= from && !pred(c)) return c;
  return std::nullopt;
}

std::string describe(const std::vector<TapCommand>& commands, Clock::time_point from,
                     std::size_t max = 12) {
  std::ostringstream out;
  std::size_t n = 0;
  for (const auto& c : commands) {
    if (c.t < from) continue;
    if (n++ >= max) break;
    out << "  +" << ms_between(from, c.t) << " ms valves=" << int(c.valves)
        << " volts=" << int(c.volts) << "\n";
  }
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// 1. Closed loop: sits down, converges, reclines, reconverges.
//
// Real time: the search sweeps the set-point up at 1.2 kPa/s and the pump needs ~17 s to bring
// the upper air-spring toward 6 kPa, so one search takes ~15-20 s (m50 at 100 deg: holding at
// t ~ 19 s of simulator time). The default max_setpoint_kpa (5.5) is kept: lowering it ends the
// sweep before the pressures have followed the set-point, and the search then settles on the
// near-empty air-springs it had scored (BRD% not lower). The whole test takes ~60 s of wall time.

struct ClosedLoopRun {
  double first_brd = -1;
  double converged_brd = -1;
  double reconverged_brd = -1;
  double converged_at_s = -1;
  double reconverged_at_s = -1;
};

void run_closed_loop(const std::string& protocol) {
  Options o;
  o.protocol = protocol;
  o.empty_seat = true;
  o.scenario =
      "# written by agent_sim_test\n"
      "1    sit_down passenger=m50 recline_deg=100\n"
      "30   recline deg=115 rate_deg_s=5\n";
  o.config = {{"controller", {{"mode", "auto"}}}};
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  ClosedLoopRun run;
  json s = status_of(seat.socket);
  if (seat.sim_s() < 0.9) {  // the seat is still empty
    EXPECT_EQ(str(s, "control", "phase"), "idle") << s.dump();
  }
  seat.request({{"cmd", "lockout"}, {"active", false}});
  // The controller leaves idle once there is a contact.
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "control", "phase") != "idle" && str(s, "control", "phase") != "";
      },
      8s))
      << seat.diagnostics();
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        // BRD% at the start: the load has ramped in (sit_down at 1 s, over 1 s), the air-springs
        // are still near empty (the pump needs seconds).
        if (run.first_brd < 0 && seat.sim_s() >= 2.3 && s.contains("metrics") &&
            s["metrics"].value("has_contact", false))
          run.first_brd = s["metrics"].value("brd_percent", -1.0);
        return run.first_brd >= 0;
      },
      5s))
      << seat.diagnostics();
  // Converges (holding) before the recline at t = 30 s.
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "control", "phase") == "holding";
      },
      std::chrono::milliseconds(static_cast<int>((29.0 - seat.sim_s()) * 1000))))
      << "no convergence by t = 29 s\n"
      << seat.diagnostics();
  run.converged_at_s = seat.sim_s();
  const int searches = static_cast<int>(num(s, "control", "searches", 0));
  std::this_thread::sleep_for(1s);  // BRD% with the air-springs settled at the hold
  s = status_of(seat.socket);
  EXPECT_EQ(str(s, "control", "phase"), "holding") << s.dump();
  run.converged_brd = s["metrics"].value("brd_percent", -1.0);
  // Never worse than the start by more than 1 %. How much better is seat-lab alas-bench's
  // figure, in simulated time: here the search and the simulated pump share a wall clock, and on
  // a loaded machine (a sanitized build beside other suites) the sweep can outrun the pressures
  // and settle on the near-empty air-springs it scored, which is safe and no worse.
  EXPECT_LE(run.converged_brd, run.first_brd * 1.01) << s.dump();

  // The recline (30 s, at 5 deg/s: 33 s) changes the map: the search restarts and reconverges.
  seat.wait_for_sim_s(30.0);
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return num(s, "control", "searches", 0) > searches;
      },
      15s))
      << "no restart after the recline\n"
      << seat.diagnostics();
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "control", "phase") == "holding";
      },
      40s))
      << "no reconvergence after the recline\n"
      << seat.diagnostics();
  run.reconverged_at_s = seat.sim_s();
  std::this_thread::sleep_for(1s);
  s = status_of(seat.socket);
  run.reconverged_brd = s["metrics"].value("brd_percent", -1.0);
  EXPECT_GE(run.reconverged_brd, 0) << s.dump();
  EXPECT_EQ(s["decoder"].value("dropped_total", -1), 0) << s.dump();
  std::printf(
      "[ closed loop %s ] BRD%% start %.1f, converged %.1f at t=%.1f s, "
      "reconverged %.1f at t=%.1f s\n",
      protocol.c_str(), run.first_brd, run.converged_brd, run.converged_at_s, run.reconverged_brd,
      run.reconverged_at_s);
}

TEST(AgentSim, v1_sits_down_converges_reclines_and_reconverges) { run_closed_loop("v1"); }

TEST(AgentSim, thesis_sits_down_converges_reclines_and_reconverges) {
  // Both air-springs move together on this link: ALAS searches one pressure there.
  run_closed_loop("thesis");
}

// ---------------------------------------------------------------------------------------------
// 2. Safety rules. In each the board is filling (manual level 10) when the event comes, so the
// safe command is a change the tap can see.

// Rapid decompression: cabin below 55.2 kPa -> compressor off, vent, latched; reset refused.
void run_decompression(const std::string& protocol) {
  Options o;
  o.protocol = protocol;
  o.scenario = "4 rapid_decompression final_kpa=18.8 tau_s=3\n";  // 55.2 kPa at ~6.5 s
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  ASSERT_TRUE(wait_until([&] { return seat.tap->first_command(fills).has_value(); }, 3s))
      << seat.diagnostics();
  std::optional<TapFrame> low;
  ASSERT_TRUE(wait_until(
      [&] {
        low = seat.tap->first_frame([](const TapFrame& f) { return f.cabin_kpa < 55.2; });
        return low.has_value();
      },
      10s))
      << seat.diagnostics();
  std::this_thread::sleep_for(300ms);
  const auto safe = seat.tap->first_command(vents_both, low->t);
  ASSERT_TRUE(safe) << describe(seat.tap->commands(), low->t);
  EXPECT_LE(ms_between(low->t, safe->t), kReactionBoundMs)
      << describe(seat.tap->commands(), low->t);
  // Every later command vents with the compressor off (latched).
  std::this_thread::sleep_for(1s);
  json reply = ask(seat.socket, {{"cmd", "reset"}});
  std::this_thread::sleep_for(500ms);
  EXPECT_FALSE(first_breaking(seat.tap->commands(), safe->t, vents_both))
      << describe(seat.tap->commands(), safe->t, 200);
  const json s = status_of(seat.socket);
  EXPECT_EQ(str(s, "safety", "state"), "depressurized") << reply.dump() << s.dump();
  EXPECT_NE(str(s, "safety", "faults").find("depressurization"), std::string::npos) << s.dump();
  EXPECT_NE(seat.agent->output().find("reset refused: cabin"), std::string::npos)
      << seat.diagnostics();
  std::printf("[ decompression %s ] first safe command %.1f ms after the first low frame\n",
              protocol.c_str(), ms_between(low->t, safe->t));
}

TEST(AgentSim, v1_rapid_decompression_vents_latched) { run_decompression("v1"); }
TEST(AgentSim, thesis_rapid_decompression_vents_latched) { run_decompression("thesis"); }

// Supply above 23 V (v1 only: the thesis board has no supply monitor) -> everything off,
// latched past the supply's return to 20 V until reset.
TEST(AgentSim, v1_supply_overvoltage_turns_everything_off_latched_until_reset) {
  Options o;
  o.scenario =
      "4 supply_volts volts=24.5\n"
      "6 supply_volts volts=20\n";
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  ASSERT_TRUE(wait_until([&] { return seat.tap->first_command(fills).has_value(); }, 3s))
      << seat.diagnostics();
  std::optional<TapFrame> high;
  ASSERT_TRUE(wait_until(
      [&] {
        high =
            seat.tap->first_frame([](const TapFrame& f) { return f.supply_v.value_or(0) > 23.0; });
        return high.has_value();
      },
      8s))
      << seat.diagnostics();
  std::this_thread::sleep_for(300ms);
  const auto safe = seat.tap->first_command(is_off, high->t);
  ASSERT_TRUE(safe) << describe(seat.tap->commands(), high->t);
  EXPECT_LE(ms_between(high->t, safe->t), kReactionBoundMs)
      << describe(seat.tap->commands(), high->t);
  // Latched: the supply is back at 20 V from t = 6 s, the seat stays off until reset.
  seat.wait_for_sim_s(7.5);
  ASSERT_TRUE(seat.tap->last_frame().has_value());
  EXPECT_LT(seat.tap->last_frame()->supply_v.value_or(99), 23.0);
  EXPECT_FALSE(first_breaking(seat.tap->commands(), safe->t, is_off))
      << describe(seat.tap->commands(), safe->t, 200);
  json s = status_of(seat.socket);
  EXPECT_EQ(str(s, "safety", "state"), "overvoltage") << s.dump();
  EXPECT_EQ(s["board"]["valves"], 0) << s.dump();
  EXPECT_EQ(s["board"]["compressor_volts"], 0) << s.dump();
  seat.request({{"cmd", "reset"}});
  EXPECT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "safety", "state") == "normal";
      },
      2s))
      << s.dump();
  std::printf("[ overvoltage v1 ] everything off %.1f ms after the first frame above 23 V\n",
              ms_between(high->t, safe->t));
}

// An air-spring above its limit -> vent that air-spring. The sim has no event that sets an
// air-spring's pressure, so the limit is lowered to 2 kPa (clear 1.5) and manual level 10 asks
// for set-points up to 5.5 kPa: a leak-free over-inflation past the limit.
void run_overpressure(const std::string& protocol) {
  constexpr double kLimit = 2.0;
  Options o;
  o.protocol = protocol;
  o.config = {{"safety", {{"overpressure_gauge_kpa", kLimit}, {"overpressure_clear_kpa", 1.5}}}};
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  // The agent compares each frame's gauge with the limit; the tap computes the same gauge from the
  // same ADC counts with the same conversion, so both see the same first frame above it.
  std::optional<TapFrame> over;
  std::size_t spring = 0;
  ASSERT_TRUE(wait_until(
      [&] {
        over = seat.tap->first_frame([&](const TapFrame& f) {
          for (std::size_t k = 0; k < 2; ++k)
            if (f.gauge_kpa[k] > kLimit) {
              spring = k;
              return true;
            }
          return false;
        });
        return over.has_value();
      },
      25s))
      << seat.diagnostics();
  std::this_thread::sleep_for(300ms);
  // Thesis: a vent of either air-spring is "01", deflate (both).
  const std::uint8_t vent = spring == 0 ? agent_sim::kVent1 : agent_sim::kVent2;
  const std::uint8_t fill = spring == 0 ? fb::kValveFill1 : fb::kValveFill2;
  const auto safe = seat.tap->first_command(
      [&](const TapCommand& c) { return (c.valves & vent) != 0 && (c.valves & fill) == 0; },
      over->t);
  ASSERT_TRUE(safe) << describe(seat.tap->commands(), over->t);
  EXPECT_LE(ms_between(over->t, safe->t), kReactionBoundMs)
      << describe(seat.tap->commands(), over->t);
  // The fault is not latched: once vented below overpressure_clear_kpa it clears and the
  // controller may fill again (the vent is fast, so by now it may have). Its record is the log.
  const std::string name = "overpressure_" + std::to_string(spring + 1);
  EXPECT_NE(seat.agent->output().find("\"set\":\"" + name), std::string::npos)
      << seat.diagnostics();
  // Hysteresis: no fill of that air-spring again before a frame shows it below the clear level.
  std::this_thread::sleep_for(1s);
  const auto refill = seat.tap->first_command(
      [&](const TapCommand& c) { return (c.valves & fill) != 0 && c.volts > 0; }, safe->t);
  if (refill) {
    const auto below = seat.tap->first_frame(
        [&](const TapFrame& f) { return f.gauge_kpa[spring] < 1.5; }, safe->t);
    ASSERT_TRUE(below) << describe(seat.tap->commands(), safe->t, 60);
    EXPECT_GE(ms_between(below->t, refill->t), 0.0) << describe(seat.tap->commands(), safe->t, 60);
  }
  std::printf(
      "[ overpressure %s ] air-spring %zu vented %.1f ms after the first frame above "
      "%.2f kPa\n",
      protocol.c_str(), spring + 1, ms_between(over->t, safe->t), kLimit);
}

TEST(AgentSim, v1_air_spring_above_its_limit_is_vented) { run_overpressure("v1"); }
TEST(AgentSim, thesis_air_spring_above_its_limit_is_vented) { run_overpressure("thesis"); }

// Stale data: the board stops (SIGSTOP) -> compressor off, valves closed within stale_after_ms +
// one period of the last frame; SIGCONT -> fresh data, the seat fills again. v1 only: on the
// thesis protocol the agent sends only after a line (nothing on ticks, by design: the sketch
// reads two bytes per line), so there is nothing to observe while the board is silent.
TEST(AgentSim, v1_board_stopped_gives_stale_data_and_a_safe_command_then_recovers) {
  SimSeat seat(Options{});
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  ASSERT_TRUE(wait_until([&] { return seat.tap->first_command(fills).has_value(); }, 3s))
      << seat.diagnostics();
  std::this_thread::sleep_for(1s);
  seat.sim->signal(SIGSTOP);
  std::this_thread::sleep_for(1500ms);
  const auto last = seat.tap->last_frame();
  ASSERT_TRUE(last);
  json s = status_of(seat.socket);
  EXPECT_EQ(str(s, "safety", "state"), "stale_data") << s.dump();
  const auto safe = seat.tap->first_command(is_off, last->t);
  ASSERT_TRUE(safe) << describe(seat.tap->commands(), last->t);
  // The last command before it was still filling: the safe one is the agent's reaction.
  EXPECT_LE(ms_between(last->t, safe->t), kStaleAfterMs + kReactionBoundMs)
      << describe(seat.tap->commands(), last->t);
  EXPECT_FALSE(first_breaking(seat.tap->commands(), safe->t, is_off))
      << describe(seat.tap->commands(), safe->t, 200);
  seat.sim->signal(SIGCONT);
  const auto resumed = Clock::now();
  EXPECT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "safety", "state") == "normal" &&
               seat.tap->first_command(fills, resumed).has_value();
      },
      3s))
      << seat.diagnostics();
  std::printf(
      "[ stale v1 ] compressor off, valves closed %.1f ms after the last frame "
      "(bound %.0f ms)\n",
      ms_between(last->t, safe->t), kStaleAfterMs + kReactionBoundMs);
}

// Unplug (SIGUSR1): no tap (the pty goes away under the agent). Nothing can reach the board; the
// agent must see the link disconnected and the data stale, and its command state must be safe.
// Status is polled over the socket every 10 ms; bound: stale_after_ms + one period + margin.
TEST(AgentSim, v1_unplug_gives_disconnected_and_stale) {
  Options o;
  o.tap = false;
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return num(s, "command", "compressor_volts", 0) > 0;
      },
      3s))
      << s.dump();
  const auto t0 = Clock::now();
  seat.sim->signal(SIGUSR1);
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "link", "state") == "disconnected" &&
               str(s, "safety", "state") == "stale_data";
      },
      3s, 10ms))
      << seat.diagnostics();
  const double took = ms_between(t0, Clock::now());
  EXPECT_LE(took, kStaleAfterMs + kReactionBoundMs + 100.0) << s.dump();
  // Nothing reaches the board while it is unplugged (its own watchdog stops it): no writes.
  // status.command is the last command sent, from before the unplug, so it says nothing here.
  const double writes = num(s, "link", "writes");
  const double steps = num(s, "frames", "steps");
  std::this_thread::sleep_for(500ms);
  s = status_of(seat.socket);
  EXPECT_EQ(num(s, "link", "writes"), writes) << s.dump();
  EXPECT_GT(num(s, "frames", "steps"), steps) << s.dump();  // the supervisor still runs
  EXPECT_EQ(str(s, "safety", "state"), "stale_data") << s.dump();
  EXPECT_FALSE(s["safety"].value("adjustments_allowed", true)) << s.dump();
  std::printf("[ unplug v1 ] disconnected and stale %.0f ms after SIGUSR1\n", took);
}

// Lockout on over the control socket: the next command has the compressor off, the air-springs
// vent to the take-off/landing state (0.3 kPa) and then close; compliant and acked are reported.
void run_lockout(const std::string& protocol) {
  Options o;
  o.protocol = protocol;
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  ASSERT_TRUE(wait_until(
      [&] {
        const auto f = seat.tap->last_frame();
        return f && f->gauge_kpa[0] > 1.0 && f->gauge_kpa[1] > 1.0;
      },
      15s))
      << seat.diagnostics();
  ASSERT_TRUE(seat.tap->last_command() && fills(*seat.tap->last_command()));
  seat.request({{"cmd", "lockout"}, {"active", true}, {"reason", "turbulence"}, {"seq", 9}});
  const auto answered = Clock::now();
  std::this_thread::sleep_for(300ms);
  // The agent applies a lockout at once (SeatAgent::step_now), so the vent may reach the tap in
  // the same read as a fill command sent just before the request, with the same time stamp:
  // the order of the commands, not their stamps, says what the board applies last.
  const auto next = seat.tap->first_command(vents_both, answered);
  ASSERT_TRUE(next) << describe(seat.tap->commands(), answered);
  EXPECT_LE(ms_between(answered, next->t), kReactionBoundMs);
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return s.contains("lockout") && s["lockout"].value("compliant", false);
      },
      15s))
      << seat.diagnostics();
  EXPECT_EQ(s["lockout"]["acked_seq"], 9) << s.dump();
  EXPECT_EQ(str(s, "safety", "state"), "lockout") << s.dump();
  EXPECT_LE(s["pneumatics"]["gauge_kpa"][0].get<double>(), 0.3 + 0.13) << s.dump();
  EXPECT_LE(s["pneumatics"]["gauge_kpa"][1].get<double>(), 0.3 + 0.13) << s.dump();
  std::this_thread::sleep_for(300ms);
  // No fill ever after the vent, and closed once compliant.
  const std::vector<TapCommand> all = seat.tap->commands();
  const auto vent = std::find_if(all.begin(), all.end(), [&](const TapCommand& c) {
    return c.t >= answered && vents_both(c);
  });
  ASSERT_NE(vent, all.end());
  EXPECT_TRUE(std::all_of(vent, all.end(), [](const TapCommand& c) { return c.volts == 0; }))
      << describe(all, answered, 400);
  // Held at the take-off/landing state: nothing fills; a vent may reopen while a noisy reading
  // (one ADC count is 0.125 kPa) is above ttl_gauge_kpa.
  ASSERT_TRUE(seat.tap->last_command());
  EXPECT_EQ(seat.tap->last_command()->valves & agent_sim::kFillBits, 0);
  EXPECT_EQ(seat.tap->last_command()->volts, 0);
  std::printf("[ lockout %s ] next command %.1f ms after the answer vents, compressor off\n",
              protocol.c_str(), ms_between(answered, next->t));
}

TEST(AgentSim, v1_lockout_on_stops_the_compressor_and_vents_to_take_off_state) {
  run_lockout("v1");
}
TEST(AgentSim, thesis_lockout_on_stops_the_compressor_and_vents_to_take_off_state) {
  // Was a product bug (vent_no_fall_1 while a loaded membrane came down within a 3 s window);
  // the vent check now waits 10 s.
  run_lockout("thesis");
}

// Emergency stop over the control socket: vent, compressor off, latched until reset.
void run_estop(const std::string& protocol) {
  Options o;
  o.protocol = protocol;
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(10);
  ASSERT_TRUE(wait_until([&] { return seat.tap->first_command(fills).has_value(); }, 3s))
      << seat.diagnostics();
  std::this_thread::sleep_for(1s);
  seat.request({{"cmd", "estop"}});
  const auto answered = Clock::now();
  std::this_thread::sleep_for(2s);
  const auto next = seat.tap->first_command([](const TapCommand&) { return true; }, answered);
  ASSERT_TRUE(next);
  EXPECT_LE(ms_between(answered, next->t), kReactionBoundMs);
  EXPECT_FALSE(first_breaking(seat.tap->commands(), answered, vents_both))
      << describe(seat.tap->commands(), answered, 200);
  json s = status_of(seat.socket);
  EXPECT_EQ(str(s, "safety", "state"), "emergency_stop") << s.dump();
  seat.request({{"cmd", "reset"}});
  const auto reset = Clock::now();
  EXPECT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "safety", "state") == "normal" &&
               seat.tap->first_command(fills, reset).has_value();
      },
      3s))
      << seat.diagnostics();
  std::printf("[ estop %s ] next command %.1f ms after the answer vents, compressor off\n",
              protocol.c_str(), ms_between(answered, next->t));
}

TEST(AgentSim, v1_emergency_stop_vents_latched_until_reset) { run_estop("v1"); }
TEST(AgentSim, thesis_emergency_stop_vents_latched_until_reset) { run_estop("thesis"); }

// A faulty actuator: both air-springs leak (scenario) while the valves are held closed (mode off
// after a manual fill) -> leak fault, safe mode (fault_safe: compressor off, vent), latched. The
// leak check window is shortened to 4 s to keep the test short. The fault is raised in the same
// supervisor update that produces the command, so the status that first shows the fault also
// shows the command that went out; the tap checks that it reached the board.
TEST(AgentSim, v1_leaking_air_spring_is_a_fault_and_the_seat_goes_to_safe_mode) {
  Options o;
  o.scenario =
      "14 air_spring_leak spring=1 tau_s=0.3\n"
      "14 air_spring_leak spring=2 tau_s=0.3\n";
  o.config = {{"safety", {{"leak_check_window_ms", 4000}}}};
  SimSeat seat(o);
  ASSERT_TRUE(seat.frames_flowing()) << seat.diagnostics();
  seat.fill_manually(6);
  ASSERT_TRUE(wait_until(
      [&] {
        const auto f = seat.tap->last_frame();
        return f && std::max(f->gauge_kpa[0], f->gauge_kpa[1]) > 2.0;
      },
      12s))
      << seat.diagnostics();
  ASSERT_LT(seat.sim_s(), 13.0) << "filled too slowly for the scenario's leak at t = 14 s";
  seat.request({{"cmd", "mode"}, {"mode", "off"}});
  const auto held = Clock::now();
  std::this_thread::sleep_for(200ms);
  {
    const auto f = seat.tap->last_frame();
    ASSERT_TRUE(f);
    ASSERT_GT(std::max(f->gauge_kpa[0], f->gauge_kpa[1]), 1.0) << seat.diagnostics();
  }
  json s;
  ASSERT_TRUE(wait_until(
      [&] {
        s = status_of(seat.socket);
        return str(s, "safety", "faults").find("leak_") != std::string::npos;
      },
      25s, 20ms))
      << seat.diagnostics();
  const auto reported = Clock::now();
  EXPECT_EQ(str(s, "safety", "state"), "fault_safe") << s.dump();
  EXPECT_EQ(num(s, "command", "compressor_volts"), 0) << s.dump();
  EXPECT_EQ(static_cast<int>(num(s, "command", "valves")) & agent_sim::kVentBoth,
            agent_sim::kVentBoth)
      << s.dump();
  std::this_thread::sleep_for(300ms);
  // At the board: closed (mode off) after the hold, until the first vent, which is the fault's.
  const auto vent = seat.tap->first_command(vents_both, held + 100ms);
  ASSERT_TRUE(vent) << describe(seat.tap->commands(), held, 400);
  EXPECT_GT(seat.sim_s() - ms_between(vent->t, Clock::now()) / 1000.0, 14.0)
      << "vented before the leak began";
  EXPECT_LE(ms_between(vent->t, reported), 20.0 + kSchedulingMargin);  // status poll every 20 ms
  EXPECT_FALSE(first_breaking(seat.tap->commands(), vent->t, vents_both))
      << describe(seat.tap->commands(), vent->t, 200);
  std::printf("[ leak v1 ] fault %s, safe mode %.1f s after the leak began\n",
              str(s, "safety", "faults").c_str(),
              seat.sim_s() - ms_between(vent->t, Clock::now()) / 1000.0 - 14.0);
}

}  // namespace
