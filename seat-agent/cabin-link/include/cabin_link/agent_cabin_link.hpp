// How the world outside the seat talks to the agent: the events the agent consumes (lockout,
// commands, passenger profiles) arrive as AgentRequests, and the agent publishes its AgentStatus
// every status period. A CabinLink adapts one transport to that. There are two: LocalCabinLink
// (the Unix control socket and the status file, agent_local_link.hpp), always there, and
// DdsCabinLink (the cabin hub over DDS, agent_dds_link.hpp), there when lockout.source is hub.
// The loop does not change when a link is added: the runtime holds a list of links.
//
//   class DdsCabinLink final : public seat_agent::CabinLink {
//     std::string_view name() const override { return "hub"; }
//     void start(AgentPort& agent) override { ...on CabinState: agent.handle(lockout, "hub") }
//     void publish(const AgentStatus& s, const RecordingInfo&) override {
//       if (s.stopping) writer.write(to_idl(s));  // the last word; the rest goes out on_tick
//     }
//     void on_tick() override {
//       // status changed: writer.write(to_idl(agent.current_status()))
//       // hub silent past its deadline: agent.handle({.kind = kLockoutUnknown}, "hub")
//     }
//     void stop() override { ...readers, writers, participant }
//   };
//
// With the hub the hub is the lockout source and its silence means locked; the runtime refuses
// lockout requests from any other origin than the configured source (lockout.source).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "agent/agent.hpp"
#include "control/lumbar_controller.hpp"
#include "safety/safety_supervisor.hpp"

namespace seat_agent {

struct AgentRequest {
  enum class Kind : std::uint8_t {
    kStatus,
    kLockout,         // active, reason, seq
    kLockoutUnknown,  // the source went silent: locked
    kMode,            // mode, optional level
    kLevel,           // level (switches to manual)
    kPreference,      // preference
    kEmergencyStop,
    kReset,
    kRecord,  // path
    kRecordStop,
    kMaintain,            // maintenance
    kRestoreCalibration,  // calibration: the hub's stored set (SeatAgent::restore_calibration)
  };
  Kind kind = Kind::kStatus;
  bool active = false;
  safety::LockoutReason reason = safety::LockoutReason::kCrew;
  std::optional<std::uint32_t> seq;
  // kLockout from the hub: whether the hub's CabinState says the cabin is depressurized (the
  // supervisor vents on it whatever the seat's own readings say).
  std::optional<bool> hub_depressurized;
  ControlMode mode = ControlMode::kAuto;
  std::optional<int> level;
  PassengerPreference preference;
  std::string path;
  MaintenanceKind maintenance = MaintenanceKind::kZeroCheck;
  StoredCalibration calibration;
};
std::string_view to_string(AgentRequest::Kind kind);

struct RecordingInfo {
  bool active = false;
  std::string path;
  std::uint64_t frames = 0;
  std::uint64_t bytes = 0;
  std::uint64_t max_bytes = 0;  // recording.max_bytes
  std::string stopped;          // why the last recording ended: "record-stop", "size cap ..."
};

struct AgentReply {
  CommandResult result;
  std::optional<AgentStatus> status;       // kStatus
  std::optional<RecordingInfo> recording;  // kRecord, kRecordStop, kStatus
};

// What a link may call on the agent. Called from the io_context's thread only.
class AgentPort {
 public:
  virtual ~AgentPort() = default;
  virtual AgentReply handle(const AgentRequest& request, std::string_view origin) = 0;
  virtual AgentStatus current_status() const = 0;
  virtual RecordingInfo recording() const = 0;
};

class CabinLink {
 public:
  virtual ~CabinLink() = default;
  virtual std::string_view name() const = 0;
  // Begin delivering requests to agent (kept until stop()). Throws if the link cannot start.
  virtual void start(AgentPort& agent) = 0;
  // Every status period, and once more when stopping.
  virtual void publish(const AgentStatus& status, const RecordingInfo& recording) = 0;
  // Every control tick (rate_hz), after the tick's command has gone to the board. A link that
  // watches for changes does it here rather than on a timer of its own: 30 seats' timers waking
  // apart cost the cabin's two cores more than the work they did.
  virtual void on_tick() {}
  virtual void stop() = 0;
};

}  // namespace seat_agent
