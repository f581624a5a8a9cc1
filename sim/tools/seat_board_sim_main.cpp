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
#include <poll.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "firmware_bridge/board_frame.hpp"
#include "sim/board_firmware.hpp"
#include "sim/frame_source.hpp"
#include "sim/pty_port.hpp"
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
  CLI11_PARSE(app, argc, argv);

  const fb::Protocol protocol = *fb::parse_protocol(protocol_name);
  if (baud == 0) baud = fb::default_baud(protocol);

  try {
    install_handlers();
    std::unique_ptr<sim::FrameSource> source;
    if (pattern_path.empty()) {
      sim::SeatConfig config;
      config.recline_deg = recline_deg;
      if (empty_seat) {
        config.passenger.reset();
      } else {
        config.passenger = sim::Passenger::preset(passenger_name);
      }
      auto seat = std::make_unique<sim::SeatSource>(std::move(config), seed);
      if (!scenario_path.empty()) seat->model().schedule(sim::Scenario::load(scenario_path));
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

    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    const auto now_ms = [&] {
      return static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(clock::now() - start).count());
    };
    const auto frame_period = std::chrono::duration<double>(1.0 / rate_hz);
    auto next_frame = clock::now();
    bool warned_line_limit = false;
    std::array<std::uint8_t, 512> rx{};

    while (!g_stop && (max_frames == 0 || board.counters().frames < max_frames)) {
      if (g_unplug) {
        g_unplug = 0;
        port.unplug();
        std::fprintf(stderr, "seat-board-sim: unplugged\n");
      }
      if (g_replug) {
        g_replug = 0;
        port.replug();
        std::fprintf(stderr, "seat-board-sim: plugged back in on %s\n", port.slave_path().c_str());
      }
      const auto wait =
          std::chrono::duration_cast<std::chrono::milliseconds>(next_frame - clock::now());
      pollfd pfd{port.master_fd(), POLLIN, 0};
      ::poll(port.plugged() ? &pfd : nullptr, port.plugged() ? 1 : 0,
             static_cast<int>(std::clamp<long>(wait.count(), 0, 50)));
      if (port.plugged()) {
        while (const std::size_t n = port.read(rx)) board.receive({rx.data(), n}, now_ms());
      }
      board.tick(now_ms());
      if (clock::now() < next_frame) continue;

      const std::vector<std::uint8_t> wire =
          board.frame(source->sample(now_ms(), board.actuators()), now_ms());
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
      next_frame += std::chrono::duration_cast<clock::duration>(std::max(frame_period, line_time));
      if (next_frame < clock::now()) next_frame = clock::now();  // never burst to catch up
    }
    const auto& c = board.counters();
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
