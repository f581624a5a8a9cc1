// The hub's side of the cabin network: one participant, a writer for each topic the hub sends
// (cabin_state, seat_command, maintenance_ack, calibration_ack, calibration_restore) and a
// reader for each topic it hears, every sample read going onto the loop's queue. Private to
// cabin_hub_runtime.
//
//   detail::HubDds dds({domain, proto::Network::kLoopback, "cabin-hub", profiles}, queue, log);
//   dds.publish(hub.tick(now_ms));
//   dds.stop_readers();  // at stop: nothing more onto the queue
#pragma once

#include <cstdint>
#include <memory>

#include "hub_events.hpp"
#include "hub_runtime/hub_log.hpp"
#include "hub_service/hub_service.hpp"
#include "proto/dds.hpp"

namespace cabin_hub::detail {

class HubDds {
 public:
  // Throws what proto's adapter throws when the participant or an endpoint cannot be made.
  HubDds(const proto::ParticipantOptions& options, EventQueue& queue, const HubLog& log);
  ~HubDds();
  HubDds(const HubDds&) = delete;
  HubDds& operator=(const HubDds&) = delete;

  // Writes everything in `out`, in its order; a failed write is logged, not retried.
  void publish(const HubOutput& out);
  // Samples the readers dropped as invalid (before the Hub saw them).
  std::uint64_t rejected() const;
  bool qos_from_xml() const { return participant_->qos_from_xml(); }
  void stop_readers();

 private:
  const HubLog& log_;
  // Declared in the order they are made; destroyed the other way round, the participant last.
  std::unique_ptr<proto::Participant> participant_;
  std::unique_ptr<proto::Publisher<cabin::CabinState>> state_pub_;
  std::unique_ptr<proto::Publisher<cabin::SeatCommand>> command_pub_;
  std::unique_ptr<proto::Publisher<cabin::MaintenanceAck>> ack_pub_;
  std::unique_ptr<proto::Publisher<cabin::CalibrationAck>> calibration_ack_pub_;
  std::unique_ptr<proto::Publisher<cabin::CalibrationRestore>> restore_pub_;
  std::unique_ptr<proto::Subscriber<cabin::SeatStatus>> status_sub_;
  std::unique_ptr<proto::Subscriber<cabin::MaintenanceRecord>> record_sub_;
  std::unique_ptr<proto::Subscriber<cabin::CommandResult>> result_sub_;
  std::unique_ptr<proto::Subscriber<cabin::CalibrationSetMsg>> calibration_sub_;
  std::unique_ptr<proto::Subscriber<cabin::CalibrationRequest>> request_sub_;
  std::unique_ptr<proto::Subscriber<cabin::SeatUnit>> unit_sub_;
};

}  // namespace cabin_hub::detail
