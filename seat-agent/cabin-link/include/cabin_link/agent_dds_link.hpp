// The DDS CabinLink: the seat-agent on the cabin network (docs/cabin-network.md,
// docs/seat-agent.md "Cabin link"). Over proto's Participant/Publisher/Subscriber:
//   cabin_state (TRANSIENT_LOCAL)  -> lockout requests with origin "hub"; no CabinState for
//                                     hub_silence_ms -> lockout unknown (locked)
//   seat_command (this seat only)  -> passenger preference, mode, reset, maintenance (started or
//                                     refused with the reason); one CommandResult per command_id
//   seat_status                    <- at once after a lockout change, on change (checked
//                                     every control tick) and at 2 Hz
//   seat_map                       <- at 1 Hz
//   maintenance_record             <- a "fault" record whenever the supervisor latches a fault,
//                                     a procedure's record when it ends; kept in a JSON outbox
//                                     file and re-published every second until the hub's
//                                     MaintenanceAck names it
//   maintenance_ack                -> drops the record from the outbox
//   calibration_set                <- a passed normalization / recalibration's new set, through
//                                     the same outbox, re-published until calibration_ack names it
//   calibration_ack                -> drops the set from the outbox
//   calibration_request            <- at start, while the seat runs on its mat's factory default:
//                                     repeated (backing off to 30 s) until answered
//   calibration_restore            -> the answer: the hub's latest set for this seat, applied
//                                     (AgentRequest kRestoreCalibration) or refused with the reason
//
// Threads: DDS callbacks run on Fast DDS threads and only copy the sample into a handler posted
// to the io_context (boost::asio::post); everything else, the AgentPort calls included, runs on
// the io_context's one thread. The link has no timer of its own: status changes, hub silence,
// the pressure map, resends and the calibration request's repeats are all checked on the agent's
// control tick (CabinLink::on_tick), so each of these runs at most one tick period late.
//
//   seat_agent::DdsCabinLink dds(io, options, log, [&]() -> const PressureMap& { return map; });
//   dds.start(runtime);                 // throws std::runtime_error (DDS, outbox)
//   dds.on_tick();                      // every control tick, after the board's command
//   dds.on_agent_event(event);          // the agent's events: latched faults become records
//   dds.on_maintenance_outcome(outcome);  // a procedure ended: its record to the hub
#pragma once

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "agent/agent_config.hpp"
#include "cabin_link/agent_cabin_link.hpp"
#include "sensing/pressure_map.hpp"

namespace seat_agent {

struct DdsLinkOptions {
  std::string seat_id;
  int domain_id = 0;
  DdsProfile profile = DdsProfile::kLoopback;
  std::string profiles_file;  // empty: $FASTRTPS_DEFAULT_PROFILES_FILE, else code defaults
  std::string security_dir;   // the seat's node directory from cabin-pki; empty: no DDS Security
  CabinDiscovery discovery = CabinDiscovery::kSimple;
  std::string
      discovery_servers;  // "address:port,...": the servers (kClient), hub nodes (kHubPeers)
  std::int64_t hub_silence_ms = 3000;
  std::string outbox_path;  // JSON file of unacknowledged maintenance records and calibration sets
  std::string mat_name;     // the seat's mat, named in a calibration request and a SeatUnit
  std::string unit_serial;  // the seat unit, published once as a SeatUnit; empty: none published
  std::int64_t status_period_ms = 500;
  std::int64_t map_period_ms = 1000;
  std::int64_t resend_period_ms = 1000;
  int manual_levels = 10;  // to turn a manual kPa into the agent's level
  double max_setpoint_kpa = 5.5;
  std::int64_t watchdog_ms = 250;  // the v1 board's: it stops itself this long after a command
};

class DdsCabinLink final : public CabinLink {
 public:
  using Log = std::function<void(EventLevel, std::string, std::string)>;  // level, event, text
  using MapSource = std::function<const PressureMap&()>;
  DdsCabinLink(boost::asio::io_context& io, DdsLinkOptions options, Log log, MapSource map);
  ~DdsCabinLink() override;

  std::string_view name() const override { return "hub"; }
  void start(AgentPort& agent) override;
  void publish(const AgentStatus& status, const RecordingInfo& recording) override;
  void on_tick() override;  // status change detection, hub silence, resends
  void stop() override;

  // Every event of the agent (called on the io_context's thread). A latched fault's record is
  // made once the current handler has returned: the step's command reaches the board first.
  void on_agent_event(const AgentEvent& event);
  // A maintenance procedure ended (finished or aborted): its record goes out via the outbox.
  void on_maintenance_outcome(const MaintenanceOutcome& outcome);
  std::size_t outbox_size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace seat_agent
