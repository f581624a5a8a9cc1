// DdsCabinLink: the DDS entities and the wiring of the link's parts, each one job in its own
// file beside this one:
//   dds_idl          the agent's values <-> the generated cabin types
//   dds_lockout      the hub's lockout, and its silence
//   dds_status       what goes into a status sample, and when one is due
//   dds_commands     hub commands -> agent requests, one result each
//   dds_outbox       records and calibration sets kept until the hub acknowledges them
//   dds_calibration  the start-up request for the hub's stored calibration set, and its answer
// The Impl makes the participant, the writers and the readers, posts every sample to the
// io_context's thread, drives the parts from the control tick, and turns the agent's latched
// faults and procedure outcomes into outbox entries.
#include "cabin_link/agent_dds_link.hpp"

#include <boost/asio/post.hpp>
#include <chrono>
#include <optional>
#include <variant>

#include "dds_calibration.hpp"
#include "dds_commands.hpp"
#include "dds_idl.hpp"
#include "dds_lockout.hpp"
#include "dds_outbox.hpp"
#include "dds_status.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "proto/shm_cleanup.hpp"
#include "proto/validate.hpp"

namespace seat_agent {
namespace asio = boost::asio;
using dds_link::Clock;

namespace {

template <typename T>
using Writer = std::unique_ptr<proto::Publisher<T>>;
template <typename T>
using Reader = std::unique_ptr<proto::Subscriber<T>>;

template <typename T>
Writer<T> make_writer(proto::Participant& participant) {
  return std::make_unique<proto::Publisher<T>>(participant);
}

}  // namespace

struct DdsCabinLink::Impl {
  Impl(asio::io_context& io_context, DdsLinkOptions o, Log l, MapSource m)
      : io(io_context),
        options(std::move(o)),
        log(std::move(l)),
        map(std::move(m)),
        lockout(
            options.hub_silence_ms, [this] { acknowledge_lockout(); }, log),
        status(
            {options.seat_id, std::chrono::milliseconds(options.status_period_ms),
             options.watchdog_ms},
            passenger, [this](const cabin::SeatStatus& s) { status_pub->write(s); }, log),
        commands(
            {options.seat_id, options.manual_levels, options.max_setpoint_kpa}, passenger,
            [this](const cabin::CommandResult& r) { result_pub->write(r); }, log),
        outbox(options.outbox_path, options.seat_id, log),
        requester(
            {options.seat_id, options.mat_name, std::chrono::milliseconds(options.resend_period_ms),
             boot_ms},
            [this](const cabin::CalibrationRequest& q) { request_pub->write(q); }, log) {}

  asio::io_context& io;
  DdsLinkOptions options;
  Log log;
  MapSource map;
  std::shared_ptr<bool> alive = std::make_shared<bool>(true);  // false once stopped
  AgentPort* agent = nullptr;
  const std::int64_t boot_ms = proto::wall_clock_ms();  // in record and request ids
  std::uint64_t next_record = 1;

  std::unique_ptr<proto::Participant> participant;
  Writer<cabin::SeatStatus> status_pub;
  Writer<cabin::SeatPressureMap> map_pub;
  Writer<cabin::CommandResult> result_pub;
  Writer<cabin::MaintenanceRecord> record_pub;
  Writer<cabin::CalibrationSetMsg> calibration_pub;
  Writer<cabin::CalibrationRequest> request_pub;
  Writer<cabin::SeatUnit> unit_pub;  // only when the unit is named
  Reader<cabin::CabinState> state_sub;
  Reader<cabin::SeatCommand> command_sub;
  Reader<cabin::MaintenanceAck> ack_sub;
  Reader<cabin::CalibrationAck> calibration_ack_sub;
  Reader<cabin::CalibrationRestore> restore_sub;

  dds_link::Passenger passenger;  // set by commands, reported by status
  dds_link::HubLockout lockout;
  dds_link::StatusReporter status;
  dds_link::CommandDispatch commands;
  dds_link::Outbox outbox;
  dds_link::CalibrationRequester requester;
  std::uint64_t map_seq = 0;
  Clock::time_point next_map{};
  Clock::time_point next_resend{};

  // Runs f on the io_context's thread, unless the link has stopped by then.
  template <typename F>
  void post(F f) {
    std::weak_ptr<bool> token = alive;
    asio::post(io, [token, f = std::move(f)]() mutable {
      if (auto a = token.lock(); a && *a) f();
    });
  }

  // Runs f(agent) on the io_context's thread, once the link has an agent.
  template <typename F>
  void post_to_agent(F f) {
    post([this, f = std::move(f)]() mutable {
      if (agent != nullptr) f(*agent);
    });
  }

  void start(AgentPort& port) {
    agent = &port;
    const std::optional<dds_link::OutboxDamage> damage = outbox.load(proto::wall_clock_ms());
    const proto::Network network =
        options.profile == DdsProfile::kCabin ? proto::Network::kCabin : proto::Network::kLoopback;
    if (network == proto::Network::kCabin) (void)proto::remove_stale_fastdds_shm();
    participant = std::make_unique<proto::Participant>(
        proto::ParticipantOptions{.domain_id = options.domain_id,
                                  .network = network,
                                  .name = "seat-agent-" + options.seat_id,
                                  .profiles_file = options.profiles_file,
                                  .role = proto::Role::kSeat,
                                  .seat_id = options.seat_id,
                                  .security_dir = options.security_dir,
                                  .discovery = discovery()});
    make_writers();
    make_readers();
    log_started();
    publish_unit();
    const auto now = Clock::now();
    status.start(now);
    next_map = now;
    if (damage) {
      send_record(dds_link::outbox_damage_record(*damage, outbox.path(), options.seat_id,
                                                 next_record_id(), proto::wall_clock_ms()),
                  "damaged-outbox finding");
    }
    resend_outbox();
    next_resend = now + std::chrono::milliseconds(options.resend_period_ms);
    requester.start(agent->current_status().calibration.source, now);
  }

  // The participant's discovery from the options; throws std::runtime_error naming the key.
  proto::Discovery discovery() const {
    const proto::DiscoveryMode mode =
        options.discovery == CabinDiscovery::kHubPeers ? proto::DiscoveryMode::kHubPeers
        : options.discovery == CabinDiscovery::kClient ? proto::DiscoveryMode::kClient
                                                       : proto::DiscoveryMode::kSimple;
    std::string why;
    const auto out = proto::seat_discovery(mode, options.discovery_servers, &why);
    if (!out) throw std::runtime_error("cabin.discovery_servers: " + why);
    return *out;
  }

  void make_writers() {
    status_pub = make_writer<cabin::SeatStatus>(*participant);
    map_pub = make_writer<cabin::SeatPressureMap>(*participant);
    result_pub = make_writer<cabin::CommandResult>(*participant);
    record_pub = make_writer<cabin::MaintenanceRecord>(*participant);
    calibration_pub = make_writer<cabin::CalibrationSetMsg>(*participant);
    request_pub = make_writer<cabin::CalibrationRequest>(*participant);
    if (!options.unit_serial.empty()) unit_pub = make_writer<cabin::SeatUnit>(*participant);
  }

  // Once: TRANSIENT_LOCAL keeps it for a hub that matches later, and the unit cannot change
  // while the agent runs.
  void publish_unit() {
    if (!unit_pub) return;
    cabin::SeatUnit u;
    u.seat_id(options.seat_id);
    u.unit_serial(options.unit_serial);
    u.mat_name(options.mat_name.substr(0, cabin::MAT_NAME_MAX));
    u.agent_time_ms(boot_ms);
    if (std::string why = proto::validate(u); !why.empty()) {
      log(EventLevel::kError, "cabin", "seat unit not published: " + why);
      return;
    }
    if (!unit_pub->write(u)) log(EventLevel::kError, "cabin", "seat unit not published");
  }

  // A reader of this seat's samples only. What the hub addresses to a seat is read through a
  // filter on this seat's id, applied by the hub's writers (proto::OnlySeat): other seats'
  // samples never reach this process.
  template <typename T, typename F>
  Reader<T> own_reader(F on_sample) {
    return std::make_unique<proto::Subscriber<T>>(
        *participant, proto::OnlySeat{options.seat_id},
        [on_sample](const T& sample, const proto::SampleMeta&) { on_sample(sample); },
        [this](const std::string& why) { post_rejected(why); });
  }

  void make_readers() {
    state_sub = std::make_unique<proto::Subscriber<cabin::CabinState>>(
        *participant,
        [this](const cabin::CabinState& s, const proto::SampleMeta& meta) {
          const dds_link::Arrival arrival{meta.source_time_ns, dds_link::wall_clock_ns(),
                                          meta.writer_guid};
          post_to_agent([this, s, arrival](AgentPort& a) { lockout.on_state(a, s, arrival); });
        },
        [this](const std::string& why) { post_rejected(why); });
    command_sub = own_reader<cabin::SeatCommand>([this](const cabin::SeatCommand& c) {
      post_to_agent([this, c](AgentPort& a) { commands.on_command(a, c); });
    });
    ack_sub = own_reader<cabin::MaintenanceAck>([this](const cabin::MaintenanceAck& ack) {
      post([this, ack] { outbox.acknowledge(ack); });
    });
    calibration_ack_sub =
        own_reader<cabin::CalibrationAck>([this](const cabin::CalibrationAck& ack) {
          post([this, ack] { outbox.acknowledge(ack); });
        });
    restore_sub = own_reader<cabin::CalibrationRestore>([this](const cabin::CalibrationRestore& r) {
      // 32 KiB inline: moved to the io_context's thread in a box.
      auto boxed = std::make_shared<const cabin::CalibrationRestore>(r);
      post_to_agent([this, boxed](AgentPort& a) { requester.on_restore(a, *boxed); });
    });
  }

  void post_rejected(const std::string& why) {
    post([this, why] { log(EventLevel::kWarn, "cabin", "message rejected: " + why); });
  }

  void log_started() {
    log(EventLevel::kInfo, "cabin",
        "DDS on domain " + std::to_string(options.domain_id) + " (" +
            std::string(to_string(options.profile)) + ", QoS from " +
            (participant->qos_from_xml() ? "XML" : "code defaults") + ", discovery " +
            std::string(proto::to_string(participant->discovery_mode())) + "), outbox " +
            outbox.path() + " with " + std::to_string(outbox.records().size()) + " record(s) and " +
            std::to_string(outbox.calibration_sets().size()) + " calibration set(s)");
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

  // Every control tick: hub silence first (a silent hub's lockout is in the status), then the
  // status, the map, the outbox's resends and the calibration request.
  void on_tick() {
    const auto now = Clock::now();
    lockout.on_tick(*agent, now);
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

  // The hub's lockout is applied (the agent has stepped on it): its seq goes out at once.
  void acknowledge_lockout() { status.write_if_changed(agent->current_status(), Clock::now()); }

  void write_map() {
    if (!map) return;
    std::optional<cabin::SeatPressureMap> m = dds_link::map_sample(options.seat_id, map());
    if (!m) return;
    m->sample_seq(++map_seq);
    map_pub->write(*m);
  }

  void resend_outbox() {
    for (const auto& r : outbox.records()) record_pub->write(r);
    for (const auto& c : outbox.calibration_sets()) calibration_pub->write(c);
  }

  std::string next_record_id() {
    return options.seat_id + "-" + std::to_string(boot_ms) + "-" + std::to_string(next_record++);
  }

  // A "safety" event: the faults it latched become a record for the hub.
  void on_event(const AgentEvent& e) {
    if (!participant) return;
    const std::optional<std::string> names = dds_link::latched_names(e);
    if (!names) return;
    const cabin::MaintenanceRecord r = dds_link::fault_record(
        e, *names, options.seat_id, next_record_id(), proto::wall_clock_ms());
    if (std::string why = proto::validate(r); !why.empty()) {
      log(EventLevel::kError, "cabin", "fault record not made: " + why);
      return;
    }
    send_record(r, "fault record " + r.record_id().to_string());
  }

  void on_outcome(const MaintenanceOutcome& outcome) {
    if (!participant) return;
    const std::int64_t now = proto::wall_clock_ms();  // the procedure ended just now
    const cabin::MaintenanceRecord r =
        dds_link::procedure_record(outcome.record, options.seat_id, next_record_id(), now);
    if (std::string why = proto::validate(r); !why.empty()) {
      log(EventLevel::kError, "cabin", "maintenance record not made: " + why);
      return;
    }
    send_record(
        r, std::string(to_string(outcome.record.kind)) + " record " + r.record_id().to_string());
    if (outcome.calibration) {
      queue_calibration(*outcome.calibration, r.record_id().to_string(), now);
    }
  }

  // Into the outbox (saved), then published; what names it in the log line.
  void send_record(const cabin::MaintenanceRecord& r, const std::string& what) {
    outbox.add(r);
    record_pub->write(r);
    log(EventLevel::kInfo, "cabin", what + " queued: " + r.summary().to_string());
  }

  // A passed normalization / recalibration's new set: to the hub through the outbox.
  void queue_calibration(const CalibrationSet& cal, const std::string& record_id,
                         std::int64_t now_ms) {
    const auto made = dds_link::calibration_set(cal, options.seat_id, record_id, now_ms);
    if (const auto* why = std::get_if<std::string>(&made)) {
      log(EventLevel::kError, "cabin",
          "calibration set " + dds_link::calibration_set_id(record_id) + " not sent: " + *why);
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
  if (impl_->participant) impl_->on_tick();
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
