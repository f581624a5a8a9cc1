// The serial transport over real pseudo-terminals against seat-board-sim processes: frames in
// both protocols, commands out, stale detection, unplug and replug, the board's watchdog.
#include "firmware_bridge/serial_link.hpp"

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <fstream>
#include <functional>

#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"
#include "test_support/child_process.hpp"

namespace fb = firmware_bridge;
using namespace std::chrono_literals;
using test_support::ChildProcess;

namespace {

// Runs the io_context until the condition holds or the limit passes; returns the condition.
bool run_until(boost::asio::io_context& io, const std::function<bool()>& condition,
               std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!condition() && std::chrono::steady_clock::now() < deadline) {
    io.restart();
    io.run_for(10ms);
  }
  return condition();
}

struct SimulatedBoard {
  SimulatedBoard(const std::string& protocol, std::vector<std::string> extra = {})
      : link(test_support::unique_tmp_path("seat-link-test")), process([&] {
          std::vector<std::string> argv{SEAT_BOARD_SIM, "--protocol", protocol, "--pty-link",
                                        link,           "--rate",     "40"};
          argv.insert(argv.end(), extra.begin(), extra.end());
          return argv;
        }()) {
    EXPECT_TRUE(test_support::wait_for_path(link, 5s)) << process.output();
  }
  std::string link;
  ChildProcess process;
};

struct Received {
  std::vector<fb::BoardFrame> frames;
  std::vector<fb::LinkState> states;
};

void wire(fb::SerialLink& link, Received& received) {
  link.on_frame([&](const fb::BoardFrame& frame) { received.frames.push_back(frame); });
  link.on_state([&](fb::LinkState state, std::string_view) { received.states.push_back(state); });
}

}  // namespace

TEST(SerialLink, ReadsV1FramesFromTheBoardWithoutLoss) {
  SimulatedBoard board("v1");
  boost::asio::io_context io;
  fb::SerialLink link(io, {.device = board.link, .baud = 115200},
                      fb::make_decoder(fb::Protocol::kV1));
  Received received;
  wire(link, received);
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.size() >= 20; }, 5s))
      << board.process.output();
  EXPECT_EQ(link.state(), fb::LinkState::kConnected);
  EXPECT_EQ(link.decoder_stats().dropped_total(), 0u);
  EXPECT_EQ(link.decoder_stats().lost_frames, 0u);
  for (std::size_t i = 1; i < received.frames.size(); ++i) {
    EXPECT_EQ(received.frames[i].seq, received.frames[i - 1].seq + 1);
  }
  const fb::BoardFrame& frame = received.frames.back();
  EXPECT_EQ(frame.pneumatic_channels, 4);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(frame.pressure_adc[0]), 101.3, 0.5);
  EXPECT_NEAR(fb::supply_volts_from_adc(*frame.supply_adc), 20.0, 0.1);
  EXPECT_TRUE(frame.status->never_commanded);
}

TEST(SerialLink, ReadsThesisFramesWithoutDroppingTheLineItJoinedMidway) {
  // The pty does not limit the rate, but the simulator paces frames to the line: pace it at
  // 115200 baud so the test takes a second rather than a minute.
  SimulatedBoard board("thesis", {"--baud", "115200"});
  boost::asio::io_context io;
  fb::SerialLink link(io, {.device = board.link, .baud = 115200},
                      fb::make_decoder(fb::Protocol::kThesis));
  Received received;
  wire(link, received);
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.size() >= 10; }, 5s))
      << board.process.output();
  // The link resynchronises on open: the partial first line is skipped, not counted as a drop.
  EXPECT_EQ(link.decoder_stats().dropped_total(), 0u);
  EXPECT_EQ(received.frames.back().pneumatic_channels, 3);
  EXPECT_GT(received.frames.back().conductance_us[0], 0.0f);
}

TEST(SerialLink, ReportsAStaleLinkWhenTheBoardFallsSilentAndRecovers) {
  SimulatedBoard board("v1");
  boost::asio::io_context io;
  fb::SerialLink link(io, {.device = board.link, .baud = 115200, .stale_after = 200ms},
                      fb::make_decoder(fb::Protocol::kV1));
  Received received;
  wire(link, received);
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return link.state() == fb::LinkState::kConnected; }, 5s));
  board.process.signal(SIGSTOP);  // the board hangs: the port stays open, no bytes come
  EXPECT_TRUE(run_until(
      io, [&] { return link.state() == fb::LinkState::kStale; }, 2s));
  board.process.signal(SIGCONT);
  EXPECT_TRUE(run_until(
      io, [&] { return link.state() == fb::LinkState::kConnected; }, 2s));
}

TEST(SerialLink, ReconnectsWhenTheBoardIsUnpluggedAndPluggedBack) {
  SimulatedBoard board("v1");
  boost::asio::io_context io;
  fb::SerialLink link(
      io, {.device = board.link, .baud = 115200, .reconnect_min = 20ms, .reconnect_max = 200ms},
      fb::make_decoder(fb::Protocol::kV1));
  Received received;
  wire(link, received);
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.size() >= 5; }, 5s));

  board.process.signal(SIGUSR1);  // unplug: the pty and its symlink disappear
  ASSERT_TRUE(run_until(
      io, [&] { return link.state() == fb::LinkState::kDisconnected; }, 2s));
  EXPECT_EQ(link.counters().read_errors, 1u);
  // Retrying against a missing device must not block the caller: the loop keeps turning.
  const std::size_t before = received.frames.size();
  run_until(
      io, [] { return false; }, 300ms);
  EXPECT_EQ(received.frames.size(), before);
  EXPECT_GE(link.counters().open_failures, 1u);

  board.process.signal(SIGUSR2);  // plug back in: a new pty behind the same path
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.size() >= before + 5; }, 5s))
      << board.process.output();
  EXPECT_EQ(link.state(), fb::LinkState::kConnected);
  EXPECT_EQ(link.counters().opens, 2u);
}

TEST(SerialLink, V1CommandsReachTheBoardAndItsWatchdogTripsWhenTheyStop) {
  SimulatedBoard board("v1");
  boost::asio::io_context io;
  fb::SerialLink link(io, {.device = board.link, .baud = 115200},
                      fb::make_decoder(fb::Protocol::kV1));
  Received received;
  wire(link, received);
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return link.state() == fb::LinkState::kConnected; }, 5s));

  const fb::v1::Command inflate{.seq = 42,
                                .valves = fb::kValveInlet | fb::kValveFill1,
                                .compressor_volts = 12,
                                .watchdog_ms = 200};
  ASSERT_TRUE(link.send(fb::v1::encode_command(inflate)));
  ASSERT_TRUE(run_until(
      io,
      [&] {
        const auto& s = received.frames.back().status;
        return s->applied_command_seq == 42 && s->compressor_volts == 12;
      },
      2s));
  EXPECT_EQ(received.frames.back().status->valves, fb::kValveInlet | fb::kValveFill1);
  EXPECT_FALSE(received.frames.back().status->never_commanded);

  // No further command: within the 200 ms watchdog (plus a frame) the board goes safe itself.
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.back().status->watchdog_tripped; }, 2s));
  EXPECT_EQ(received.frames.back().status->compressor_volts, 0);
  EXPECT_EQ(received.frames.back().status->valves, 0);
}

TEST(SerialLink, ThesisInflateCommandSentAfterEachLineEndRaisesTheAirSpringPressure) {
  SimulatedBoard board("thesis", {"--baud", "115200"});
  boost::asio::io_context io;
  fb::SerialLink link(io, {.device = board.link, .baud = 115200},
                      fb::make_decoder(fb::Protocol::kThesis));
  Received received;
  wire(link, received);
  const auto inflate = fb::thesis::encode_command(fb::thesis::ValveCommand::kInflate);
  // The sketch reads its two command bytes right after printing a line: answer every frame.
  link.on_frame([&](const fb::BoardFrame& frame) {
    received.frames.push_back(frame);
    link.send({inflate.begin(), inflate.end()});
  });
  link.start();
  ASSERT_TRUE(run_until(
      io, [&] { return received.frames.size() >= 2; }, 5s));
  const std::uint16_t start_adc = received.frames.front().pressure_adc[1];
  // Stand-in pneumatics fill at about 1 kPa/s at full volts: 2 kPa is ~16 counts.
  EXPECT_TRUE(run_until(
      io, [&] { return received.frames.back().pressure_adc[1] > start_adc + 10; }, 5s))
      << "air-spring 1 stayed at " << received.frames.back().pressure_adc[1];
}

TEST(CheckSerialDevice, ExplainsAMissingPathARegularFileAndANonTerminal) {
  const auto missing = fb::check_serial_device("/tmp/definitely-not-a-seat-device");
  ASSERT_TRUE(missing.has_value());
  EXPECT_NE(missing->find("No such file"), std::string::npos) << *missing;

  const std::string file = test_support::unique_tmp_path("not-a-tty");
  std::ofstream(file) << "x";
  const auto regular = fb::check_serial_device(file);
  ASSERT_TRUE(regular.has_value());
  EXPECT_NE(regular->find("not a serial device"), std::string::npos) << *regular;
  std::remove(file.c_str());

  const auto null_device = fb::check_serial_device("/dev/null");
  ASSERT_TRUE(null_device.has_value());
  EXPECT_NE(null_device->find("not a terminal"), std::string::npos) << *null_device;
}

// A pty master with no slave open polls as hung up at once: the board must wait for its next
// frame rather than spin on it (at a real-time priority a spinning board takes the machine).
TEST(SeatBoardSim, WaitsForItsNextFrameWhileNobodyIsOnItsPort) {
  const std::string link = test_support::unique_tmp_path("seat-idle-board");
  const std::string events = link + ".events.jsonl";
  constexpr int kFrames = 20;
  const test_support::RunResult run =
      test_support::run_to_end({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", link, "--rate",
                                "40", "--frames", std::to_string(kFrames), "--events", events},
                               10s);
  ASSERT_EQ(run.code, 0) << run.output;
  const std::string log = test_support::read_file(events);
  std::remove(events.c_str());
  std::remove(link.c_str());
  const std::size_t at = log.find("\"loop_wakeups\":");
  ASSERT_NE(at, std::string::npos) << log;
  const long wakeups = std::stol(log.substr(at + 15));
  // One wake-up per frame, one more where a hang-up is seen, a few for start and stop; a spin
  // is thousands.
  EXPECT_LE(wakeups, 3 * kFrames + 10) << log;
  EXPECT_GE(wakeups, kFrames);
}
