// The simulated boards' firmware as timelines with time passed in: the v1 watchdog, command
// validation, and the thesis sketch's once-per-frame two-byte command read.
#include "sim/board_firmware.hpp"

#include <gtest/gtest.h>

#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace fb = firmware_bridge;
using sim::BoardFirmware;

namespace {

std::vector<std::uint8_t> command_bytes(std::uint16_t seq, std::uint8_t valves, std::uint8_t volts,
                                        std::uint16_t watchdog_ms) {
  return fb::v1::encode_command(
      {.seq = seq, .valves = valves, .compressor_volts = volts, .watchdog_ms = watchdog_ms});
}

fb::BoardFrame decode_v1(const std::vector<std::uint8_t>& wire) {
  fb::v1::V1Decoder decoder;
  fb::BoardFrame out;
  decoder.feed(wire, [&](const fb::BoardFrame& frame) { out = frame; });
  EXPECT_EQ(decoder.stats().frames, 1u);
  return out;
}

}  // namespace

TEST(BoardFirmwareV1, HoldsTheSafeStateUntilTheFirstValidCommand) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  const fb::BoardFrame frame = decode_v1(board.frame({}, 0));
  EXPECT_TRUE(frame.status->never_commanded);
  EXPECT_EQ(frame.status->valves, 0);
  EXPECT_EQ(frame.status->compressor_volts, 0);
}

TEST(BoardFirmwareV1, AppliesACommandAndEchoesItsSequence) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  board.receive(command_bytes(7, fb::kValveInlet | fb::kValveFill2, 9, 300), 100);
  const fb::BoardFrame frame = decode_v1(board.frame({}, 120));
  EXPECT_EQ(frame.status->applied_command_seq, 7);
  EXPECT_EQ(frame.status->valves, fb::kValveInlet | fb::kValveFill2);
  EXPECT_EQ(frame.status->compressor_volts, 9);
  EXPECT_FALSE(frame.status->never_commanded);
}

TEST(BoardFirmwareV1, WatchdogStopsTheCompressorAndClosesValvesWhenCommandsStop) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  // t = 0: inflate with a 300 ms watchdog.
  board.receive(command_bytes(1, fb::kValveInlet | fb::kValveFill1, 15, 300), 0);
  // t = 300: exactly the period, still running.
  board.tick(300);
  EXPECT_EQ(board.actuators().compressor_volts, 15);
  // t = 301: past the period with no valid command -> safe state, reported.
  board.tick(301);
  EXPECT_EQ(board.actuators().compressor_volts, 0);
  EXPECT_EQ(board.actuators().valves, 0);
  EXPECT_TRUE(board.actuators().watchdog_tripped);
  EXPECT_EQ(board.counters().watchdog_trips, 1u);
  // t = 400: a new valid command clears the trip.
  board.receive(command_bytes(2, fb::kValveVent1, 0, 300), 400);
  EXPECT_FALSE(board.actuators().watchdog_tripped);
  EXPECT_EQ(board.actuators().valves, fb::kValveVent1);
}

TEST(BoardFirmwareV1, CommandsRepeatedEachFrameKeepTheWatchdogFed) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  for (std::uint32_t t = 0; t <= 2000; t += 40) {  // 25 Hz for 2 s
    board.receive(command_bytes(static_cast<std::uint16_t>(t), fb::kValveInlet, 5, 100), t);
    board.tick(t + 39);
  }
  EXPECT_FALSE(board.actuators().watchdog_tripped);
  EXPECT_EQ(board.counters().watchdog_trips, 0u);
}

TEST(BoardFirmwareV1, RejectsAnInvalidCommandAndItDoesNotFeedTheWatchdog) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  board.receive(command_bytes(1, fb::kValveInlet, 10, 200), 0);
  board.receive(command_bytes(2, fb::kValveInlet, 16, 200), 150);  // 16 V: beyond 15
  board.receive(command_bytes(3, 0x20, 0, 200), 160);              // unknown valve bit
  board.receive(command_bytes(4, fb::kValveInlet, 10, 10), 170);   // watchdog below 50 ms
  EXPECT_EQ(board.counters().commands_rejected, 3u);
  EXPECT_EQ(board.actuators().compressor_volts, 10);
  board.tick(201);  // 201 ms after the last VALID command
  EXPECT_TRUE(board.actuators().watchdog_tripped);
}

TEST(BoardFirmwareV1, LosesOnlyTheCommandThatGarbageRanIntoAndAppliesTheNext) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  // Line noise without a trailing delimiter joins the next command's block: CRC fails, both go.
  const std::vector<std::uint8_t> noise{0x13, 0x00, 0xFF, 0x42, 0x00, 0x01};
  board.receive(noise, 0);
  board.receive(command_bytes(5, fb::kValveVent2, 0, 500), 10);
  EXPECT_EQ(board.counters().commands_applied, 0u);
  // The host repeats its wanted state every frame, so the next one gets through.
  board.receive(command_bytes(6, fb::kValveVent2, 0, 500), 50);
  EXPECT_EQ(board.actuators().valves, fb::kValveVent2);
  EXPECT_EQ(board.counters().commands_applied, 1u);
}

TEST(BoardFirmwareV1, StartsItsFirstFrameWithADelimiterSoTheHostResynchronises) {
  BoardFirmware board({.protocol = fb::Protocol::kV1});
  const auto first = board.frame({}, 0);
  const auto second = board.frame({}, 40);
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.front(), 0x00);
  EXPECT_EQ(first.size(), second.size() + 1);
}

TEST(BoardFirmwareThesis, ReadsTwoCommandBytesAfterEachFrameAsTheSketchDoes) {
  BoardFirmware board({.protocol = fb::Protocol::kThesis});
  const std::string inflate_then_deflate = "1101";
  board.receive({reinterpret_cast<const std::uint8_t*>(inflate_then_deflate.data()), 4}, 0);
  board.frame({}, 0);  // reads "11"
  EXPECT_EQ(board.actuators().valves, fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2);
  EXPECT_EQ(board.actuators().compressor_volts, fb::kMaxCompressorVolts);
  board.frame({}, 40);  // reads "01": a frame late, as a host that sent two at once learns
  EXPECT_EQ(board.actuators().valves, fb::kValveVent1 | fb::kValveVent2);
  EXPECT_EQ(board.actuators().compressor_volts, 0);
  board.frame({}, 80);  // nothing waiting: outputs stay
  EXPECT_EQ(board.actuators().valves, fb::kValveVent1 | fb::kValveVent2);
}

TEST(BoardFirmwareThesis, UnknownBytesLeaveTheOutputsAsTheyWere) {
  BoardFirmware board({.protocol = fb::Protocol::kThesis});
  const std::string commands = "11x9";
  board.receive({reinterpret_cast<const std::uint8_t*>(commands.data()), 4}, 0);
  board.frame({}, 0);
  board.frame({}, 40);
  EXPECT_EQ(board.actuators().compressor_volts, fb::kMaxCompressorVolts);
  EXPECT_EQ(board.counters().commands_rejected, 1u);
}

TEST(BoardFirmwareThesis, DropsBytesBeyondTheSketchs64ByteReceiveBuffer) {
  BoardFirmware board({.protocol = fb::Protocol::kThesis});
  const std::vector<std::uint8_t> flood(100, '0');
  board.receive(flood, 0);
  EXPECT_EQ(board.counters().rx_overflow_bytes, 100u - BoardFirmware::kThesisRxBufferBytes);
}

TEST(BoardFirmwareThesis, PrintsOneWholeLinePerFrame) {
  BoardFirmware board({.protocol = fb::Protocol::kThesis});
  sim::RawSample sample;
  sample.fsr_adc.fill(512);
  sample.pressure_adc = {700, 710, 720, 0};
  const auto wire = board.frame(sample, 0);
  fb::thesis::ThesisDecoder decoder;
  fb::BoardFrame out;
  decoder.feed(wire, [&](const fb::BoardFrame& frame) { out = frame; });
  ASSERT_EQ(decoder.stats().frames, 1u);
  EXPECT_EQ(out.pressure_adc[2], 720);
  EXPECT_NEAR(out.conductance_us[0], fb::conductance_us_from_adc(512), 0.5);
}
