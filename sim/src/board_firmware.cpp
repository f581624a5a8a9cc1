#include "sim/board_firmware.hpp"

#include "firmware_bridge/thesis_protocol.hpp"

namespace sim {
namespace fb = firmware_bridge;

BoardFirmware::BoardFirmware(Config config) : config_(config) {}

void BoardFirmware::receive(std::span<const std::uint8_t> bytes, std::uint32_t now_ms) {
  if (config_.protocol == fb::Protocol::kThesis) {
    for (const std::uint8_t byte : bytes) {
      if (thesis_rx_.size() >= kThesisRxBufferBytes) {
        ++counters_.rx_overflow_bytes;  // the UART interrupt has nowhere to put it
        continue;
      }
      thesis_rx_.push_back(byte);
    }
    return;
  }
  command_decoder_.feed(bytes, [&](const fb::v1::Command& command) { apply_v1(command, now_ms); });
}

void BoardFirmware::apply_v1(const fb::v1::Command& command, std::uint32_t now_ms) {
  if (!fb::v1::command_is_valid(command)) {
    ++counters_.commands_rejected;  // an invalid command does not feed the watchdog either
    return;
  }
  ++counters_.commands_applied;
  actuators_.valves = command.valves;
  actuators_.compressor_volts = command.compressor_volts;
  actuators_.watchdog_tripped = false;
  actuators_.never_commanded = false;
  applied_command_seq_ = command.seq;
  last_command_ms_ = now_ms;
  watchdog_ms_ = command.watchdog_ms;
}

void BoardFirmware::go_safe() {
  actuators_.valves = 0;
  actuators_.compressor_volts = 0;
}

void BoardFirmware::tick(std::uint32_t now_ms) {
  if (config_.protocol != fb::Protocol::kV1 || actuators_.never_commanded ||
      actuators_.watchdog_tripped) {
    return;
  }
  if (now_ms - last_command_ms_ > watchdog_ms_) {
    go_safe();
    actuators_.watchdog_tripped = true;
    ++counters_.watchdog_trips;
  }
}

void BoardFirmware::read_thesis_command() {
  // if (Serial.available() > 0) { incoming[0] = Serial.read(); incoming[1] = Serial.read(); }
  if (thesis_rx_.empty()) return;
  const int b0 = thesis_rx_.front();
  thesis_rx_.pop_front();
  int b1 = -1;  // Serial.read() on an empty buffer
  if (!thesis_rx_.empty()) {
    b1 = thesis_rx_.front();
    thesis_rx_.pop_front();
  }
  const auto command = fb::thesis::interpret_command(b0, b1);
  if (!command) {
    ++counters_.commands_rejected;  // the sketch leaves its outputs as they were
    return;
  }
  ++counters_.commands_applied;
  actuators_.never_commanded = false;
  // MC2 per thesis Table 4-7, read as D2 inlet, D3/D4 fill, D5/D6 vent, D7 compressor.
  switch (*command) {
    case fb::thesis::ValveCommand::kClose:
      go_safe();
      break;
    case fb::thesis::ValveCommand::kDeflate:
      actuators_.valves = fb::kValveVent1 | fb::kValveVent2;
      actuators_.compressor_volts = 0;
      break;
    case fb::thesis::ValveCommand::kInflate:
      actuators_.valves = fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2;
      actuators_.compressor_volts = config_.thesis_inflate_volts;
      break;
  }
}

std::vector<std::uint8_t> BoardFirmware::frame(const RawSample& sample, std::uint32_t now_ms) {
  ++counters_.frames;
  if (config_.protocol == fb::Protocol::kThesis) {
    const std::array<std::uint16_t, fb::thesis::kPressureFields> pressures{
        sample.pressure_adc[0], sample.pressure_adc[1], sample.pressure_adc[2]};
    const std::string line = fb::thesis::encode_frame(sample.fsr_adc, pressures);
    read_thesis_command();
    return {line.begin(), line.end()};
  }
  tick(now_ms);
  fb::v1::MatFrame frame;
  frame.seq = frame_seq_++;
  frame.board_time_ms = now_ms;
  frame.status.applied_command_seq = applied_command_seq_;
  frame.status.valves = actuators_.valves;
  frame.status.compressor_volts = actuators_.compressor_volts;
  frame.status.watchdog_tripped = actuators_.watchdog_tripped;
  frame.status.never_commanded = actuators_.never_commanded;
  frame.fsr_adc = sample.fsr_adc;
  frame.pressure_adc = sample.pressure_adc;
  frame.supply_adc = sample.supply_adc;
  std::vector<std::uint8_t> wire = fb::v1::encode_mat_frame(frame);
  // After power-up (or a replug) the first byte is a delimiter: whatever partial block the host's
  // decoder holds ends there instead of swallowing this frame (docs/protocol-v1.md, resync rule).
  if (counters_.frames == 1) wire.insert(wire.begin(), 0x00);
  return wire;
}

}  // namespace sim
