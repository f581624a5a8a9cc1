#include "internal/hub_dds.hpp"

#include <string>
#include <utility>
#include <vector>

#include "proto/samples.hpp"

namespace cabin_hub::detail {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;

// Each sample written; a refused one is logged with its topic and the fields that name it.
template <typename T, typename Naming>
void write_each(proto::Publisher<T>& pub, const std::vector<T>& samples, const char* topic,
                Naming naming, const HubLog& log) {
  for (const T& sample : samples) {
    if (pub.write(sample)) continue;
    json fields = naming(sample);
    fields["topic"] = topic;
    log.event(Level::kError, "dds_write_failed", std::move(fields));
  }
}

// A reader whose every valid sample goes onto the queue as made by `to_event`.
template <typename T, typename ToEvent>
std::unique_ptr<proto::Subscriber<T>> reader(proto::Participant& participant, EventQueue& queue,
                                             const HubLog& log, ToEvent to_event) {
  return std::make_unique<proto::Subscriber<T>>(
      participant,
      [&queue, to_event](const T& sample, const proto::SampleMeta&) {
        (void)queue.push(to_event(sample));  // a full queue counts it; the loop logs the count
      },
      [&log](const std::string& why) {
        log.event(Level::kWarn, "message_rejected", {{"why", why}, {"by", "dds"}});
      });
}

template <typename T>
Event as_is(const T& sample) {
  return sample;
}

}  // namespace

HubDds::HubDds(const proto::ParticipantOptions& options, EventQueue& queue, const HubLog& log)
    : log_(log),
      participant_(std::make_unique<proto::Participant>(options)),
      state_pub_(std::make_unique<proto::Publisher<cabin::CabinState>>(*participant_)),
      command_pub_(std::make_unique<proto::Publisher<cabin::SeatCommand>>(*participant_)),
      ack_pub_(std::make_unique<proto::Publisher<cabin::MaintenanceAck>>(*participant_)),
      calibration_ack_pub_(
          std::make_unique<proto::Publisher<cabin::CalibrationAck>>(*participant_)),
      restore_pub_(std::make_unique<proto::Publisher<cabin::CalibrationRestore>>(*participant_)),
      status_sub_(reader<cabin::SeatStatus>(*participant_, queue, log,
                                            [](const cabin::SeatStatus& s) -> Event {
                                              return ReceivedStatus{s, proto::wall_clock_ms()};
                                            })),
      record_sub_(reader<cabin::MaintenanceRecord>(*participant_, queue, log,
                                                   as_is<cabin::MaintenanceRecord>)),
      result_sub_(
          reader<cabin::CommandResult>(*participant_, queue, log, as_is<cabin::CommandResult>)),
      calibration_sub_(reader<cabin::CalibrationSetMsg>(
          *participant_, queue, log,
          [](const cabin::CalibrationSetMsg& c) -> Event {
            return std::make_shared<const cabin::CalibrationSetMsg>(c);
          })),
      request_sub_(reader<cabin::CalibrationRequest>(*participant_, queue, log,
                                                     as_is<cabin::CalibrationRequest>)),
      unit_sub_(reader<cabin::SeatUnit>(*participant_, queue, log, as_is<cabin::SeatUnit>)) {}

HubDds::~HubDds() = default;

void HubDds::publish(const HubOutput& out) {
  const auto none = [](const auto&) { return json::object(); };
  write_each(*state_pub_, out.states, "cabin_state", none, log_);
  write_each(
      *command_pub_, out.commands, "seat_command",
      [](const cabin::SeatCommand& c) {
        return json{{"command_id", c.command_id().to_string()}};
      },
      log_);
  write_each(
      *ack_pub_, out.acks, "maintenance_ack",
      [](const cabin::MaintenanceAck& a) {
        return json{{"record_id", a.record_id().to_string()}};
      },
      log_);
  write_each(
      *calibration_ack_pub_, out.calibration_acks, "calibration_ack",
      [](const cabin::CalibrationAck& a) {
        return json{{"set_id", a.set_id().to_string()}};
      },
      log_);
  write_each(
      *restore_pub_, out.calibration_restores, "calibration_restore",
      [](const cabin::CalibrationRestore& r) {
        return json{{"seat", r.seat_id().to_string()}};
      },
      log_);
}

std::uint64_t HubDds::rejected() const {
  std::uint64_t n = 0;
  if (status_sub_) n += status_sub_->rejected();
  if (record_sub_) n += record_sub_->rejected();
  if (result_sub_) n += result_sub_->rejected();
  if (calibration_sub_) n += calibration_sub_->rejected();
  if (request_sub_) n += request_sub_->rejected();
  if (unit_sub_) n += unit_sub_->rejected();
  return n;
}

// The newest reader first, as the destructor would.
void HubDds::stop_readers() {
  unit_sub_.reset();
  request_sub_.reset();
  calibration_sub_.reset();
  result_sub_.reset();
  record_sub_.reset();
  status_sub_.reset();
}

}  // namespace cabin_hub::detail
