// cabin-hub: the cabin server's hub process (docs/cabin-hub.md).
//
//   cabin-hub --db /var/lib/cabin/hub.db --domain 3 --config /etc/cabin/hub.json
//   cabin-hub --db /tmp/hub.db --dds-profile loopback --control-socket /tmp/hub.sock
//   cabin-hub --print-config | --print-config-reference   # the defaults; every key as Markdown
//
// Wires cabin_hub::Hub to the cabin network (proto's DDS adapter), the database
// (storage::CabinStore) and the control socket cabin-ctl talks to. Every input (a DDS sample
// from a Fast DDS thread, a request from the socket thread) becomes an event on one queue; the
// main thread alone touches the Hub and the database, and ticks it every 100 ms.
//
// Exit codes: 0 stopped by SIGINT/SIGTERM; 1 DDS or another runtime failure; 2 bad arguments or
// configuration; 3 the database cannot be used (locked, corrupt, newer schema, in use by another
// hub); 4 the control socket is in use or cannot be made.
#include <fcntl.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <deque>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "hub_runtime/control_socket.hpp"
#include "hub_service/hub_config.hpp"
#include "hub_service/hub_service.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "proto/shm_cleanup.hpp"
#include "storage/cabin_store.hpp"

namespace {

using cabin_hub::LogEvent;
using nlohmann::json;

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitDatabase = 3;
constexpr int kExitSocket = 4;
constexpr auto kTickPeriod = std::chrono::milliseconds(100);
constexpr auto kControlAnswerLimit = std::chrono::milliseconds(5000);
constexpr int kStartBusyTimeoutMs = 1000;        // opening: how long another writer may hold the DB
constexpr std::int64_t kShutdownFlushMs = 3000;  // at stop: how long to retry queued writes

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop = true; }

// JSON Lines on stderr: {"time": ..., "level": ..., "event": ..., <fields>}.
std::shared_ptr<spdlog::logger> g_log;

void log_event(const LogEvent& e) {
  std::string line = json(e.event).dump();
  if (e.fields.is_object() && !e.fields.empty()) {
    const std::string fields = e.fields.dump(-1, ' ', false, json::error_handler_t::replace);
    line += "," + fields.substr(1, fields.size() - 2);
  }
  switch (e.level) {
    case LogEvent::Level::kDebug:
      g_log->debug("{}", line);
      break;
    case LogEvent::Level::kInfo:
      g_log->info("{}", line);
      break;
    case LogEvent::Level::kWarn:
      g_log->warn("{}", line);
      break;
    case LogEvent::Level::kError:
      g_log->error("{}", line);
      break;
  }
}
void log_event(LogEvent::Level level, std::string event, json fields = json::object()) {
  log_event(LogEvent{level, std::move(event), std::move(fields)});
}

struct ControlCall {
  json request;
  std::shared_ptr<std::promise<std::string>> answer;
};
// A seat's status with the time the hub's DDS reader delivered it: an acknowledgement counts from
// its arrival, not from when the hub's loop got round to it (as the raw fan-out bench counts).
struct ReceivedStatus {
  cabin::SeatStatus status;
  std::int64_t received_ms = 0;
};
// A calibration set is 32 KiB inline (its bounded JSON): boxed, so every other event stays small.
using CalibrationSetBox = std::shared_ptr<const cabin::CalibrationSetMsg>;
using Event = std::variant<ReceivedStatus, cabin::MaintenanceRecord, cabin::CommandResult,
                           CalibrationSetBox, cabin::CalibrationRequest, ControlCall>;

class EventQueue {
 public:
  void push(Event e) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      events_.push_back(std::move(e));
    }
    cv_.notify_one();
  }
  std::deque<Event> wait(std::chrono::steady_clock::time_point until) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_until(lock, until, [&] { return !events_.empty() || g_stop.load(); });
    std::deque<Event> out;
    out.swap(events_);
    return out;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Event> events_;
};

std::string answer_line(const json& request, const cabin_hub::Reply& reply) {
  json out = {{"ok", reply.ok()}};
  if (reply.ok()) {
    out["result"] = reply.result;
  } else {
    out["error"] = cabin_hub::to_string(reply.error);
    out["message"] = reply.message;
  }
  if (request.is_object() && request.contains("id")) out["id"] = request["id"];
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string error_line(std::string_view error, const std::string& message) {
  return json{{"ok", false}, {"error", error}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

int env_domain() {
  const char* text = std::getenv("CABIN_DOMAIN");
  if (text == nullptr || *text == '\0') return 0;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  return *end == '\0' && v >= 0 && v <= 232 ? static_cast<int>(v) : -1;
}

std::int64_t now_ms() { return proto::wall_clock_ms(); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-hub: the cabin server's hub (seats, phases, lockouts, profiles, records)"};
  std::string db_path;
  int domain = env_domain();
  std::string config_path;
  std::string dds_profile;
  std::string profiles_file;
  std::string socket_path;
  std::string log_level = "info";
  app.add_option("--db", db_path, "SQLite database (created and migrated if missing)")->required();
  app.add_option("--domain", domain, "DDS domain id (default: $CABIN_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--config", config_path, "hub configuration (JSON)")->check(CLI::ExistingFile);
  app.add_option("--dds-profile", dds_profile, "participant profile (default: the config's)")
      ->check(CLI::IsMember({"loopback", "cabin"}));
  app.add_option("--profiles", profiles_file,
                 "Fast DDS XML profiles (default: the config's, "
                 "else the source tree's)");
  app.add_option("--control-socket", socket_path,
                 "control socket (default: the config's, else /tmp/cabin-hub-<domain>.sock)");
  app.add_option("--log-level", log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  // Callbacks run before --db is required: print and exit 0 as --help does.
  app.add_flag_callback(
      "--print-config",
      [] {
        std::cout << cabin_hub::default_hub_config_json();
        throw CLI::Success();
      },
      "print the built-in defaults as a configuration file and exit");
  app.add_flag_callback(
      "--print-config-reference",
      [] {
        std::cout << cabin_hub::hub_config_reference_markdown();
        throw CLI::Success();
      },
      "print every configuration key as a Markdown table and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }

  g_log = spdlog::stderr_logger_mt("cabin-hub");
  g_log->set_pattern(R"({"time":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l","event":%v})",
                     spdlog::pattern_time_type::utc);
  g_log->set_level(spdlog::level::from_str(log_level));
  g_log->flush_on(spdlog::level::debug);
  if (domain < 0) {
    log_event(LogEvent::Level::kError, "bad_arguments",
              {{"error", "CABIN_DOMAIN must be an integer in 0..232"}});
    return kExitUsage;
  }

  cabin_hub::HubConfig config;
  try {
    if (!config_path.empty()) config = cabin_hub::load_hub_config(config_path);
  } catch (const cabin_hub::HubConfigError& e) {
    log_event(LogEvent::Level::kError, "bad_config", {{"error", e.what()}});
    return kExitUsage;
  }
  if (!dds_profile.empty()) config.dds_profile = dds_profile;
  if (!profiles_file.empty()) config.dds_profiles_file = profiles_file;
  if (config.dds_profiles_file.empty() &&
      std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE") == nullptr) {
    config.dds_profiles_file = CABIN_DDS_PROFILES;
  }
  if (!socket_path.empty()) config.control_socket = socket_path;
  if (config.control_socket.empty()) {
    config.control_socket = cabin_hub::default_control_socket(domain);
  }

  // ---- the database: usable, unlocked and ours alone, or exit 3 now ----
  storage::StoreOptions store_options;
  store_options.database.busy_timeout_ms = kStartBusyTimeoutMs;
  store_options.database.quick_check = true;
  storage::Result<storage::CabinStore> opened = storage::CabinStore::open(db_path, store_options);
  if (!opened.ok()) {
    log_event(LogEvent::Level::kError, "db_unusable",
              {{"db", db_path},
               {"code", storage::to_string(opened.code())},
               {"error", opened.error().message}});
    return kExitDatabase;
  }
  // Closed before lock_fd: closing any descriptor of the file drops this process's POSIX locks
  // on it, SQLite's included.
  std::optional<storage::CabinStore> store_holder(std::move(*opened));
  storage::CabinStore& store = *store_holder;
  const int lock_fd = ::open(db_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
    log_event(LogEvent::Level::kError, "db_unusable",
              {{"db", db_path}, {"error", "another cabin-hub is using this database"}});
    return kExitDatabase;
  }
  {
    auto txn = store.begin();  // BEGIN IMMEDIATE: is anyone else holding the write lock?
    if (!txn.ok() || !txn->commit().ok()) {
      log_event(LogEvent::Level::kError, "db_unusable",
                {{"db", db_path},
                 {"error", "the database is locked by another process: " +
                               (txn.ok() ? std::string("commit failed") : txn.error().message)}});
      return kExitDatabase;
    }
  }
  // From here on a busy write waits briefly and is retried by the hub's queue.
  (void)store.database().exec_script(
      "PRAGMA busy_timeout = " + std::to_string(config.db_busy_timeout_ms), "busy timeout");

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  int rc = 0;
  try {
    const proto::Network network =
        config.dds_profile == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback;
    if (network == proto::Network::kCabin) {
      const proto::ShmCleanup cleaned = proto::remove_stale_fastdds_shm();
      if (!cleaned.removed.empty()) {
        log_event(LogEvent::Level::kInfo, "shm_cleaned", {{"removed", cleaned.removed}});
      }
    }
    EventQueue queue;
    config.write_behind = true;  // publish first, then write (Hub::write_queued)
    cabin_hub::Hub hub(config, store, now_ms(), [](const LogEvent& e) { log_event(e); });

    auto participant = std::make_unique<proto::Participant>(
        proto::ParticipantOptions{domain, network, "cabin-hub", config.dds_profiles_file});
    auto state_pub = std::make_unique<proto::Publisher<cabin::CabinState>>(*participant);
    auto command_pub = std::make_unique<proto::Publisher<cabin::SeatCommand>>(*participant);
    auto ack_pub = std::make_unique<proto::Publisher<cabin::MaintenanceAck>>(*participant);
    auto calibration_ack_pub =
        std::make_unique<proto::Publisher<cabin::CalibrationAck>>(*participant);
    auto restore_pub = std::make_unique<proto::Publisher<cabin::CalibrationRestore>>(*participant);
    auto rejected = [](const std::string& why) {
      log_event(LogEvent::Level::kWarn, "message_rejected", {{"why", why}, {"by", "dds"}});
    };
    auto status_sub = std::make_unique<proto::Subscriber<cabin::SeatStatus>>(
        *participant,
        [&](const cabin::SeatStatus& s, const proto::SampleMeta&) {
          queue.push(ReceivedStatus{s, now_ms()});
        },
        rejected);
    auto record_sub = std::make_unique<proto::Subscriber<cabin::MaintenanceRecord>>(
        *participant,
        [&](const cabin::MaintenanceRecord& r, const proto::SampleMeta&) { queue.push(r); },
        rejected);
    auto result_sub = std::make_unique<proto::Subscriber<cabin::CommandResult>>(
        *participant,
        [&](const cabin::CommandResult& r, const proto::SampleMeta&) { queue.push(r); }, rejected);
    auto calibration_sub = std::make_unique<proto::Subscriber<cabin::CalibrationSetMsg>>(
        *participant,
        [&](const cabin::CalibrationSetMsg& c, const proto::SampleMeta&) {
          queue.push(std::make_shared<const cabin::CalibrationSetMsg>(c));
        },
        rejected);
    auto request_sub = std::make_unique<proto::Subscriber<cabin::CalibrationRequest>>(
        *participant,
        [&](const cabin::CalibrationRequest& r, const proto::SampleMeta&) { queue.push(r); },
        rejected);

    auto publish = [&](const cabin_hub::HubOutput& out) {
      for (const auto& s : out.states) {
        if (!state_pub->write(s))
          log_event(LogEvent::Level::kError, "dds_write_failed", {{"topic", "cabin_state"}});
      }
      for (const auto& c : out.commands) {
        if (!command_pub->write(c)) {
          log_event(LogEvent::Level::kError, "dds_write_failed",
                    {{"topic", "seat_command"}, {"command_id", c.command_id().to_string()}});
        }
      }
      for (const auto& a : out.acks) {
        if (!ack_pub->write(a)) {
          log_event(LogEvent::Level::kError, "dds_write_failed",
                    {{"topic", "maintenance_ack"}, {"record_id", a.record_id().to_string()}});
        }
      }
      for (const auto& a : out.calibration_acks) {
        if (!calibration_ack_pub->write(a)) {
          log_event(LogEvent::Level::kError, "dds_write_failed",
                    {{"topic", "calibration_ack"}, {"set_id", a.set_id().to_string()}});
        }
      }
      for (const auto& r : out.calibration_restores) {
        if (!restore_pub->write(r)) {
          log_event(LogEvent::Level::kError, "dds_write_failed",
                    {{"topic", "calibration_restore"}, {"seat", r.seat_id().to_string()}});
        }
      }
    };

    std::unique_ptr<cabin_hub::ControlServer> control;
    try {
      control = std::make_unique<cabin_hub::ControlServer>(
          config.control_socket, [&](const std::string& line) -> std::string {
            json request = json::parse(line, nullptr, false);
            if (request.is_discarded() || !request.is_object()) {
              return error_line("bad_request", "a request is one JSON object on one line");
            }
            if (request.value("cmd", "") == "ping") {
              return answer_line(request,
                                 cabin_hub::Reply{.result = {{"db", db_path},
                                                             {"domain", domain},
                                                             {"pid", ::getpid()},
                                                             {"dds_profile", config.dds_profile},
                                                             {"socket", config.control_socket}}});
            }
            auto answer = std::make_shared<std::promise<std::string>>();
            std::future<std::string> future = answer->get_future();
            queue.push(ControlCall{std::move(request), answer});
            if (future.wait_for(kControlAnswerLimit) != std::future_status::ready) {
              return error_line("internal", "the hub did not answer in time");
            }
            return future.get();
          });
    } catch (const std::exception& e) {
      log_event(LogEvent::Level::kError, "control_socket_unusable", {{"error", e.what()}});
      return kExitSocket;
    }

    publish(hub.start(now_ms()));
    log_event(LogEvent::Level::kInfo, "ready",
              {{"domain", domain},
               {"db", db_path},
               {"control_socket", config.control_socket},
               {"dds_profile", config.dds_profile},
               {"qos_from_xml", participant->qos_from_xml()}});

    auto next_tick = std::chrono::steady_clock::now();
    std::int64_t last_event_ms = 0;  // the hub's clock never steps back between events
    while (!g_stop) {
      std::deque<Event> events = queue.wait(next_tick);
      for (Event& event : events) {
        std::int64_t t = now_ms();
        if (auto* s = std::get_if<ReceivedStatus>(&event)) t = s->received_ms;
        t = std::max(t, last_event_ms);
        last_event_ms = t;
        if (auto* s = std::get_if<ReceivedStatus>(&event)) {
          publish(hub.on_seat_status(s->status, t));
        } else if (auto* r = std::get_if<cabin::MaintenanceRecord>(&event)) {
          publish(hub.on_maintenance_record(*r, t));
        } else if (auto* c = std::get_if<cabin::CommandResult>(&event)) {
          publish(hub.on_command_result(*c, t));
        } else if (auto* set = std::get_if<CalibrationSetBox>(&event)) {
          publish(hub.on_calibration_set(**set, t));
        } else if (auto* q = std::get_if<cabin::CalibrationRequest>(&event)) {
          publish(hub.on_calibration_request(*q, t));
        } else {
          auto& call = std::get<ControlCall>(event);
          cabin_hub::Reply reply = hub.handle_request(call.request, t);
          if (reply.ok() && call.request.value("cmd", "") == "status") {
            reply.result["counters"]["dds_rejected"] =
                status_sub->rejected() + record_sub->rejected() + result_sub->rejected() +
                calibration_sub->rejected() + request_sub->rejected();
          }
          publish(reply.output);
          call.answer->set_value(answer_line(call.request, reply));
        }
      }
      if (std::chrono::steady_clock::now() >= next_tick) {
        publish(hub.tick(now_ms()));
        next_tick = std::chrono::steady_clock::now() + kTickPeriod;
      }
      // What this round's events published is out; now the database (write-behind).
      publish(hub.write_queued(now_ms()));
    }

    log_event(LogEvent::Level::kInfo, "stopping", {{"pending_writes", hub.pending_writes()}});
    control.reset();  // no more requests
    request_sub.reset();
    calibration_sub.reset();
    result_sub.reset();
    record_sub.reset();
    status_sub.reset();
    // Answer any request that arrived meanwhile, then write what is queued (bounded).
    for (Event& event : queue.wait(std::chrono::steady_clock::now())) {
      if (auto* call = std::get_if<ControlCall>(&event)) {
        call->answer->set_value(error_line("internal", "the hub is stopping"));
      }
    }
    const std::int64_t flush_until = now_ms() + kShutdownFlushMs;
    cabin_hub::HubOutput last;
    while (!hub.flush_now(now_ms(), last) && now_ms() < flush_until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    publish(last);
    if (hub.pending_writes() > 0) {
      log_event(LogEvent::Level::kError, "writes_lost_at_stop",
                {{"pending_writes", hub.pending_writes()}});
      rc = kExitRuntime;
    }
    restore_pub.reset();
    calibration_ack_pub.reset();
    ack_pub.reset();
    command_pub.reset();
    state_pub.reset();
    participant.reset();
  } catch (const std::exception& e) {
    log_event(LogEvent::Level::kError, "failed", {{"error", e.what()}});
    rc = kExitRuntime;
  }
  log_event(LogEvent::Level::kInfo, "stopped", {{"exit_code", rc}});
  store_holder.reset();
  ::close(lock_fd);
  return rc;
}
