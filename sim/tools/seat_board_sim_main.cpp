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

#include "common/version.hpp"
#include "firmware_bridge/board_frame.hpp"
#include "sim/board_firmware.hpp"
#include "sim/frame_source.hpp"
#include "sim/pty_port.hpp"
#include "sim/rig_server.hpp"
#include "sim/seat_source.hpp"

namespace {

namespace fb = firmware_bridge;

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

struct Options {
  std::string protocol_name;
  std::string link_path;
  std::string pattern_path;
  double rate_hz = 25.0;
  std::uint32_t baud = 0;  // 0: the protocol's
  std::uint64_t max_frames = 0;
  std::string passenger_name = "m50";
  double recline_deg = 100.0;
  std::uint64_t seed = 1;
  std::string scenario_path;
  bool empty_seat = false;
  std::string events_path;
  std::string rig_path;
  bool events_stdin = false;
};

void add_options(CLI::App& app, Options& o) {
  app.add_option("--protocol", o.protocol_name, "thesis or v1")
      ->required()
      ->check(CLI::IsMember({"thesis", "v1"}));
  app.add_option("--pty-link", o.link_path, "publish the pty's path as this symlink");
  app.add_option("--rate", o.rate_hz, "frames per second (capped by what the line carries)")
      ->check(CLI::Range(0.1, 1000.0));
  app.add_option("--baud", o.baud, "line rate used to pace frames (default: the protocol's)");
  app.add_option("--pattern", o.pattern_path, "CSV pattern file (default: a fixed back imprint)")
      ->check(CLI::ExistingFile);
  app.add_option("--frames", o.max_frames, "stop after this many frames (0: run until stopped)");
  app.add_option("--passenger", o.passenger_name,
                 "seated passenger: f05, m50, m95, ... (sex, percentile)");
  app.add_flag("--empty", o.empty_seat, "start with nobody in the seat");
  app.add_option("--recline", o.recline_deg, "backrest recline, deg")
      ->check(CLI::Range(90.0, 125.0));
  app.add_option("--seed", o.seed, "noise seed (the same seed gives the same run)");
  app.add_option("--scenario", o.scenario_path, "timed events (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--events", o.events_path,
                 "append what the board applies and the ground truth "
                 "here, as JSON Lines");
  app.add_flag("--events-stdin", o.events_stdin,
               "apply scenario events read from stdin (one per line, no time) at once");
  app.add_option("--rig-pty", o.rig_path,
                 "serve the calibration rig on a second pty, published as this symlink");
}

// The readings: the seat physics (seat_source set to them), or the --pattern file.
std::unique_ptr<sim::FrameSource> make_source(const Options& o, sim::SeatSource*& seat_source) {
  seat_source = nullptr;
  if (!o.pattern_path.empty()) return sim::PatternSource::from_file(o.pattern_path);
  sim::SeatConfig config;
  config.recline_deg = o.recline_deg;
  if (o.empty_seat) {
    config.passenger.reset();
  } else {
    config.passenger = sim::Passenger::preset(o.passenger_name);
  }
  auto seat = std::make_unique<sim::SeatSource>(std::move(config), o.seed);
  if (!o.scenario_path.empty()) seat->model().schedule(sim::SeatScenario::load(o.scenario_path));
  seat_source = seat.get();
  return seat;
}

// The calibration rig on its own line, pressing on the seat physics' mat.
struct RigLine {
  RigLine(const std::string& path, sim::SeatModel& model) : port(path), server(model) {}
  sim::PtyPort port;
  sim::RigServer server;
};

// The rig if --rig-pty asks for it. Read without polling: the loop wakes at least every 50 ms,
// well within the agent's rig timeout.
std::unique_ptr<RigLine> open_rig(const Options& o, sim::SeatSource* seat_source) {
  if (o.rig_path.empty()) return nullptr;
  if (seat_source == nullptr) throw std::runtime_error("--rig-pty needs the seat physics");
  auto rig = std::make_unique<RigLine>(o.rig_path, seat_source->model());
  std::printf("seat-board-sim: calibration rig on %s via %s\n", rig->port.slave_path().c_str(),
              o.rig_path.c_str());
  std::fflush(stdout);
  return rig;
}

// The real-time loop: commands in, frames out at the rate the line allows, events logged.
class BoardLoop {
 public:
  BoardLoop(const Options& o, sim::FrameSource& source, sim::SeatSource* seat_source,
            sim::BoardFirmware& board, sim::PtyPort& port, EventLog& events, RigLine* rig)
      : o_(o),
        source_(source),
        seat_source_(seat_source),
        board_(board),
        port_(port),
        events_(events),
        rig_(rig),
        applied_(board.actuators()),
        frame_period_(1.0 / o.rate_hz) {}

  void run() {
    while (!g_stop && (o_.max_frames == 0 || board_.counters().frames < o_.max_frames)) {
      ++loop_wakeups_;
      handle_plug_signals();
      if (wait_for_input()) read_stdin();
      read_commands();
      board_.tick(now_ms());
      log_actuators();
      if (clock::now() < next_frame_) continue;
      send_frame();
    }
  }

  void report_stop() {
    const auto& c = board_.counters();
    events_.write("stop",
                  format("\"frames\":%llu,\"frames_sent\":%llu,\"frames_sent_commanded\":%llu,"
                         "\"commands_applied\":%llu,\"commands_rejected\":%llu,"
                         "\"watchdog_trips\":%llu,\"loop_wakeups\":%llu",
                         static_cast<unsigned long long>(c.frames),
                         static_cast<unsigned long long>(frames_sent_),
                         static_cast<unsigned long long>(frames_sent_commanded_),
                         static_cast<unsigned long long>(c.commands_applied),
                         static_cast<unsigned long long>(c.commands_rejected),
                         static_cast<unsigned long long>(c.watchdog_trips),
                         static_cast<unsigned long long>(loop_wakeups_)));
    std::fprintf(stderr,
                 "seat-board-sim: stopped after %llu frames; commands applied %llu, rejected %llu, "
                 "watchdog trips %llu\n",
                 static_cast<unsigned long long>(c.frames),
                 static_cast<unsigned long long>(c.commands_applied),
                 static_cast<unsigned long long>(c.commands_rejected),
                 static_cast<unsigned long long>(c.watchdog_trips));
  }

 private:
  using clock = std::chrono::steady_clock;

  std::uint32_t now_ms() const {
    return static_cast<std::uint32_t>(
        std::chrono::duration_cast<std::chrono::milliseconds>(clock::now() - start_).count());
  }

  // SIGUSR1 / SIGUSR2 since the last wake-up.
  void handle_plug_signals() {
    if (g_unplug) {
      g_unplug = 0;
      port_.unplug();
      std::fprintf(stderr, "seat-board-sim: unplugged\n");
      events_.write("unplugged",
                    format("\"frames_sent\":%llu", static_cast<unsigned long long>(frames_sent_)));
    }
    if (g_replug) {
      g_replug = 0;
      port_.replug();
      std::fprintf(stderr, "seat-board-sim: plugged back in on %s\n", port_.slave_path().c_str());
      events_.write("plugged", format("\"pty\":\"%s\"", port_.slave_path().c_str()));
    }
  }

  // Sleeps until a command, a stdin line or the next frame is due (at most 50 ms); true when
  // stdin has something to read.
  bool wait_for_input() {
    // Rounded up: poll's whole milliseconds rounded down would spin the last one away.
    const auto wait = std::chrono::ceil<std::chrono::milliseconds>(next_frame_ - clock::now());
    std::array<pollfd, 2> fds{};
    nfds_t nfds = 0;
    const bool poll_port = port_.plugged() && !peer_hung_up_;
    if (poll_port) fds[nfds++] = {port_.master_fd(), POLLIN, 0};
    const bool read_stdin = o_.events_stdin && stdin_open_ && seat_source_ != nullptr;
    if (read_stdin) fds[nfds++] = {STDIN_FILENO, POLLIN, 0};
    ::poll(fds.data(), nfds, static_cast<int>(std::clamp<long>(wait.count(), 0, 50)));
    if (poll_port) peer_hung_up_ = (fds[0].revents & (POLLHUP | POLLERR)) != 0;
    return read_stdin && (fds[nfds - 1].revents & (POLLIN | POLLHUP)) != 0;
  }

  void read_stdin() {
    char buffer[1024];
    const ssize_t n = ::read(STDIN_FILENO, buffer, sizeof buffer);
    if (n <= 0) {
      stdin_open_ = false;  // the director is gone; keep running what we have
      return;
    }
    stdin_line_.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t eol; (eol = stdin_line_.find('\n')) != std::string::npos;) {
      const std::string line = stdin_line_.substr(0, eol);
      stdin_line_.erase(0, eol + 1);
      apply_stdin_event(line);
    }
  }

  void apply_stdin_event(const std::string& line) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) return;
    try {
      const sim::SeatScenario one = sim::SeatScenario::parse("0 " + line, "stdin");
      for (const sim::SeatScenarioEvent& e : one.events) seat_source_->model().apply(e);
      events_.write("scenario_event", format("\"line\":\"%s\"",
                                             one.events.empty() ? "" : one.events[0].name.c_str()));
    } catch (const std::exception& error) {
      std::fprintf(stderr, "seat-board-sim: stdin event ignored: %s\n", error.what());
    }
  }

  // What the agent sent the board, and the rig its requests.
  void read_commands() {
    if (port_.plugged()) {
      while (const std::size_t n = port_.read(rx_)) board_.receive({rx_.data(), n}, now_ms());
    }
    if (rig_) {
      while (const std::size_t n = rig_->port.read(rx_)) {
        for (const std::string& answer : rig_->server.receive({rx_.data(), n})) answer_rig(answer);
      }
    }
  }

  void answer_rig(const std::string& line) {
    rig_->port.write({reinterpret_cast<const std::uint8_t*>(line.data()), line.size()});
    std::string text = line.substr(0, line.size() - 1);
    for (char& ch : text) ch = ch == '"' || ch == '\\' ? '\'' : ch;  // stays a JSON string
    events_.write("rig", format("\"answer\":\"%s\",\"load\":\"%s\"", text.c_str(),
                                rig_->server.current().c_str()));
  }

  void log_actuators() {
    const sim::ActuatorState& a = board_.actuators();
    if (a.valves == applied_.valves && a.compressor_volts == applied_.compressor_volts &&
        a.watchdog_tripped == applied_.watchdog_tripped) {
      return;
    }
    applied_ = a;
    events_.write("actuators",
                  format("\"valves\":%u,\"volts\":%u,\"watchdog_tripped\":%s", a.valves,
                         a.compressor_volts, a.watchdog_tripped ? "true" : "false"));
  }

  void log_truth() {
    if (seat_source_ == nullptr || !events_.enabled()) return;
    const sim::GroundTruth& t = seat_source_->model().truth();
    const double now = wall_ms();
    log_cabin_crossing(t.cabin_kpa, now);
    if (now < next_truth_wall_ms_) return;
    next_truth_wall_ms_ = now + 1000.0;
    events_.write(
        "truth",
        format("\"cabin_kpa\":%.3f,\"gauge_kpa\":[%.3f,%.3f],\"valves\":%u,"
               "\"volts\":%u,\"frames_sent\":%llu,\"occupied\":%s,\"brd_pct\":%.2f",
               t.cabin_kpa, t.air_springs[0].gauge_kpa, t.air_springs[1].gauge_kpa,
               board_.actuators().valves, board_.actuators().compressor_volts,
               static_cast<unsigned long long>(frames_sent_),
               seat_source_->model().passenger() ? "true" : "false", t.metrics.brd_percent));
  }

  // The board samples the cabin pressure once per frame; a crossing of the threshold is placed
  // between the last two samples.
  void log_cabin_crossing(double cabin_kpa, double now_wall_ms) {
    if (last_cabin_ && last_cabin_->second >= kDepressurizationKpa &&
        cabin_kpa < kDepressurizationKpa) {
      const double fraction =
          (last_cabin_->second - kDepressurizationKpa) / (last_cabin_->second - cabin_kpa);
      events_.write("cabin_below_threshold",
                    format("\"threshold_kpa\":%.1f,\"sampled_wall_ms\":%.3f,\"kpa\":%.3f",
                           kDepressurizationKpa, now_wall_ms, cabin_kpa),
                    last_cabin_->first + fraction * (now_wall_ms - last_cabin_->first));
    }
    last_cabin_ = {now_wall_ms, cabin_kpa};
  }

  void send_frame() {
    const std::vector<std::uint8_t> wire =
        board_.frame(source_.sample(now_ms(), board_.actuators()), now_ms());
    log_truth();
    if (rig_) {
      for (const std::string& answer : rig_->server.poll()) answer_rig(answer);
    }
    if (port_.plugged()) {
      ++frames_sent_;
      if (!board_.actuators().never_commanded) ++frames_sent_commanded_;
    }
    port_.write(wire);
    schedule_next_frame(wire.size());
  }

  void schedule_next_frame(std::size_t wire_bytes) {
    // A frame takes 10 bits per byte on an 8N1 line: the next one cannot start sooner.
    const auto line_time =
        std::chrono::duration<double>(static_cast<double>(wire_bytes) * 10.0 / o_.baud);
    if (line_time > frame_period_ && !warned_line_limit_) {
      warned_line_limit_ = true;
      std::fprintf(stderr,
                   "seat-board-sim: a %zu-byte frame takes %.0f ms at %u baud: rate limited to "
                   "%.2f Hz\n",
                   wire_bytes, line_time.count() * 1000.0, o_.baud, 1.0 / line_time.count());
    }
    peer_hung_up_ = false;  // look again at the next frame
    next_frame_ += std::chrono::duration_cast<clock::duration>(std::max(frame_period_, line_time));
    if (next_frame_ < clock::now()) next_frame_ = clock::now();  // never burst to catch up
  }

  const Options& o_;
  sim::FrameSource& source_;
  sim::SeatSource* seat_source_;  // the physics, when they are the source
  sim::BoardFirmware& board_;
  sim::PtyPort& port_;
  EventLog& events_;
  RigLine* rig_;
  sim::ActuatorState applied_;
  std::uint64_t frames_sent_ = 0;  // written while plugged in
  // Written while plugged in since the first command arrived: the agent was there to read them
  // (it answers every frame), so each one should reach its pipeline.
  std::uint64_t frames_sent_commanded_ = 0;
  // The true cabin pressure of the last sample: wall ms, kPa.
  std::optional<std::pair<double, double>> last_cabin_;
  double next_truth_wall_ms_ = 0;
  bool stdin_open_ = true;
  std::string stdin_line_;
  const clock::time_point start_ = clock::now();
  const std::chrono::duration<double> frame_period_;
  clock::time_point next_frame_ = clock::now();
  bool warned_line_limit_ = false;
  // A master with no slave open polls as hung up at once, every time: left in the poll set it
  // spins the loop until the next frame. So after a hang-up it sits out until then.
  bool peer_hung_up_ = false;
  std::uint64_t loop_wakeups_ = 0;  // in the stop event: a spinning loop shows here
  std::array<std::uint8_t, 512> rx_{};
};

int run_board_sim(const Options& o, fb::Protocol protocol) {
  install_handlers();
  sim::SeatSource* seat_source = nullptr;
  const std::unique_ptr<sim::FrameSource> source = make_source(o, seat_source);
  sim::BoardFirmware board({.protocol = protocol});
  sim::PtyPort port(o.link_path);
  const std::string protocol_text(fb::to_string(protocol));
  std::printf("seat-board-sim: %s at %.1f Hz, %u baud, on %s%s%s\n", protocol_text.c_str(),
              o.rate_hz, o.baud, port.slave_path().c_str(), o.link_path.empty() ? "" : " via ",
              o.link_path.c_str());
  std::fflush(stdout);
  EventLog events(o.events_path);
  const std::unique_ptr<RigLine> rig = open_rig(o, seat_source);
  events.write("start", format("\"pid\":%d,\"protocol\":\"%s\",\"rate_hz\":%.2f,\"pty\":\"%s\"",
                               static_cast<int>(::getpid()), protocol_text.c_str(), o.rate_hz,
                               port.slave_path().c_str()));
  BoardLoop loop(o, *source, seat_source, board, port, events, rig.get());
  loop.run();
  loop.report_stop();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simulated seat boards (MC1 + MC2) on a pseudo-terminal"};
  common::add_version_flag(app, "seat-board-sim");
  Options o;
  add_options(app, o);
  CLI11_PARSE(app, argc, argv);
  const fb::Protocol protocol = *fb::parse_protocol(o.protocol_name);
  if (o.baud == 0) o.baud = fb::default_baud(protocol);
  try {
    return run_board_sim(o, protocol);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-board-sim: %s\n", error.what());
    return 1;
  }
}
