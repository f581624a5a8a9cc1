// The cabin-hub process around cabin_hub::Hub: the database (opened, checked and held by this
// process alone), the cabin network (proto's DDS adapter), the control socket cabin-ctl talks to,
// and one loop. Fast DDS listeners and the socket's thread only queue events; the loop's thread
// alone touches the Hub and the database: it hands the Hub each event, ticks it every 100 ms,
// publishes what comes out, then writes the database (write-behind). A change of the flight
// state (phase, crew lockout, lockout seq) is first synced to "<db>.flight-state.json", then
// published: what a seat saw survives a kill or a power cut however busy the database is.
// SIGINT or SIGTERM stops it: requests still queued are refused, queued writes get up to 3 s
// more.
//
//   cabin_hub::HubLog log("info");
//   cabin_hub::HubRuntime runtime(config, {.db_path = "/var/lib/cabin/hub.db", .domain = 3}, log);
//   try {
//     if (!runtime.run()) return 1;  // until a signal; false: writes were lost at stop
//   } catch (const cabin_hub::HubRuntimeError& e) {
//     return e.failure() == cabin_hub::HubFailure::kDatabase ? 3 : 4;
//   }
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/service_notify.hpp"
#include "hub_runtime/control_socket.hpp"
#include "hub_runtime/hub_log.hpp"
#include "hub_service/hub_config.hpp"
#include "hub_service/hub_service.hpp"
#include "storage/cabin_store.hpp"

namespace cabin_hub {

namespace detail {
class EventQueue;
class HubDds;
}  // namespace detail

struct HubRuntimeOptions {
  std::string db_path{};  // created and migrated if missing
  int domain = 0;         // DDS domain id, 0..232
  // The Fast DDS XML profiles when neither the configuration nor FASTRTPS_DEFAULT_PROFILES_FILE
  // names any (the executable's: the source tree's proto/config/cabin-dds.xml).
  std::string fallback_dds_profiles{};
};

// Why the hub could not start, each with its own exit code in cabin-hub. Already logged.
enum class HubFailure : std::uint8_t {
  kDatabase,       // locked, corrupt, a newer schema, or in use by another hub
  kControlSocket,  // in use by a running hub, or cannot be made
};

class HubRuntimeError : public std::runtime_error {
 public:
  HubRuntimeError(HubFailure failure, const std::string& what)
      : std::runtime_error(what), failure_(failure) {}
  HubFailure failure() const { return failure_; }

 private:
  HubFailure failure_;
};

class HubRuntime {
 public:
  // Fills in the configuration's defaults (DDS profiles, control socket path); opens nothing.
  // The log must outlive the runtime.
  HubRuntime(HubConfig config, HubRuntimeOptions options, const HubLog& log);
  ~HubRuntime();
  HubRuntime(const HubRuntime&) = delete;
  HubRuntime& operator=(const HubRuntime&) = delete;

  // Opens the database, stops on SIGINT/SIGTERM from then on, joins the cabin network, binds
  // the control socket, publishes the first CabinState and runs until stopped. Throws
  // HubRuntimeError when the database or the socket cannot be used, std::exception on a DDS or
  // another failure. True when every queued write was stored at stop. Call once.
  // Under systemd (common/service_notify.hpp): READY=1 once the database is open, DDS is up and
  // the socket is bound; WATCHDOG=1 from the loop; STOPPING=1 when the stop begins.
  [[nodiscard]] bool run();
  // Ends run() within a tick. Safe in a signal handler.
  void request_stop() { stop_ = true; }

 private:
  void open_database();
  [[noreturn]] void database_unusable(nlohmann::json fields);
  void install_signal_handlers();
  void open_control_socket();
  // On the socket's thread: who asks may ask this, its deadline has not passed.
  std::string answer_control(const std::string& line,
                             const std::optional<common::PeerCredentials>& peer);
  FlightRestore read_flight_state();
  // Saves a changed flight state (synced), then publishes: every HubOutput goes out this way.
  void publish(const HubOutput& out);
  void loop();
  bool stop_and_flush();

  HubConfig config_;
  HubRuntimeOptions options_;
  const HubLog& log_;
  std::atomic<bool> stop_{false};
  std::optional<storage::CabinStore> store_;
  int lock_fd_ = -1;  // flock: one hub per database
  std::unique_ptr<detail::EventQueue> queue_;
  std::string flight_state_path_;            // "<db>.flight-state.json"
  std::optional<FlightState> saved_flight_;  // what the file holds
  std::uint64_t dropped_logged_ = 0;         // the event queue's drops already logged
  std::optional<Hub> hub_;
  std::unique_ptr<detail::HubDds> dds_;
  std::unique_ptr<ControlServer> control_;
  std::optional<common::PermissionPolicy> control_policy_;
  bool default_control_socket_ = false;  // its directory is made and checked
  common::ServiceNotifier notify_;
};

}  // namespace cabin_hub
