#include "agent_runtime/agent_runtime.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "agent_runtime/rig_port.hpp"
#include "cabin_link/agent_dds_link.hpp"
#include "cabin_link/agent_local_link.hpp"
#include "common/config_table.hpp"
#include "common/files.hpp"
#include "common/local_control.hpp"
#include "recording/files.hpp"

namespace seat_agent {
namespace asio = boost::asio;
namespace fb = firmware_bridge;
using Clock = std::chrono::steady_clock;

namespace {

// A clean stop waits for the board to show the safe command at most this many frame periods
// (thesis: the "00" follows one line and is applied while the next is printed), and at least
// kMinStopWaitMs.
constexpr double kStopWaitPeriods = 2.5;
constexpr double kMinStopWaitMs = 1000.0;

AgentLinkState agent_state(fb::LinkState state) {
  switch (state) {
    case fb::LinkState::kDisconnected:
      return AgentLinkState::kDisconnected;
    case fb::LinkState::kConnected:
      return AgentLinkState::kConnected;
    case fb::LinkState::kStale:
      return AgentLinkState::kStale;
  }
  return AgentLinkState::kDisconnected;
}

DdsLinkOptions dds_options(const AgentConfig& config) {
  DdsLinkOptions options;
  options.seat_id = config.seat_id;
  options.domain_id = config.cabin.domain_id;
  options.profile = config.cabin.dds_profile;
  options.profiles_file = config.cabin.profiles_file;
  options.security_dir = config.cabin.insecure ? std::string{} : config.security_dir();
  options.discovery = config.cabin.discovery;
  options.discovery_servers = config.cabin.discovery_servers;
  options.hub_silence_ms = config.cabin.hub_silence_ms;
  options.outbox_path = config.outbox_path();
  options.mat_name = config.mat.name;
  options.unit_serial = config.unit_serial;
  options.manual_levels = config.controller.manual_levels;
  options.max_setpoint_kpa = config.controller.max_setpoint_kpa;
  options.watchdog_ms = config.watchdog_ms;
  return options;
}

}  // namespace

AgentRuntime::AgentRuntime(asio::io_context& io, const AgentConfig& config, AgentLog& log)
    : io_(io),
      config_(config),
      log_(log),
      start_(Clock::now()),
      agent_(config_,
             [this](const AgentEvent& event) {
               log_.write(event);
               if (dds_ != nullptr) dds_->on_agent_event(event);  // latched faults -> records
             }),
      link_(io,
            {.device = config_.device,
             .baud = config_.effective_baud(),
             .stale_after = std::chrono::milliseconds(config_.stale_after_ms)},
            fb::make_decoder(config_.protocol)),
      tick_timer_(io),
      publish_timer_(io),
      stop_timer_(io),
      signals_(io, SIGINT, SIGTERM),
      notify_(common::ServiceNotifier::from_environment([this](const std::string& error) {
        log_.write(EventLevel::kWarn, "notify_failed", {{"error", error}});
      })),
      tick_period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double, std::milli>(1000.0 / config_.rate_hz))) {}

AgentRuntime::~AgentRuntime() {
  for (auto& link : links_) link->stop();
  dds_ = nullptr;
}

std::int64_t AgentRuntime::now_ms() const {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - start_).count();
}

void AgentRuntime::start() {
  log_start();
  start_rig();
  start_links();
  start_board_link();
  arm_signals();
  next_tick_ = Clock::now();
  arm_tick();
  publish();
  arm_publish();
}

// What this run is configured with, and a missing calibration file.
void AgentRuntime::log_start() {
  const std::string calibration_id =
      config_.calibration ? config_.calibration->id : std::string("thesis default (from mat)");
  const AgentStatus at_start = agent_.status();
  log_.write(EventLevel::kInfo, "start",
             {{"config", config_.origin},
              {"device", config_.device},
              {"protocol", std::string(fb::to_string(config_.protocol))},
              {"baud", static_cast<std::int64_t>(config_.effective_baud())},
              {"rate_hz", config_.rate_hz},
              {"frame_period_ms", config_.frame_period_ms()},
              {"watchdog_ms", static_cast<std::int64_t>(config_.watchdog_ms)},
              {"stale_after_ms", config_.stale_after_ms},
              {"mat", config_.mat.name},
              {"calibration", calibration_id},
              {"calibration_source", std::string(to_string(at_start.calibration.source))},
              {"creep", config_.sensing.creep.enabled},
              {"mode", std::string(to_string(config_.initial_mode))},
              {"lockout_source", std::string(to_string(config_.lockout.source))},
              {"lockout_initially", std::string(to_string(config_.lockout.initially))},
              {"control_socket", config_.control_socket_path()},
              {"status_file", config_.status_file_path()},
              {"rig_device", config_.maintenance.rig_device},
              {"calibration_out", config_.calibration_out_path()}});
  if (config_.calibration_file_absent) {
    log_.write(EventLevel::kWarn, "calibration",
               {{"action", std::string("absent")},
                {"path", config_.calibration_file},
                {"cause", std::string("no such file: the mat's factory default, until the hub's "
                                      "stored set for this seat arrives (lockout.source hub)")}});
  }
}

void AgentRuntime::start_rig() {
  if (config_.maintenance.rig_device.empty()) return;
  rig_ =
      std::make_unique<RigPort>(io_, config_.maintenance.rig_device, config_.maintenance.rig_baud,
                                std::chrono::milliseconds(config_.maintenance.rig_timeout_ms));
  rig_->on_abort([this](std::string why) {
    rig_holds_.reset();
    if (agent_.maintenance_running()) agent_.abort_maintenance(why, now_ms());
    service_maintenance();
  });
}

// The local link always; the DDS link to the hub when the hub is the lockout source.
void AgentRuntime::start_links() {
  if (config_.default_control_socket()) {
    const std::string dir =
        std::filesystem::path(config_.control_socket_path()).parent_path().string();
    if (auto error = common::ensure_private_directory(dir)) {
      throw std::runtime_error("control socket directory " + *error);
    }
  }
  common::PermissionPolicy policy(::geteuid());
  try {
    policy = common::PermissionPolicy::resolve(config_.control_groups, "control.", ::geteuid());
  } catch (const common::ParameterError& e) {
    throw std::runtime_error(config_.origin + ": " + e.what());
  }
  links_.push_back(std::make_unique<LocalCabinLink>(
      io_, config_.control_socket_path(), config_.status_file_path(),
      [this](EventLevel level, std::string event,
             std::vector<std::pair<std::string, FieldValue>> fields) {
        log_.write(level, std::move(event), std::move(fields));
      },
      std::move(policy)));
  if (config_.lockout.source == LockoutSource::kHub) {
    auto dds = std::make_unique<DdsCabinLink>(
        io_, dds_options(config_),
        [this](EventLevel level, std::string event, std::string text) {
          log_.write(level, std::move(event), {{"message", std::move(text)}});
        },
        [this]() -> const PressureMap& { return agent_.pressure_map(); });
    dds_ = dds.get();
    links_.push_back(std::move(dds));
  }
  for (auto& link : links_) link->start(*this);
}

void AgentRuntime::start_board_link() {
  link_.on_frame([this](const fb::BoardFrame& frame) { on_frame(frame); });
  link_.on_state([this](fb::LinkState state, std::string_view why) { on_link_state(state, why); });
  if (auto problem = fb::check_serial_device(config_.device)) {
    log_.write(
        EventLevel::kWarn, "link",
        {{"to", std::string("disconnected")}, {"cause", *problem + "; retrying with back-off"}});
  }
  link_.start();
}

void AgentRuntime::arm_signals() {
  // A second signal while waiting for the board ends the wait.
  signals_.async_wait([this](const boost::system::error_code& ec, int signal) {
    if (ec || finished_) return;
    request_stop(signal == SIGINT ? "SIGINT" : "SIGTERM");
    if (!finished_) arm_signals();
  });
}

void AgentRuntime::send(std::vector<std::uint8_t> bytes) {
  if (!bytes.empty()) link_.send(std::move(bytes));
}

void AgentRuntime::on_frame(const fb::BoardFrame& frame) {
  const auto read_at = std::chrono::system_clock::now();
  const std::int64_t t = now_ms();
  const safety::SafetyState before = agent_.decision().state;
  std::vector<std::uint8_t> command = agent_.on_frame(frame, t);
  const safety::SafetyState after = agent_.decision().state;
  notify_.ready();  // the seat is under the agent's control from its first valid frame
  // Timed only when the frame put the seat in a safe state: one clock read per frame otherwise.
  const bool entered_safe_state = after != before && safety::is_safe_state(after);
  const auto decided_at = entered_safe_state ? std::chrono::system_clock::now() : read_at;
  send(std::move(command));
  if (entered_safe_state) {
    log_safe_state_command(after, read_at, decided_at, std::chrono::system_clock::now());
  }
  service_maintenance();
  if (recorder_ && !recorder_->write(frame, static_cast<double>(t), &agent_.pressure_map())) {
    (void)stop_recording("size cap reached: recording.max_bytes " +
                         std::to_string(config_.recording.max_bytes) + " bytes");
  }
  if (stopping_ && agent_.stop_confirmed()) finish("the board applied the safe command");
}

// How fast the seat reacted to the frame that put it in a safe state: the frame read, the
// supervisor's decision, the command handed to the port (written at once unless queued_writes
// says another is ahead of it). cabin-sim splits a vent's time with it (docs/cabin-sim.md,
// "Where a vent's time goes"); a technician reads it as the seat's own part of a reaction.
void AgentRuntime::log_safe_state_command(safety::SafetyState state,
                                          std::chrono::system_clock::time_point read_at,
                                          std::chrono::system_clock::time_point decided_at,
                                          std::chrono::system_clock::time_point written_at) {
  using Ms = std::chrono::duration<double, std::milli>;
  const double read_wall_ms = Ms(read_at.time_since_epoch()).count();
  const double decide_ms = Ms(decided_at - read_at).count();
  const double write_ms = Ms(written_at - decided_at).count();
  char text[192];
  std::snprintf(text, sizeof text,
                "%s: command to the board: frame_read_wall_ms=%.3f decide_ms=%.3f write_ms=%.3f "
                "queued_writes=%zu",
                std::string(safety::to_string(state)).c_str(), read_wall_ms, decide_ms, write_ms,
                link_.queued_writes());
  log_.write(EventLevel::kInfo, "safe_state_command",
             {{"state", std::string(safety::to_string(state))}, {"message", std::string(text)}});
}

void AgentRuntime::on_link_state(fb::LinkState state, std::string_view why) {
  agent_.on_link_state(agent_state(state), why, now_ms());
  service_maintenance();
  if (stopping_ && state == fb::LinkState::kDisconnected) {
    finish("link lost while stopping");
  }
}

void AgentRuntime::arm_tick() {
  next_tick_ += tick_period_;
  tick_timer_.expires_at(next_tick_);
  tick_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || finished_) return;
    notify_.tick(Clock::now());
    agent_.update_link_stats(current_status().link_stats);
    send(agent_.on_tick(now_ms()));
    for (auto& link : links_) link->on_tick();
    service_maintenance();
    if (Clock::now() > next_tick_ + tick_period_) next_tick_ = Clock::now();  // never burst
    arm_tick();
  });
}

void AgentRuntime::arm_publish() {
  publish_timer_.expires_after(std::chrono::milliseconds(config_.paths.status_period_ms));
  publish_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || finished_) return;
    publish();
    arm_publish();
  });
}

void AgentRuntime::publish() {
  const AgentStatus status = current_status();
  const RecordingInfo rec = recording();
  for (auto& link : links_) link->publish(status, rec);
}

AgentStatus AgentRuntime::current_status() const {
  AgentStatus s = agent_.status();
  LinkStats& l = s.link_stats;
  l.decoder = link_.decoder_stats();
  l.opens = link_.counters().opens;
  l.open_failures = link_.counters().open_failures;
  l.read_errors = link_.counters().read_errors;
  l.writes = link_.counters().writes;
  l.writes_dropped = link_.counters().writes_dropped;
  return s;
}

RecordingInfo AgentRuntime::recording() const {
  const auto cap = static_cast<std::uint64_t>(config_.recording.max_bytes);
  if (!recorder_)
    return {false, last_recording_.path,   last_recording_.frames, last_recording_.bytes,
            cap,   last_recording_.stopped};
  return {true, recording_path_, recorder_->frames_written(), recorder_->bytes_written(), cap, {}};
}

void AgentRuntime::request_stop(std::string_view why) {
  if (finished_) return;
  if (stopping_) {
    finish("second stop request");
    return;
  }
  stopping_ = true;
  notify_.stopping();
  log_.write(EventLevel::kInfo, "stopping", {{"cause", std::string(why)}});
  send(agent_.begin_stop(now_ms()));
  service_maintenance();  // a running procedure ends (aborted): its record, the rig released
  if (link_.state() == fb::LinkState::kDisconnected) {
    finish(config_.protocol == fb::Protocol::kV1
               ? "link down: nothing to send; the board's watchdog stops it"
               : "link down: nothing to send");
    return;
  }
  const double wait_ms = std::max(kMinStopWaitMs, kStopWaitPeriods * config_.frame_period_ms());
  stop_timer_.expires_after(std::chrono::milliseconds(std::llround(wait_ms)));
  stop_timer_.async_wait([this, wait_ms](const boost::system::error_code& ec) {
    if (ec || finished_) return;
    finish("the board did not confirm the safe command within " +
           std::to_string(std::llround(wait_ms)) + " ms");
  });
}

void AgentRuntime::finish(std::string_view how) {
  if (finished_) return;
  finished_ = true;
  const AgentStatus s = current_status();
  log_.write(
      agent_.stop_confirmed() ? EventLevel::kInfo : EventLevel::kWarn, "stopped",
      {{"cause", std::string(how)},
       {"confirmed", agent_.stop_confirmed()},
       {"frames", static_cast<std::int64_t>(s.frames)},
       {"commands", static_cast<std::int64_t>(s.commands)},
       {"decoder_dropped", static_cast<std::int64_t>(s.link_stats.decoder.dropped_total())}});
  if (recorder_) stop_recording("the agent stopped");
  service_maintenance();  // a procedure the stop aborted still leaves its record
  publish();
  for (auto& link : links_) link->stop();
  link_.stop();
  boost::system::error_code ignored;
  signals_.cancel(ignored);
  tick_timer_.cancel();
  publish_timer_.cancel();
  stop_timer_.cancel();
  log_.flush();
  io_.stop();
}

CommandResult AgentRuntime::start_recording(const std::string& path) {
  if (recorder_) {
    return CommandResult::failure("already recording to " + recording_path_ +
                                  " (record-stop first)");
  }
  // Only inside recording.directory, and only a new file: a control request must not be able to
  // write over the agent's own files or anything else its user may write.
  const common::ConfinedFile file = common::create_file_in(config_.recording_directory(), path);
  if (file.fd < 0) return CommandResult::failure("record: " + file.error);
  try {
    recorder_ = std::make_unique<RecordingWriter>(
        file.fd, file.path,
        RecordingHeader{
            config_.mat.name, config_.calibration ? config_.calibration->id : std::string(),
            "seat-agent seat " + config_.seat_id + ", " +
                std::string(fb::to_string(config_.protocol)) + " on " + config_.device});
  } catch (const std::exception& error) {
    return CommandResult::failure(error.what());
  }
  recorder_->set_limit(static_cast<std::uint64_t>(config_.recording.max_bytes));
  recording_path_ = file.path;
  log_.write(EventLevel::kInfo, "recording",
             {{"action", std::string("start")}, {"path", file.path}});
  return {true, {}, "recording raw frames and pressures to " + file.path};
}

CommandResult AgentRuntime::stop_recording(const std::string& why) {
  if (!recorder_) return CommandResult::failure("not recording");
  recorder_->flush();
  const std::size_t frames = recorder_->frames_written();
  last_recording_ = {false, recording_path_, frames, recorder_->bytes_written(), 0, why};
  recorder_.reset();
  log_.write(EventLevel::kInfo, "recording",
             {{"action", std::string("stop")},
              {"path", recording_path_},
              {"frames", static_cast<std::int64_t>(frames)},
              {"cause", why}});
  CommandResult result{true, {}, std::to_string(frames) + " frames written to " + recording_path_};
  recording_path_.clear();
  return result;
}

void AgentRuntime::service_maintenance() {
  if (rig_ && !finished_) {
    const std::optional<RigRequest> wanted = agent_.pending_rig_request();
    if (wanted && !(rig_in_flight_ && *rig_in_flight_ == *wanted)) send_rig(*wanted);
  }
  if (std::optional<MaintenanceOutcome> outcome = agent_.take_maintenance_outcome()) {
    finish_maintenance(*outcome);
  }
}

void AgentRuntime::send_rig(const RigRequest& request) {
  rig_in_flight_ = request;
  rig_->send(request, [this, request](bool ok, std::string text) {
    if (finished_) return;
    rig_in_flight_.reset();
    if (ok) {
      rig_holds_ = request;
      agent_.rig_applied(request, now_ms());
    } else {
      rig_holds_.reset();
      if (agent_.maintenance_running()) {
        agent_.abort_maintenance(text, now_ms());
      } else {
        log_.write(EventLevel::kWarn, "maintenance",
                   {{"action", std::string("rig")}, {"cause", text}});
      }
    }
    service_maintenance();
  });
}

void AgentRuntime::finish_maintenance(const MaintenanceOutcome& outcome) {
  const MaintenanceRecord& r = outcome.record;
  log_.write(r.passed ? EventLevel::kInfo : EventLevel::kWarn, "maintenance",
             {{"action", std::string("record")},
              {"kind", std::string(to_string(r.kind))},
              {"passed", r.passed},
              {"record", r.to_json_text()}});
  // The rig lets go of the mat once nothing needs it (best effort: a failure is only logged).
  if (rig_ && !finished_ && (rig_in_flight_ || (rig_holds_ && *rig_holds_ != RigRequest{}))) {
    send_rig(RigRequest{});
  }
  if (outcome.calibration) save_calibration_out(*outcome.calibration, "maintenance");
  if (dds_ != nullptr) dds_->on_maintenance_outcome(outcome);
}

void AgentRuntime::save_calibration_out(const CalibrationSet& calibration,
                                        std::string_view source) {
  const std::string path = config_.calibration_out_path();
  if (path.empty()) {
    log_.write(EventLevel::kWarn, "calibration",
               {{"id", calibration.id},
                {"source", std::string(source)},
                {"cause", std::string("applied but not saved: maintenance.calibration_out is "
                                      "empty")}});
    return;
  }
  // Temporary file + rename: a crash never leaves half a calibration behind. By hand rather than
  // with common::write_file_atomically: save_calibration_file is the one writer of calibration
  // files (it validates the set, then writes it) and takes a path, not text.
  const std::string tmp = path + ".tmp";
  try {
    save_calibration_file(tmp, calibration);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      throw CalibrationError(path + ": cannot replace it");
    }
    log_.write(EventLevel::kInfo, "calibration",
               {{"id", calibration.id},
                {"source", std::string(source)},
                {"path", path},
                {"cause", std::string("saved; set calibration to this file to load it at "
                                      "start")}});
  } catch (const std::exception& error) {
    std::remove(tmp.c_str());
    log_.write(EventLevel::kError, "calibration",
               {{"id", calibration.id},
                {"source", std::string(source)},
                {"path", path},
                {"cause", std::string("applied but not saved: ") + error.what()}});
  }
}

AgentReply AgentRuntime::handle(const AgentRequest& r, std::string_view origin) {
  using K = AgentRequest::Kind;
  AgentReply reply;
  if (r.kind == K::kStatus) {
    reply.status = current_status();
    reply.recording = recording();
    return reply;
  }
  if (stopping_) {
    reply.result = CommandResult::failure("the agent is stopping");
    return reply;
  }
  const bool lockout_request = r.kind == K::kLockout || r.kind == K::kLockoutUnknown;
  const std::string_view source = to_string(config_.lockout.source);
  if (lockout_request && origin != source) {
    reply.result =
        CommandResult::failure("the lockout source is " + std::string(source) +
                               " (lockout.source); " + std::string(origin) + " may not set it");
    return reply;
  }
  apply(r, origin, reply);
  // The safety-relevant requests take effect now, not at the next frame (SeatAgent::step_now).
  if (reply.result.ok && (lockout_request || r.kind == K::kEmergencyStop || r.kind == K::kReset)) {
    send(agent_.step_now(now_ms()));
  }
  return reply;
}

// The request on the agent (or the recorder); handle() has checked it may be made.
void AgentRuntime::apply(const AgentRequest& r, std::string_view origin, AgentReply& reply) {
  using K = AgentRequest::Kind;
  switch (r.kind) {
    case K::kStatus:
      break;
    case K::kLockout:
      if (r.hub_depressurized) agent_.set_hub_depressurized(*r.hub_depressurized);
      reply.result = agent_.set_lockout(r.active, r.reason, r.seq, origin);
      break;
    case K::kLockoutUnknown:
      reply.result = agent_.set_lockout_unknown("set unknown by " + std::string(origin), origin);
      break;
    case K::kMode:
      reply.result = agent_.set_mode(r.mode, r.level, origin);
      break;
    case K::kLevel:
      reply.result = agent_.set_manual_level(r.level.value_or(0), origin);
      break;
    case K::kPreference:
      reply.result = agent_.set_preference(r.preference, origin);
      break;
    case K::kEmergencyStop:
      reply.result = agent_.emergency_stop(origin);
      break;
    case K::kReset:
      reply.result = agent_.reset(origin);
      break;
    case K::kRecord:
      reply.result = start_recording(r.path);
      reply.recording = recording();
      break;
    case K::kRecordStop:
      reply.result = stop_recording("record-stop");
      reply.recording = recording();
      break;
    case K::kMaintain:
      reply.result = agent_.start_maintenance(r.maintenance, now_ms(), origin);
      service_maintenance();
      break;
    case K::kRestoreCalibration:
      if (origin != "hub") {
        reply.result = CommandResult::failure("only the hub restores a calibration set");
        break;
      }
      reply.result = agent_.restore_calibration(r.calibration, now_ms());
      if (reply.result.ok) save_calibration_out(agent_.calibration(), "hub");
      break;
  }
}

}  // namespace seat_agent
