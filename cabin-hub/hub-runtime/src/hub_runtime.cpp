#include "hub_runtime/hub_runtime.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <thread>
#include <utility>
#include <variant>

#include "common/files.hpp"
#include "internal/hub_dds.hpp"
#include "internal/hub_events.hpp"
#include "proto/samples.hpp"
#include "proto/shm_cleanup.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using Clock = std::chrono::steady_clock;

constexpr auto kTickPeriod = std::chrono::milliseconds(100);
constexpr auto kControlAnswerLimit = std::chrono::milliseconds(5000);
constexpr int kStartBusyTimeoutMs = 1000;  // opening: how long another writer may hold the DB
constexpr TimeMs kShutdownFlushMs = 3000;  // at stop: how long to retry queued writes

// The running runtime's stop flag, for the signal handler (a lock-free atomic store is all a
// handler may do).
std::atomic<std::atomic<bool>*> g_stop_flag{nullptr};
void on_signal(int /*sig*/) {
  if (std::atomic<bool>* stop = g_stop_flag.load()) stop->store(true);
}

TimeMs now_ms() { return proto::wall_clock_ms(); }

std::string answer_line(const json& request, const Reply& reply) {
  json out = {{"ok", reply.ok()}};
  if (reply.ok()) {
    out["result"] = reply.result;
  } else {
    out["error"] = to_string(reply.error);
    out["message"] = reply.message;
  }
  if (request.is_object() && request.contains("id")) out["id"] = request["id"];
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string error_line(std::string_view error, const std::string& message) {
  return json{{"ok", false}, {"error", error}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

// A seat's status counts from its arrival; anything else from when the loop takes it.
TimeMs event_time(const detail::Event& event) {
  if (auto* s = std::get_if<detail::ReceivedStatus>(&event)) return s->received_ms;
  return now_ms();
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// One event handed to the Hub at time t, and what it produced published (the reply to a
// control call after that, so "ok" means the seats have been sent it).
template <class Publish>
void dispatch(detail::Event& event, TimeMs t, Hub& hub, const detail::HubDds& dds,
              const HubLog& log, Publish&& publish) {
  std::visit(
      Overloaded{
          [&](const detail::ReceivedStatus& s) { publish(hub.on_seat_status(s.status, t)); },
          [&](const cabin::MaintenanceRecord& r) { publish(hub.on_maintenance_record(r, t)); },
          [&](const cabin::CommandResult& r) { publish(hub.on_command_result(r, t)); },
          [&](const detail::CalibrationSetBox& set) { publish(hub.on_calibration_set(*set, t)); },
          [&](const cabin::CalibrationRequest& q) { publish(hub.on_calibration_request(q, t)); },
          [&](const cabin::SeatUnit& u) { publish(hub.on_seat_unit(u, t)); },
          [&](detail::ControlCall& call) {
            // It may have waited behind other events: a caller that gave up must not see it
            // happen after all.
            if (call.deadline_ms && *call.deadline_ms < common::wall_clock_ms()) {
              json late = call.request;
              late[common::kDeadlineKey] = *call.deadline_ms;
              log.event(Level::kWarn, "control_deadline_exceeded",
                        {{"cmd", call.request.value("cmd", "")},
                         {"actor", call.request.value("actor", "")},
                         {"peer", call.caller},
                         {"late_ms", common::wall_clock_ms() - *call.deadline_ms}});
              call.answer->set_value(common::deadline_exceeded_line(late, common::wall_clock_ms()));
              return;
            }
            Reply reply = hub.handle_request(call.request, t, call.caller);
            // The Hub cannot see what the DDS readers dropped before it; the status shows it.
            if (reply.ok() && call.request.value("cmd", "") == "status") {
              reply.result["counters"]["dds_rejected"] = dds.rejected();
            }
            publish(reply.output);
            call.answer->set_value(answer_line(call.request, reply));
          }},
      event);
}

bool file_exists(const std::string& path) { return ::access(path.c_str(), F_OK) == 0; }

// What a command needs (docs/cabin-hub.md "Who may do what"). An unknown command needs read:
// the hub refuses it as a bad request.
common::Permission control_command_level(std::string_view cmd) {
  using common::Permission;
  if (cmd == "phase" || cmd == "lockout" || cmd == "assign" || cmd == "clear" || cmd == "erase" ||
      cmd == "manifest" || cmd == "load_profiles" || cmd == "import_calibration") {
    return Permission::kCrew;
  }
  if (cmd == "maintain" || cmd == "reset" || cmd == "reset_depressurization") {
    return Permission::kMaintenance;
  }
  return Permission::kRead;
}

}  // namespace

HubRuntime::HubRuntime(HubConfig config, HubRuntimeOptions options, const HubLog& log)
    : config_(std::move(config)),
      options_(std::move(options)),
      log_(log),
      queue_(std::make_unique<detail::EventQueue>(stop_)),
      notify_(common::ServiceNotifier::from_environment([this](const std::string& error) {
        log_.event(Level::kWarn, "notify_failed", {{"error", error}});
      })) {
  if (config_.dds_profiles_file.empty() &&
      std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    config_.dds_profiles_file = options_.fallback_dds_profiles;
  }
  if (config_.control_socket.empty()) {
    config_.control_socket = default_control_socket(options_.domain);
    default_control_socket_ = true;
  }
  config_.write_behind = true;  // publish first, then write (Hub::write_queued)
}

// In this order: nothing may queue events or answer requests once the Hub is gone, and the
// store is closed before lock_fd_, since closing any descriptor of the file drops this
// process's POSIX locks on it, SQLite's included.
HubRuntime::~HubRuntime() {
  control_.reset();
  dds_.reset();
  hub_.reset();
  store_.reset();
  if (lock_fd_ >= 0) ::close(lock_fd_);
  std::atomic<bool>* mine = &stop_;
  g_stop_flag.compare_exchange_strong(mine, nullptr);
}

bool HubRuntime::run() {
  open_database();
  install_signal_handlers();
  const proto::Network network =
      config_.dds_profile == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback;
  if (network == proto::Network::kCabin) {
    const proto::ShmCleanup cleaned = proto::remove_stale_fastdds_shm();
    if (!cleaned.removed.empty()) {
      log_.event(Level::kInfo, "shm_cleaned", {{"removed", cleaned.removed}});
    }
  }
  flight_state_path_ = options_.db_path + ".flight-state.json";
  const FlightRestore restore = read_flight_state();
  hub_.emplace(config_, *store_, now_ms(), log_.sink());
  dds_ = std::make_unique<detail::HubDds>(
      proto::ParticipantOptions{.domain_id = options_.domain,
                                .network = network,
                                .name = "cabin-hub",
                                .profiles_file = config_.dds_profiles_file,
                                .role = proto::Role::kHub,
                                .seat_id = {},
                                .security_dir = config_.dds_security_dir,
                                .discovery = hub_discovery(config_)},
      *queue_, log_);
  open_control_socket();
  publish(hub_->start(now_ms(), restore));
  log_.event(Level::kInfo, "ready",
             {{"domain", options_.domain},
              {"db", options_.db_path},
              {"control_socket", config_.control_socket},
              {"dds_profile", config_.dds_profile},
              {"discovery", config_.dds_discovery},
              {"discovery_servers", config_.dds_discovery_servers},
              {"dds_security",
               config_.dds_security_dir.empty() ? "off (--insecure)" : config_.dds_security_dir},
              {"qos_from_xml", dds_->qos_from_xml()}});
  notify_.ready();
  loop();
  return stop_and_flush();
}

// Usable, unlocked and ours alone, or HubFailure::kDatabase now.
void HubRuntime::open_database() {
  storage::StoreOptions store_options;
  store_options.database.busy_timeout_ms = kStartBusyTimeoutMs;
  store_options.database.quick_check = true;
  storage::Result<storage::CabinStore> opened =
      storage::CabinStore::open(options_.db_path, store_options);
  if (!opened.ok()) {
    database_unusable(
        {{"code", storage::to_string(opened.code())}, {"error", opened.error().message}});
  }
  store_.emplace(std::move(*opened));
  lock_fd_ = ::open(options_.db_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (lock_fd_ < 0 || ::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    database_unusable({{"error", "another cabin-hub is using this database"}});
  }
  {
    auto txn = store_->begin();  // BEGIN IMMEDIATE: is anyone else holding the write lock?
    if (!txn.ok() || !txn->commit().ok()) {
      database_unusable(
          {{"error", "the database is locked by another process: " +
                         (txn.ok() ? std::string("commit failed") : txn.error().message)}});
    }
  }
  // From here on a busy write waits briefly and is retried by the hub's queue.
  (void)store_->database().exec_script(
      "PRAGMA busy_timeout = " + std::to_string(config_.db_busy_timeout_ms), "busy timeout");
}

void HubRuntime::database_unusable(json fields) {
  fields["db"] = options_.db_path;
  const std::string error = fields["error"].get<std::string>();
  log_.event(Level::kError, "db_unusable", std::move(fields));
  throw HubRuntimeError(HubFailure::kDatabase, error);
}

void HubRuntime::install_signal_handlers() {
  g_stop_flag = &stop_;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);  // a cabin-ctl that hangs up is not the hub's death
}

void HubRuntime::open_control_socket() {
  try {
    if (default_control_socket_) {
      if (auto error = common::ensure_private_directory(kDefaultControlDirectory)) {
        throw std::runtime_error(*error);
      }
    }
    control_policy_ =
        common::PermissionPolicy::resolve(config_.control_groups, "control.", ::geteuid());
    control_ = std::make_unique<ControlServer>(
        config_.control_socket,
        [this](const std::string& line, const std::optional<common::PeerCredentials>& peer) {
          return answer_control(line, peer);
        });
  } catch (const std::exception& e) {
    log_.event(Level::kError, "control_socket_unusable", {{"error", e.what()}});
    throw HubRuntimeError(HubFailure::kControlSocket, e.what());
  }
}

// A ping is answered here, so cabin-ctl can tell a running hub from a busy one; anything else
// waits for the loop, at most kControlAnswerLimit. Who asks and whether the request is still
// wanted are checked first.
std::string HubRuntime::answer_control(const std::string& line,
                                       const std::optional<common::PeerCredentials>& peer) {
  json request = json::parse(line, nullptr, false);
  if (request.is_discarded() || !request.is_object()) {
    return error_line("bad_request", "a request is one JSON object on one line");
  }
  const std::string cmd = request.contains("cmd") && request["cmd"].is_string()
                              ? request["cmd"].get<std::string>()
                              : std::string();
  const json caller = peer ? common::peer_json(*peer) : json(nullptr);
  const auto refuse = [&](const char* event, std::string line_out, json fields) {
    fields["cmd"] = cmd;
    fields["peer"] = caller;
    if (request.contains("actor")) fields["actor"] = request["actor"];
    log_.event(Level::kWarn, event, std::move(fields));
    return line_out;
  };
  if (auto why = control_policy_->refusal(peer, control_command_level(cmd), "\"" + cmd + "\"")) {
    return refuse("control_forbidden", common::forbidden_line(*why), {{"message", *why}});
  }
  const std::int64_t wall = common::wall_clock_ms();
  std::optional<std::int64_t> deadline;
  switch (common::deadline_state(request, wall)) {
    case common::DeadlineState::kNone:
      break;
    case common::DeadlineState::kInvalid:
      return error_line("bad_request", "\"deadline_ms\" must be an integer (epoch ms)");
    case common::DeadlineState::kPassed:
      return refuse("control_deadline_exceeded", common::deadline_exceeded_line(request, wall),
                    {{"late_ms", wall - request[common::kDeadlineKey].get<std::int64_t>()}});
    case common::DeadlineState::kPending:
      deadline = request[common::kDeadlineKey].get<std::int64_t>();
      request.erase(common::kDeadlineKey);
      break;
  }
  if (cmd == "ping") {
    return answer_line(request, Reply{.result = {{"db", options_.db_path},
                                                 {"domain", options_.domain},
                                                 {"pid", ::getpid()},
                                                 {"dds_profile", config_.dds_profile},
                                                 {"dds_security", config_.dds_security_dir.empty()
                                                                      ? "off (--insecure)"
                                                                      : config_.dds_security_dir},
                                                 {"socket", config_.control_socket}}});
  }
  // Without a deadline of its own, a request is not run after this thread has answered that the
  // hub did not answer in time.
  if (!deadline) deadline = wall + kControlAnswerLimit.count();
  auto answer = std::make_shared<std::promise<std::string>>();
  std::future<std::string> future = answer->get_future();
  if (!queue_->push(detail::ControlCall{std::move(request), answer, caller, deadline})) {
    return error_line("busy", "the hub's event queue is full; try again");
  }
  if (future.wait_for(kControlAnswerLimit) != std::future_status::ready) {
    return error_line("internal", "the hub did not answer in time");
  }
  return future.get();
}

// No file: a first start (or one before the file existed), the audit log decides. A file that
// cannot be read or parsed is reported and kept aside as "<file>.bad-<ms>" for inspection.
FlightRestore HubRuntime::read_flight_state() {
  if (!file_exists(flight_state_path_)) {
    log_.event(Level::kInfo, "flight_state_missing", {{"path", flight_state_path_}});
    return {};
  }
  const std::optional<std::string> text = common::read_file(flight_state_path_);
  const FlightStateRead read =
      text ? parse_flight_state(*text) : FlightStateRead{std::nullopt, "cannot be read"};
  if (!read.state) {
    const std::string kept = flight_state_path_ + ".bad-" + std::to_string(now_ms());
    const bool moved = std::rename(flight_state_path_.c_str(), kept.c_str()) == 0;
    log_.event(Level::kError, "flight_state_damaged",
               {{"path", flight_state_path_},
                {"error", read.error},
                {"kept_as", moved ? kept : "(not moved)"},
                {"then", "the audit log's state with a crew lockout"}});
    return {.saved = std::nullopt, .saved_damaged = true};
  }
  saved_flight_ = read.state;
  return {.saved = read.state, .saved_damaged = false};
}

// The file first: a seat must never have seen a state the hub could forget. A failed save is
// logged and tried again with the next output; the seats are told all the same, since holding a
// lockout back is worse than a restart that may not remember it.
void HubRuntime::publish(const HubOutput& out) {
  const FlightState now = hub_->flight_state();
  if (!saved_flight_ || *saved_flight_ != now) {
    if (auto error = common::write_file_atomically(flight_state_path_, flight_state_json(now),
                                                   common::Sync::kYes)) {
      log_.event(Level::kError, "flight_state_write_failed",
                 {{"path", flight_state_path_}, {"error", *error}});
      hub_->raise_alarm(cabin::HUB_ALARM_STATE_FILE, flight_state_path_ + ": " + *error, now_ms());
    } else {
      saved_flight_ = now;
      hub_->clear_alarm(cabin::HUB_ALARM_STATE_FILE, now_ms());
    }
  }
  dds_->publish(out);
}

void HubRuntime::loop() {
  auto next_tick = Clock::now();
  TimeMs last_event_ms = 0;  // the hub's clock never steps back between events
  while (!stop_) {
    notify_.tick(Clock::now());
    for (detail::Event& event : queue_->wait(next_tick)) {
      last_event_ms = std::max(event_time(event), last_event_ms);
      dispatch(event, last_event_ms, *hub_, *dds_, log_,
               [this](const HubOutput& out) { publish(out); });
    }
    if (Clock::now() >= next_tick) {
      publish(hub_->tick(now_ms()));
      next_tick = Clock::now() + kTickPeriod;
      if (const std::uint64_t dropped = queue_->dropped(); dropped != dropped_logged_) {
        log_.event(Level::kWarn, "events_dropped",
                   {{"since_last", dropped - dropped_logged_}, {"total", dropped}});
        dropped_logged_ = dropped;
      }
    }
    // What this round's events published is out; now the database (write-behind).
    publish(hub_->write_queued(now_ms()));
  }
}

// No more requests or samples; a request that arrived meanwhile is refused; what is queued is
// written (bounded). False when writes were lost.
bool HubRuntime::stop_and_flush() {
  notify_.stopping();
  log_.event(Level::kInfo, "stopping", {{"pending_writes", hub_->pending_writes()}});
  control_.reset();
  dds_->stop_readers();
  for (detail::Event& event : queue_->wait(Clock::now())) {
    if (auto* call = std::get_if<detail::ControlCall>(&event)) {
      call->answer->set_value(error_line("internal", "the hub is stopping"));
    }
  }
  const TimeMs flush_until = now_ms() + kShutdownFlushMs;
  HubOutput last;
  while (!hub_->flush_now(now_ms(), last) && now_ms() < flush_until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  publish(last);
  const bool all_written = hub_->pending_writes() == 0;
  if (!all_written) {
    log_.event(Level::kError, "writes_lost_at_stop", {{"pending_writes", hub_->pending_writes()}});
  }
  dds_.reset();
  return all_written;
}

}  // namespace cabin_hub
