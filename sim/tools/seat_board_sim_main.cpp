// seat-board-sim: a simulated MC1 + MC2 board pair on a pseudo-terminal, in real time.
//
//   seat-board-sim --protocol v1 --pty-link /tmp/seat12C [--rate 25] [--passenger m50]
//                  [--recline 100] [--seed 1] [--scenario FILE] [--pattern FILE]
//
// By default the readings come from the seat physics (sim::SeatSource, docs/simulator.md): a
// seated passenger, the air-springs driven by the board's valves and compressor, cabin pressure
// and faults from the scenario file. --pattern streams a fixed CSV pattern instead.
//
// Prints the pty path on its first line. SIGUSR1 unplugs the board (the pty goes away), SIGUSR2
// plugs it back (a new pty behind the same link); SIGINT/SIGTERM stop it.
//
// --events FILE writes what really happens at the seat, as JSON Lines stamped with the wall clock
// (`wall_ms`, ms since the Unix epoch, microsecond resolution) so a cabin on one machine can line
// them up: every change of what the board applies (valves, volts, watchdog), the true cabin
// pressure crossing the seat's depressurization threshold, and once a second the ground truth
// (cabin kPa, air-spring gauges, frames sent). docs/simulator.md, "Board events".
//
// --events-stdin applies scenario events read from stdin as they arrive, one per line without
// the time (`sit_down passenger=f05 recline_deg=105`): how cabin-sim directs a whole cabin.
//
// --rig-pty PATH serves the technician's calibration rig on a second pty (sim::RigServer, the
// line protocol of docs/seat-agent.md "Maintenance rig protocol"): the loads it is asked for press
// on the simulated mat, so the frames show them; every answer is an event "rig" in --events.
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "firmware_bridge/board_frame.hpp"
#include "sim/board_firmware.hpp"
#include "sim/frame_source.hpp"
#include "sim/pty_port.hpp"
#include "sim/rig_server.hpp"
#include "sim/seat_source.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_unplug = 0;
volatile std::sig_atomic_t g_replug = 0;

void handle_signal(int signal) {
  if (signal == SIGUSR1)
    g_unplug = 1;
  else if (signal == SIGUSR2)
    g_replug = 1;
  else
    g_stop = 1;
}

void install_handlers() {
  struct sigaction action {};
  action.sa_handler = handle_signal;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGUSR1, SIGUSR2}) sigaction(signal, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

// The seat's own depressurization rule (the safety supervisor's): below this the seat vents.
constexpr double kDepressurizationKpa = 55.2;

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One JSON object per line; nothing is buffered across lines, so a killed process loses nothing
// it wrote.
class EventLog {
 public:
  explicit EventLog(const std::string& path) {
    if (path.empty()) return;
    out_.open(path, std::ios::out | std::ios::app);
    if (!out_) throw std::runtime_error("cannot open the events file " + path);
  }
  bool enabled() const { return out_.is_open(); }
  // fields: already-formatted `"key":value` pairs, comma-separated.
  void write(const char* event, const std::string& fields, double at_wall_ms = wall_ms()) {
    if (!enabled()) return;
    char head[96];
    std::snprintf(head, sizeof head, "{\"wall_ms\":%.3f,\"event\":\"%s\"", at_wall_ms, event);
    out_ << head << (fields.empty() ? "" : ",") << fields << "}\n";
    out_.flush();
  }

 private:
  std::ofstream out_;
};

std::string format(const char* fmt, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fb = firmware_bridge;
  CLI::App app{"Simulated seat boards (MC1 + MC2) on a pseudo-terminal"};
  std::string protocol_name;
  std::string link_path;
  std::string pattern_path;
  double rate_hz = 25.0;
  std::uint32_t baud = 0;
  std::uint64_t max_frames = 0;
  std::string passenger_name = "m50";
  double recline_deg = 100.0;
  std::uint64_t seed = 1;
  std::string scenario_path;
  bool empty_seat = false;
  std::string events_path;
  std::string rig_path;
  bool events_stdin = false;
  app.add_option("--protocol", protocol_name, "thesis or v1")
      ->required()
      ->check(CLI::IsMember({"thesis", "v1"}));
  app.add_option("--pty-link", link_path, "publish the pty's path as this symlink");
  app.add_option("--rate", rate_hz, "frames per second (capped by what the line carries)")
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--baud", baud, "line rate used to pace frames (default: the protocol's)");
  app.add_option("--pattern", pattern_path, "CSV pattern file (default: a fixed back imprint)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", max_frames, "stop after this many frames (0: run until stopped)");
  app.add_option("--passenger", passenger_name,
                 "seated passenger: f05, m50, m95, ... (sex, percentile)");
  app.add_flag("--empty", empty_seat, "start with nobody in the seat");
  app.add_option("--recline", recline_deg, "backrest recline, deg")->check(CLI::Range(90.0, 125.0));
  app.add_option("--seed", seed, "noise seed (the same seed gives the same run)");
  app.add_option("--scenario", scenario_path, "timed events (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--events", events_path,
                 "append what the board applies and the ground truth "
                 "here, as JSON Lines");
  app.add_flag("--events-stdin", events_stdin,
               "apply scenario events read from stdin (one per line, no time) at once");
  app.add_option("--rig-pty", rig_path,
                 "serve the calibration rig on a second pty, published as this symlink");
  CLI11_PARSE(app, argc, argv);

  const fb::Protocol protocol = *fb::parse_protocol(protocol_name);
  if (baud == 0) baud = fb::default_baud(protocol);

  try {
    install_handlers();
    std::unique_ptr<sim::FrameSource> source;
    sim::SeatSource* seat_source = nullptr;  // the physics, when they are the source
    if (pattern_path.empty()) {
      sim::SeatConfig config;
      config.recline_deg = recline_deg;
      if (empty_seat) {
        config.passenger.reset();
      } else {
        config.passenger = sim::Passenger::preset(passenger_name);
      }
      auto seat = std::make_unique<sim::SeatSource>(std::move(config), seed);
      if (!scenario_path.empty()) seat->model().schedule(sim::SeatScenario::load(scenario_path));
      seat_source = seat.get();
      source = std::move(seat);
    } else {
      source = sim::PatternSource::from_file(pattern_path);
    }
    sim::BoardFirmware board({.protocol = protocol});
    sim::PtyPort port(link_path);
    std::printf("seat-board-sim: %s at %.1f Hz, %u baud, on %s%s%s\n",
                std::string(fb::to_string(protocol)).c_str(), rate_hz, baud,
                port.slave_path().c_str(), link_path.empty() ? "" : " via ", link_path.c_str());
    std::fflush(stdout);
    EventLog events(events_path);
    // The calibration rig on its own line, pressing on the seat physics' mat. Read without
    // polling: the loop wakes at least every 50 ms, well within the agent's rig timeout.
    std::unique_ptr<sim::PtyPort> rig_port;
    std::unique_ptr<sim::RigServer> rig;
    if (!rig_path.empty()) {
      if (seat_source == nullptr) throw std::runtime_error("--rig-pty needs the seat physics");
      rig_port = std::make_unique<sim::PtyPort>(rig_path);
      rig = std::make_unique<sim::RigServer>(seat_source->model());
      std::printf("seat-board-sim: calibration rig on %s via %s\n", rig_port->slave_path().c_str(),
                  rig_path.c_str());
      std::fflush(stdout);
    }
    const auto rig_answer = [&](const std::string& line) {
      rig_port->write({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()});
      std::string text = line.substr(0, line.size() - 1);
      for (char& ch : text) ch = ch == '"' || ch == '\\' ? '\'' : ch;  // stays a JSON string
      events.write(
          "rig", format("\"answer\":\"%s\",\"load\":\"%s\"", text.c_str(), rig->current().c_str()));
    };
    events.write("start",
                 format("\"pid\":%d,\"protocol\":\"%s\",\"rate_hz\":%.2f,\"pty\":\"%s\"",
                        static_cast<int>(::getpid()), std::string(fb::to_string(protocol)).c_str(),
                        rate_hz, port.slave_path().c_str()));
    sim::ActuatorState applied = board.actuators();
    std::uint64_t frames_sent = 0;  // written while plugged in
    // Written while plugged in since the first command arrived: the agent was there to read them
    // (it answers every frame), so each one should reach its pipeline.
    std::uint64_t frames_sent_commanded = 0;
    const auto log_actuators = [&] {
      const sim::ActuatorState& a = board.actuators();
      if (a.valves == applied.valves && a.compressor_volts == applied.compressor_volts &&
          a.watchdog_tripped == applied.watchdog_tripped) {
        return;
      }
      applied = a;
      events.write("actuators",
                   format("\"valves\":%u,\"volts\":%u,\"watchdog_tripped\":%s", a.valves,
                          a.compressor_volts, a.watchdog_tripped ? "true" : "false"));
    };
    // The true cabin pressure of the last two samples, to place the threshold crossing between
    // them (the board samples it once per frame; the crossing falls in between).
    std::optional<std::pair<double, double>> last_cabin;  // wall ms, kPa
    double next_truth_wall_ms = 0;
    const auto log_truth = [&] {
      if (seat_source == nullptr || !events.enabled()) return;
      const sim::GroundTruth& t = seat_source->model().truth();
      const double now = wall_ms();
      if (last_cabin && last_cabin->second >= kDepressurizationKpa &&
          t.cabin_kpa < kDepressurizationKpa) {
        const double fraction =
            (last_cabin->second - kDepressurizationKpa) / (last_cabin->second - t.cabin_kpa);
        events.write("cabin_below_threshold",
                     format("\"threshold_kpa\":%.1f,\"sampled_wall_ms\":%.3f,\"kpa\":%.3f",
                            kDepressurizationKpa, now, t.cabin_kpa),
                     last_cabin->first + fraction * (now - last_cabin->first));
      }
      last_cabin = {now, t.cabin_kpa};
      if (now < next_truth_wall_ms) return;
      next_truth_wall_ms = now + 1000.0;
      events.write(
          "truth",
          format("\"cabin_kpa\":%.3f,\"gauge_kpa\":[%.3f,%.3f],\"valves\":%u,"
                 "\"volts\":%u,\"frames_sent\":%llu,\"occupied\":%s,\"brd_pct\":%.2f",
                 t.cabin_kpa, t.air_springs[0].gauge_kpa, t.air_springs[1].gauge_kpa,
                 board.actuators().valves, board.actuators().compressor_volts,
                 static_cast<unsigned long long>(frames_sent),
                 seat_source->model().passenger() ? "true" : "false", t.metrics.brd_percent));
    };

    bool stdin_open = true;
    std::string stdin_line;
    const auto apply_stdin_event = [&](const std::string& line) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) return;
      try {
        const sim::SeatScenario one = sim::SeatScenario::parse("0 " + line, "stdin");
        for (const sim::SeatScenarioEvent& e : one.events) seat_source->model().apply(e);
        events.write(
            "scenario_event",
            format("\"line\":\"%s\"", one.events.empty() ? "" : one.events[0].name.c_str()));
      } catch (const std::exception& error) {
        std::fprintf(stderr, "seat-board-sim: stdin event ignored: %s\n", error.what());
      }
    };

    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    const auto now_ms = [&] {
      return static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(clock::now() - start).count());
    };
    const auto frame_period = std::chrono::duration<double>(1.0 / rate_hz);
    auto next_frame = clock::now();
    bool warned_line_limit = false;
    // A master with no slave open polls as hung up at once, every time: left in the poll set it
    // spins the loop until the next frame. So after a hang-up it sits out until then.
    bool peer_hung_up = false;
    std::uint64_t loop_wakeups = 0;  // in the stop event: a spinning loop shows here
    std::array<std::uint8_t, 512> rx{};

    while (!g_stop && (max_frames == 0 || board.counters().frames < max_frames)) {
      ++loop_wakeups;
      if (g_unplug) {
        g_unplug = 0;
        port.unplug();
        std::fprintf(stderr, "seat-board-sim: unplugged\n");
        events.write("unplugged",
                     format("\"frames_sent\":%llu", static_cast<unsigned long long>(frames_sent)));
      }
      if (g_replug) {
        g_replug = 0;
        port.replug();
        std::fprintf(stderr, "seat-board-sim: plugged back in on %s\n", port.slave_path().c_str());
        events.write("plugged", format("\"pty\":\"%s\"", port.slave_path().c_str()));
      }
      // Rounded up: poll's whole milliseconds rounded down would spin the last one away.
      const auto wait = std::chrono::ceil<std::chrono::milliseconds>(next_frame - clock::now());
      std::array<pollfd, 2> fds{};
      nfds_t nfds = 0;
      const bool poll_port = port.plugged() && !peer_hung_up;
      if (poll_port) fds[nfds++] = {port.master_fd(), POLLIN, 0};
      const bool read_stdin = events_stdin && stdin_open && seat_source != nullptr;
      if (read_stdin) fds[nfds++] = {STDIN_FILENO, POLLIN, 0};
      ::poll(fds.data(), nfds, static_cast<int>(std::clamp<long>(wait.count(), 0, 50)));
      if (poll_port) peer_hung_up = (fds[0].revents & (POLLHUP | POLLERR)) != 0;
      if (read_stdin && (fds[nfds - 1].revents & (POLLIN | POLLHUP)) != 0) {
        char buffer[1024];
        const ssize_t n = ::read(STDIN_FILENO, buffer, sizeof buffer);
        if (n <= 0) {
          stdin_open = false;  // the director is gone; keep running what we have
        } else {
          stdin_line.append(buffer, static_cast<std::size_t>(n));
          for (std::size_t eol; (eol = stdin_line.find('\n')) != std::string::npos;) {
            const std::string line = stdin_line.substr(0, eol);
            stdin_line.erase(0, eol + 1);
            apply_stdin_event(line);
          }
        }
      }
      if (port.plugged()) {
        while (const std::size_t n = port.read(rx)) board.receive({rx.data(), n}, now_ms());
      }
      if (rig_port) {
        while (const std::size_t n = rig_port->read(rx)) {
          for (const std::string& answer : rig->receive({rx.data(), n})) rig_answer(answer);
        }
      }
      board.tick(now_ms());
      log_actuators();
      if (clock::now() < next_frame) continue;

      const std::vector<std::uint8_t> wire =
          board.frame(source->sample(now_ms(), board.actuators()), now_ms());
      log_truth();
      if (rig) {
        for (const std::string& answer : rig->poll()) rig_answer(answer);
      }
      if (port.plugged()) {
        ++frames_sent;
        if (!board.actuators().never_commanded) ++frames_sent_commanded;
      }
      port.write(wire);
      // A frame takes 10 bits per byte on an 8N1 line: the next one cannot start sooner.
      const auto line_time =
          std::chrono::duration<double>(static_cast<double>(wire.size()) * 10.0 / baud);
      if (line_time > frame_period && !warned_line_limit) {
        warned_line_limit = true;
        std::fprintf(stderr,
                     "seat-board-sim: a %zu-byte frame takes %.0f ms at %u baud: rate limited to "
                     "%.2f Hz\n",
                     wire.size(), line_time.count() * 1000.0, baud, 1.0 / line_time.count());
      }
      peer_hung_up = false;  // look again at the next frame
      next_frame += std::chrono::duration_cast<clock::duration>(std::max(frame_period, line_time));
      if (next_frame < clock::now()) next_frame = clock::now();  // never burst to catch up
    }
    const auto& c = board.counters();
    events.write("stop",
                 format("\"frames\":%llu,\"frames_sent\":%llu,\"frames_sent_commanded\":%llu,"
                        "\"commands_applied\":%llu,\"commands_rejected\":%llu,"
                        "\"watchdog_trips\":%llu,\"loop_wakeups\":%llu",
                        static_cast<unsigned long long>(c.frames),
                        static_cast<unsigned long long>(frames_sent),
                        static_cast<unsigned long long>(frames_sent_commanded),
                        static_cast<unsigned long long>(c.commands_applied),
                        static_cast<unsigned long long>(c.commands_rejected),
                        static_cast<unsigned long long>(c.watchdog_trips),
                        static_cast<unsigned long long>(loop_wakeups)));
    std::fprintf(stderr,
                 "seat-board-sim: stopped after %llu frames; commands applied %llu, rejected %llu, "
                 "watchdog trips %llu\n",
                 static_cast<unsigned long long>(c.frames),
                 static_cast<unsigned long long>(c.commands_applied),
                 static_cast<unsigned long long>(c.commands_rejected),
                 static_cast<unsigned long long>(c.watchdog_trips));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-board-sim: %s\n", error.what());
    return 1;
  }
  return 0;
}
