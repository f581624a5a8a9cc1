// Framed binary protocol v1 for new boards (docs/protocol-v1.md gives it byte by byte).
//
// Every message is COBS-stuffed and ends with one 0x00 delimiter; inside, the payload ends with a
// CRC-16/CCITT-FALSE (big-endian) over all payload bytes before it. All integers little-endian.
//
// Board -> host, MatFrame (type 0x01), 111 payload bytes:
//   version u8 = 1 | type u8 | seq u16 | board_time_ms u32 | applied_command_seq u16 |
//   status u16 (bits 0-4 valves, 5 watchdog tripped, 6 never commanded, 8-11 compressor volts) |
//   77 x 10-bit samples packed LSB-first (72 FSRs by sensor ID, cabin, air-spring 1,
//   air-spring 2, inlet, supply) in 97 bytes | crc16
// Host -> board, Command (type 0x10), 11 payload bytes:
//   version u8 = 1 | type u8 | seq u16 | valves u8 | compressor_volts u8 (0..15) |
//   watchdog_ms u16 (50..5000) | reserved u8 = 0 | crc16
//
//   std::vector<std::uint8_t> wire = v1::encode_command({.seq = 7, .valves = kValveInlet});
//   V1Decoder decoder;  decoder.feed(bytes, on_frame);
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "firmware_bridge/decoder.hpp"

namespace firmware_bridge::v1 {

inline constexpr std::uint8_t kVersion = 1;
inline constexpr std::uint8_t kTypeMatFrame = 0x01;
inline constexpr std::uint8_t kTypeCommand = 0x10;
inline constexpr std::uint32_t kDefaultBaud = 115200;
inline constexpr std::size_t kSampleCount = kFsrCount + kMaxPneumaticChannels + 1;  // + supply
inline constexpr std::size_t kPackedSampleBytes = (kSampleCount * 10 + 7) / 8;      // 97
inline constexpr std::size_t kMatFramePayloadBytes = 1 + 1 + 2 + 4 + 2 + 2 + kPackedSampleBytes + 2;
inline constexpr std::size_t kCommandPayloadBytes = 1 + 1 + 2 + 1 + 1 + 2 + 1 + 2;
inline constexpr std::uint16_t kMinWatchdogMs = 50;
inline constexpr std::uint16_t kMaxWatchdogMs = 5000;
// Longest stuffed message plus delimiter: payload + 1 COBS overhead byte per 254 + 0x00.
inline constexpr std::size_t kMaxWireBytes = kMatFramePayloadBytes + 2 + 1;

struct MatFrame {
  std::uint16_t seq = 0;
  std::uint32_t board_time_ms = 0;
  BoardStatus status;
  std::array<std::uint16_t, kFsrCount> fsr_adc{};                   // sensor ID order
  std::array<std::uint16_t, kMaxPneumaticChannels> pressure_adc{};  // PneumaticChannel order
  std::uint16_t supply_adc = 0;
};

struct Command {
  std::uint16_t seq = 0;
  std::uint8_t valves = 0;            // ValveBit mask
  std::uint8_t compressor_volts = 0;  // 0..15 V, integer as the motor controller takes it
  std::uint16_t watchdog_ms = 500;    // board goes safe if no valid command within this
};

// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor.
std::uint16_t crc16(std::span<const std::uint8_t> bytes);

// COBS (Cheshire & Baker 1999). encode appends to out without the trailing delimiter.
// A block that ends exactly after a full 254-byte run gets no extra 01 code byte.
void cobs_encode(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out);
// Decodes one stuffed block (no delimiter inside); nullopt if the stuffing is invalid. An empty
// block is invalid too: the encoding of no bytes is 01.
std::optional<std::vector<std::uint8_t>> cobs_decode(std::span<const std::uint8_t> in);

// Whole wire messages: stuffed, with the 0x00 delimiter.
// encode_mat_frame saturates what the format cannot carry: samples above 1023 are sent as 1023,
// compressor volts above 15 as 15, and valve bits outside kAllValvesMask are dropped.
std::vector<std::uint8_t> encode_mat_frame(const MatFrame& frame);
// encode_command sends the values as given, valid or not (the board checks them), so tests and
// the simulator can send the commands a board must reject.
std::vector<std::uint8_t> encode_command(const Command& command);

// Validation of a decoded command as the board applies it (volts <= 15, watchdog in range,
// no unknown valve bits).
bool command_is_valid(const Command& command);

// Decodes board -> host MatFrames. Tracks sequence gaps (lost_frames) and restarts.
// Sequence: delta = seq - last seq (mod 2^16); 1 is the next frame, 2..32767 counts delta - 1
// lost frames, 0 (duplicate) or 32768..65535 (jump back) counts a restart and tracking starts
// again from that seq (the frame is still delivered; its unwrapped seq is seq itself).
class V1Decoder final : public Decoder {
 public:
  V1Decoder();
  void feed(std::span<const std::uint8_t> bytes, const FrameCallback& on_frame) override;
  const DecoderStats& stats() const override { return stats_; }
  Protocol protocol() const override { return Protocol::kV1; }
  // Skip, uncounted, up to the next delimiter: the bytes before it are the tail of a frame whose
  // start we never saw.
  void resync() override {
    block_.clear();
    overlong_ = true;
  }

 private:
  void finish_block(std::span<const std::uint8_t> stuffed, const FrameCallback& on_frame);
  void track_sequence(std::uint16_t seq);

  std::vector<std::uint8_t> block_;  // stuffed bytes since the last delimiter
  bool overlong_ = false;  // discarding up to the next delimiter (overlong block, or resync)
  std::optional<std::uint16_t> last_seq_;
  std::uint32_t seq_high_ = 0;  // unwrapping of the 16-bit sequence: wraps since the last restart
  DecoderStats stats_;
  BoardFrame frame_;
  std::array<std::uint8_t, kMaxWireBytes> payload_{};  // COBS-decoded block, reused
};

// Decodes host -> board Commands (used by the board emulator and simulator).
class CommandDecoder {
 public:
  using CommandCallback = std::function<void(const Command&)>;
  CommandDecoder();
  void feed(std::span<const std::uint8_t> bytes, const CommandCallback& on_command);
  const DecoderStats& stats() const { return stats_; }

 private:
  void finish_block(std::span<const std::uint8_t> stuffed, const CommandCallback& on_command);

  std::vector<std::uint8_t> block_;
  bool overlong_ = false;
  DecoderStats stats_;
  std::array<std::uint8_t, kMaxWireBytes> payload_{};  // COBS-decoded block, reused
};

}  // namespace firmware_bridge::v1
