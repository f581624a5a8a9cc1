// The seat-agent process on Boost.Asio: one io_context, one thread, no busy loop.
//   SerialLink (firmware-bridge) --frames--> SeatAgent --bytes--> SerialLink
//   steady_timer every frame period --> SeatAgent::on_tick (stale data, safe command), then
//                                       every CabinLink's on_tick (the DDS link's status changes,
//                                       hub silence, resends)
//   steady_timer every status period --> every CabinLink's publish (the status file; the DDS
//                                        link only once the agent is stopping)
//   CabinLinks --requests--> handle() (lockout, mode, estop, reset, recording, status)
//   signal_set SIGINT/SIGTERM --> clean stop: the safe command until the board shows it
//                                 (bounded), then the io_context runs out and run() returns.
//   systemd (common/service_notify.hpp): READY=1 after the first valid board frame, WATCHDOG=1
//   from the frame-period timer (so a hung loop stops them), STOPPING=1 at the stop request.
//
//   boost::asio::io_context io;
//   seat_agent::AgentLog log(config.seat_id, config.logging);
//   seat_agent::AgentRuntime runtime(io, config, log);
//   runtime.start();   // throws if the control socket cannot be bound or DDS cannot start
//   io.run();
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <memory>
#include <vector>

#include "agent/agent.hpp"
#include "agent/agent_config.hpp"
#include "agent_runtime/agent_log.hpp"
#include "cabin_link/agent_cabin_link.hpp"
#include "common/service_notify.hpp"
#include "firmware_bridge/serial_link.hpp"
#include "recording/recording.hpp"

namespace seat_agent {

class DdsCabinLink;
class RigPort;

class AgentRuntime final : public AgentPort {
 public:
  AgentRuntime(boost::asio::io_context& io, const AgentConfig& config, AgentLog& log);
  ~AgentRuntime() override;

  void start();
  // What a signal does; also callable directly.
  void request_stop(std::string_view why);
  bool stopped() const { return finished_; }

  AgentReply handle(const AgentRequest& request, std::string_view origin) override;
  AgentStatus current_status() const override;
  RecordingInfo recording() const override;

 private:
  std::int64_t now_ms() const;
  void log_start();
  void start_rig();
  void start_links();  // throws if one cannot start
  void start_board_link();
  void on_frame(const firmware_bridge::BoardFrame& frame);
  void log_safe_state_command(safety::SafetyState state,
                              std::chrono::system_clock::time_point read_at,
                              std::chrono::system_clock::time_point decided_at,
                              std::chrono::system_clock::time_point written_at);
  void on_link_state(firmware_bridge::LinkState state, std::string_view why);
  void send(std::vector<std::uint8_t> bytes);
  void arm_tick();
  void arm_signals();
  void arm_publish();
  void publish();
  void finish(std::string_view how);
  CommandResult start_recording(const std::string& path);
  CommandResult stop_recording(const std::string& why);
  // Maintenance: the rig request the agent waits for goes out, a finished record is logged,
  // saved (a new calibration) and handed to the hub link. Called after every agent step.
  void service_maintenance();
  void send_rig(const RigRequest& request);
  void finish_maintenance(const MaintenanceOutcome& outcome);
  // Writes a calibration the pipeline now uses to maintenance.calibration_out (atomically), or
  // logs why not; source ("maintenance", "hub") is for the log.
  void save_calibration_out(const CalibrationSet& calibration, std::string_view source);
  void apply(const AgentRequest& r, std::string_view origin, AgentReply& reply);

  boost::asio::io_context& io_;
  AgentConfig config_;
  AgentLog& log_;
  std::chrono::steady_clock::time_point start_;
  DdsCabinLink* dds_ = nullptr;  // the hub link when lockout.source is "hub" (owned by links_)
  SeatAgent agent_;
  firmware_bridge::SerialLink link_;
  std::vector<std::unique_ptr<CabinLink>> links_;
  boost::asio::steady_timer tick_timer_;
  boost::asio::steady_timer publish_timer_;
  boost::asio::steady_timer stop_timer_;
  boost::asio::signal_set signals_;
  common::ServiceNotifier notify_;
  std::chrono::steady_clock::duration tick_period_;
  std::chrono::steady_clock::time_point next_tick_;
  std::unique_ptr<RigPort> rig_;  // maintenance.rig_device, if any
  std::optional<RigRequest> rig_in_flight_;
  std::optional<RigRequest> rig_holds_;  // what the rig last confirmed
  std::unique_ptr<RecordingWriter> recorder_;
  std::string recording_path_;
  RecordingInfo last_recording_;  // the one that ended, for status (stopped: why)
  bool stopping_ = false;
  bool finished_ = false;
};

}  // namespace seat_agent
