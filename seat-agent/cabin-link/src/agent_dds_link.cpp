#include "cabin_link/agent_dds_link.hpp"

#include <algorithm>
#include <boost/asio/post.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "dds_calibration.hpp"
#include "dds_commands.hpp"
#include "dds_idl.hpp"
#include "dds_outbox.hpp"
#include "dds_status.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "proto/shm_cleanup.hpp"

namespace seat_agent {
namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;
using dds_link::bounded;
using dds_link::calibration_set;
using dds_link::calibration_set_id;
using dds_link::fault_record;
using dds_link::latched_names;
using dds_link::lockout_request;
using dds_link::map_sample;
using dds_link::procedure_record;

namespace {

AgentRequest request_of(AgentRequest::Kind kind) {
  AgentRequest r;
  r.kind = kind;
  return r;
}

}  // namespace

struct DdsCabinLink::Impl {
  Impl(asio::io_context& io_context, DdsLinkOptions o, Log l, MapSource m)
      : io(io_context),
        options(std::move(o)),
        log(std::move(l)),
        map(std::move(m)),
        alive(std::make_shared<bool>(true)),
        status(
            {options.seat_id, std::chrono::milliseconds(options.status_period_ms),
             options.watchdog_ms},
            passenger, [this](const cabin::SeatStatus& sample) { status_pub->write(sample); }, log),
        commands(
            {options.seat_id, options.manual_levels, options.max_setpoint_kpa}, passenger,
            [this](const cabin::CommandResult& result) { result_pub->write(result); }, log),
        outbox(options.outbox_path, options.seat_id, log),
        requester(
            {options.seat_id, options.mat_name, std::chrono::milliseconds(options.resend_period_ms),
             boot_ms},
            [this](const cabin::CalibrationRequest& q) { request_pub->write(q); }, log) {}

  asio::io_context& io;
  DdsLinkOptions options;
  Log log;
  MapSource map;
  std::shared_ptr<bool> alive;  // false once stopped: posted handlers do nothing
  AgentPort* agent = nullptr;
  const std::int64_t boot_ms = proto::wall_clock_ms();  // in record and request ids

  std::unique_ptr<proto::Participant> participant;
  std::unique_ptr<proto::Publisher<cabin::SeatStatus>> status_pub;
  std::unique_ptr<proto::Publisher<cabin::SeatPressureMap>> map_pub;
  std::unique_ptr<proto::Publisher<cabin::CommandResult>> result_pub;
  std::unique_ptr<proto::Publisher<cabin::MaintenanceRecord>> record_pub;
  std::unique_ptr<proto::Publisher<cabin::CalibrationSetMsg>> calibration_pub;
  std::unique_ptr<proto::Publisher<cabin::CalibrationRequest>> request_pub;
  std::unique_ptr<proto::Subscriber<cabin::CabinState>> state_sub;
  std::unique_ptr<proto::Subscriber<cabin::SeatCommand>> command_sub;
  std::unique_ptr<proto::Subscriber<cabin::MaintenanceAck>> ack_sub;
  std::unique_ptr<proto::Subscriber<cabin::CalibrationAck>> calibration_ack_sub;
  std::unique_ptr<proto::Subscriber<cabin::CalibrationRestore>> restore_sub;

  // Lockout from the hub.
  std::optional<Clock::time_point> last_state_at;
  bool applied = false;  // the agent holds the hub's lockout (not unknown)
  bool hub_active = false;
  cabin::LockoutReason hub_reason = cabin::LOCKOUT_NONE;
  std::uint32_t hub_seq = 0;

  // Status and map.
  dds_link::Passenger passenger;
  dds_link::StatusReporter status;
  std::uint64_t map_seq = 0;
  Clock::time_point next_map{};
  Clock::time_point next_resend{};
  dds_link::CommandDispatch commands;

  // Records and calibration sets, until the hub acknowledges them.
  dds_link::Outbox outbox;
  // The start-up request for the hub's stored calibration set (while on the factory default).
  dds_link::CalibrationRequester requester;
  std::uint64_t next_record = 1;

  template <typename F>
  void post(F f) {
    std::weak_ptr<bool> token = alive;
    asio::post(io, [token, f = std::move(f)]() mutable {
      if (auto a = token.lock(); a && *a) f();
    });
  }

  void start(AgentPort& port) {
    agent = &port;
    outbox.load();
    const proto::Network network =
        options.profile == DdsProfile::kCabin ? proto::Network::kCabin : proto::Network::kLoopback;
    if (network == proto::Network::kCabin) (void)proto::remove_stale_fastdds_shm();
    participant = std::make_unique<proto::Participant>(proto::ParticipantOptions{
        options.domain_id, network, "seat-agent-" + options.seat_id, options.profiles_file});
    status_pub = std::make_unique<proto::Publisher<cabin::SeatStatus>>(*participant);
    map_pub = std::make_unique<proto::Publisher<cabin::SeatPressureMap>>(*participant);
    result_pub = std::make_unique<proto::Publisher<cabin::CommandResult>>(*participant);
    record_pub = std::make_unique<proto::Publisher<cabin::MaintenanceRecord>>(*participant);
    calibration_pub = std::make_unique<proto::Publisher<cabin::CalibrationSetMsg>>(*participant);
    request_pub = std::make_unique<proto::Publisher<cabin::CalibrationRequest>>(*participant);
    const auto rejected = [this](const std::string& why) {
      post([this, why] { log(EventLevel::kWarn, "cabin", "message rejected: " + why); });
    };
    // What the hub addresses to a seat is read through a filter on this seat's id, applied by
    // the hub's writers (proto::OnlySeat): other seats' samples never reach this process.
    const proto::OnlySeat own{options.seat_id};
    state_sub = std::make_unique<proto::Subscriber<cabin::CabinState>>(
        *participant,
        [this](const cabin::CabinState& s, const proto::SampleMeta& meta) {
          const Arrival arrival{meta.source_time_ns, wall_clock_ns()};
          post([this, s, arrival] { on_state(s, arrival); });
        },
        rejected);
    command_sub = std::make_unique<proto::Subscriber<cabin::SeatCommand>>(
        *participant, own,
        [this](const cabin::SeatCommand& c, const proto::SampleMeta&) {
          post([this, c] {
            if (agent) commands.on_command(*agent, c);
          });
        },
        rejected);
    ack_sub = std::make_unique<proto::Subscriber<cabin::MaintenanceAck>>(
        *participant, own,
        [this](const cabin::MaintenanceAck& a, const proto::SampleMeta&) {
          post([this, a] { outbox.acknowledge(a); });
        },
        rejected);
    calibration_ack_sub = std::make_unique<proto::Subscriber<cabin::CalibrationAck>>(
        *participant, own,
        [this](const cabin::CalibrationAck& a, const proto::SampleMeta&) {
          post([this, a] { outbox.acknowledge(a); });
        },
        rejected);
    restore_sub = std::make_unique<proto::Subscriber<cabin::CalibrationRestore>>(
        *participant, own,
        [this](const cabin::CalibrationRestore& r, const proto::SampleMeta&) {
          // 32 KiB inline: moved to the io_context's thread in a box.
          auto boxed = std::make_shared<const cabin::CalibrationRestore>(r);
          post([this, boxed] {
            if (agent) requester.on_restore(*agent, *boxed);
          });
        },
        rejected);
    log(EventLevel::kInfo, "cabin",
        "DDS on domain " + std::to_string(options.domain_id) + " (" +
            std::string(to_string(options.profile)) + ", QoS from " +
            (participant->qos_from_xml() ? "XML" : "code defaults") + "), outbox " + outbox.path() +
            " with " + std::to_string(outbox.records().size()) + " record(s) and " +
            std::to_string(outbox.calibration_sets().size()) + " calibration set(s)");
    const auto now = Clock::now();
    status.start(now);
    next_map = now;
    next_resend = now;
    resend_outbox();
    next_resend = now + std::chrono::milliseconds(options.resend_period_ms);
    requester.start(agent->current_status().calibration.source, now);
  }

  void stop() {
    if (!participant) return;
    *alive = false;
    // Readers first: no callback outlives what it uses.
    restore_sub.reset();
    calibration_ack_sub.reset();
    ack_sub.reset();
    command_sub.reset();
    state_sub.reset();
    request_pub.reset();
    calibration_pub.reset();
    record_pub.reset();
    result_pub.reset();
    map_pub.reset();
    status_pub.reset();
    participant.reset();
  }

  void poll() {
    const auto now = Clock::now();
    // Hub silence: locked.
    if (applied && last_state_at &&
        now - *last_state_at > std::chrono::milliseconds(options.hub_silence_ms)) {
      applied = false;
      agent->handle(request_of(AgentRequest::Kind::kLockoutUnknown), "hub");
      log(EventLevel::kWarn, "cabin",
          "no CabinState from the hub for " + std::to_string(options.hub_silence_ms) +
              " ms: lockout unknown, the seat is held locked");
    }
    const AgentStatus s = agent->current_status();
    status.on_tick(s, now);
    if (now >= next_map) {
      write_map();
      next_map = now + std::chrono::milliseconds(options.map_period_ms);
    }
    if (now >= next_resend) {
      resend_outbox();
      next_resend = now + std::chrono::milliseconds(options.resend_period_ms);
    }
    requester.on_tick(s.calibration.source, request_pub->matched(), now);
  }

  void write_map() {
    if (!map) return;
    std::optional<cabin::SeatPressureMap> m = map_sample(options.seat_id, map());
    if (!m) return;
    m->sample_seq(++map_seq);
    map_pub->write(*m);
  }

  // When a hub sample was written (the hub's clock) and reached this process (ours): on one
  // host, or clocks kept in step, their difference is the network's part of an acknowledgement.
  struct Arrival {
    std::int64_t written_ns = 0;
    std::int64_t arrived_ns = 0;
  };
  static std::int64_t wall_clock_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  }

  void on_state(const cabin::CabinState& s, const Arrival& arrival) {
    const std::int64_t picked_ns = wall_clock_ns();  // this loop got to it
    if (!agent) return;
    const bool was_silent = last_state_at.has_value() && !applied;
    last_state_at = Clock::now();
    if (applied && s.lockout_seq() == hub_seq && s.lockout_active() == hub_active &&
        s.lockout_reason() == hub_reason) {
      return;
    }
    const AgentReply reply = agent->handle(lockout_request(s), "hub");
    if (!reply.result.ok) {
      log(EventLevel::kWarn, "cabin", "hub lockout not applied: " + reply.result.error);
      return;
    }
    applied = true;
    hub_seq = s.lockout_seq();
    hub_active = s.lockout_active();
    hub_reason = s.lockout_reason();
    if (was_silent) log(EventLevel::kInfo, "cabin", "the hub is heard again");
    // The agent has stepped on it already (AgentRuntime::handle): acknowledge now.
    status.write_if_changed(agent->current_status(), Clock::now());
    // Where a slow acknowledgement's time went: on the way here, or in this seat (waiting for
    // this loop to get to it, then the supervisor's step, the board command and the status
    // written). cabin-sim reads these lines.
    char timing[192];
    std::snprintf(
        timing, sizeof timing,
        "lockout seq %u acknowledged: hub_to_seat_ms=%.3f in_seat_ms=%.3f handoff_ms=%.3f",
        s.lockout_seq(), static_cast<double>(arrival.arrived_ns - arrival.written_ns) / 1e6,
        static_cast<double>(wall_clock_ns() - arrival.arrived_ns) / 1e6,
        static_cast<double>(picked_ns - arrival.arrived_ns) / 1e6);
    log(EventLevel::kInfo, "lockout_ack", timing);
  }

  void on_event(const AgentEvent& e) {
    if (!participant) return;  // (only "safety" events are posted here)
    const std::optional<std::string> names = latched_names(e);
    if (!names) return;
    const cabin::MaintenanceRecord r =
        fault_record(e, *names, options.seat_id, next_record_id(), proto::wall_clock_ms());
    if (std::string why = proto::validate(r); !why.empty()) {
      log(EventLevel::kError, "cabin", "fault record not made: " + why);
      return;
    }
    outbox.add(r);
    record_pub->write(r);
    log(EventLevel::kInfo, "cabin",
        "fault record " + r.record_id().to_string() + " queued: " + r.summary().to_string());
  }

  void resend_outbox() {
    for (const auto& r : outbox.records()) record_pub->write(r);
    for (const auto& c : outbox.calibration_sets()) calibration_pub->write(c);
  }

  std::string next_record_id() {
    return options.seat_id + "-" + std::to_string(boot_ms) + "-" + std::to_string(next_record++);
  }

  void on_outcome(const MaintenanceOutcome& outcome) {
    if (!participant) return;
    const std::int64_t now = proto::wall_clock_ms();  // the procedure ended just now
    const cabin::MaintenanceRecord r =
        procedure_record(outcome.record, options.seat_id, next_record_id(), now);
    if (std::string why = proto::validate(r); !why.empty()) {
      log(EventLevel::kError, "cabin", "maintenance record not made: " + why);
      return;
    }
    outbox.add(r);
    record_pub->write(r);
    log(EventLevel::kInfo, "cabin",
        std::string(to_string(outcome.record.kind)) + " record " + r.record_id().to_string() +
            " queued: " + r.summary().to_string());
    if (outcome.calibration)
      queue_calibration(*outcome.calibration, r.record_id().to_string(), now);
  }

  // A passed normalization / recalibration's new set: to the hub through the outbox.
  void queue_calibration(const CalibrationSet& cal, const std::string& record_id,
                         std::int64_t now_ms) {
    const auto made = calibration_set(cal, options.seat_id, record_id, now_ms);
    if (const auto* why = std::get_if<std::string>(&made)) {
      log(EventLevel::kError, "cabin",
          "calibration set " + calibration_set_id(record_id) + " not sent: " + *why);
      return;
    }
    const auto& m = std::get<cabin::CalibrationSetMsg>(made);
    outbox.add(m);
    calibration_pub->write(m);
    log(EventLevel::kInfo, "cabin",
        "calibration set " + m.set_id().to_string() + " ('" + cal.id + "', " +
            std::to_string(m.calibration_json().size()) + " bytes) queued for the hub");
  }
};

DdsCabinLink::DdsCabinLink(asio::io_context& io, DdsLinkOptions options, Log log, MapSource map)
    : impl_(std::make_unique<Impl>(io, std::move(options), std::move(log), std::move(map))) {}

DdsCabinLink::~DdsCabinLink() { impl_->stop(); }

void DdsCabinLink::start(AgentPort& agent) { impl_->start(agent); }

void DdsCabinLink::publish(const AgentStatus& status, const RecordingInfo& /*recording*/) {
  if (impl_->participant && status.stopping) impl_->status.write(status);  // the last word
}

void DdsCabinLink::on_tick() {
  if (impl_->participant) impl_->poll();
}

void DdsCabinLink::stop() { impl_->stop(); }

void DdsCabinLink::on_agent_event(const AgentEvent& event) {
  if (event.name != "safety") return;
  // Called from inside the supervisor's step, before its command has gone to the board: the
  // fault record (the outbox file rewritten, a sample published) waits until it has. It cost a
  // decompressing seat's vent up to 20 ms, 30 seats writing their records at once.
  impl_->post([impl = impl_.get(), event] { impl->on_event(event); });
}

void DdsCabinLink::on_maintenance_outcome(const MaintenanceOutcome& outcome) {
  impl_->on_outcome(outcome);
}

std::size_t DdsCabinLink::outbox_size() const { return impl_->outbox.records().size(); }

}  // namespace seat_agent
