// The technician's calibration rig as a device on its own serial line, in simulation: it serves
// the rig line protocol (docs/seat-agent.md "Maintenance rig protocol") and presses the requested
// loads on the simulated seat's mat (SeatModel::set_rig_target_n), ramping at the actuator's
// 20 N/s like sim::CalibrationRig. Pure: bytes and model steps in, answer lines out.
//
//   sim::RigServer rig(seat_source.model());
//   for (const std::string& line : rig.receive(bytes)) rig_port.write(line);   // requests
//   seat_source.sample(now_ms, actuators);                                    // the seat steps
//   for (const std::string& line : rig.poll()) rig_port.write(line);         // deferred answers
//
// Requests (one line each, LF or CR LF): "LOAD NONE", "LOAD UNIFORM <N>", "LOAD SENSOR <id> <N>",
// "PING". Answers: "OK <the request>" once the load is reached (LOAD) or at once (PING),
// "ERR <why>" for a request it will not serve. "ABORT <why>" when it drops a held load by itself
// (a passenger sat down on the rig).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "sim/rig.hpp"
#include "sim/seat_model.hpp"

namespace sim {

// One parsed request line.
struct RigCommand {
  enum class Kind : std::uint8_t { kPing, kNone, kUniform, kSensor };
  Kind kind = Kind::kPing;
  int sensor_id = 0;
  double load_n = 0;
};
// The command, or why the line is not one ("bad request: ...").
std::optional<RigCommand> parse_rig_line(std::string_view line, std::string& why);

class RigServer {
 public:
  // The rig cannot press harder than the FSR's F_max (98.1 N) on any sensor.
  static constexpr double kMaxLoadN = 98.1;
  static constexpr std::size_t kMaxLineBytes = 128;

  explicit RigServer(SeatModel& seat, RigParams params = {});

  // Bytes from the line; returns the answers due at once (each ends in "\n").
  std::vector<std::string> receive(std::span<const std::uint8_t> bytes);
  // After each model step: the OK of a load that is now reached, or ABORT when a passenger sat
  // on a held load (the rig releases it).
  std::vector<std::string> poll();
  // One request line without its end; the answer if due at once (empty: it comes from poll()).
  std::string request(std::string_view line);

  bool holding_load() const { return loaded_; }
  // What the rig was last asked to press, as its request text ("LOAD UNIFORM 1.57").
  const std::string& current() const { return current_; }

 private:
  SeatModel& seat_;
  RigParams params_;
  std::string buffer_;
  bool discarding_ = false;  // inside an over-long line
  std::string current_ = "LOAD NONE";
  std::optional<std::string> pending_ok_;
  bool loaded_ = false;
};

}  // namespace sim
