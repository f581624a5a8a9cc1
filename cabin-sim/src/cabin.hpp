// One cabin run: the Cabin directs one flight from set-up to report. Private to cabin_sim_run;
// its work is split by responsibility over these files:
//   cabin.cpp            the run as a whole, the work directory and configurations, and the
//                        requests to the hub's and the agents' control sockets
//   cabin_processes.cpp  the hub, the agents and the board simulators: start, watch, stop, and
//                        why one died
//   flight_director.cpp  walking the scenario: its actions, the timed seat moves
//   lockout_watch.cpp    following each lockout change on the hub's status, and the progress line
//   toggle_bench.cpp     the lockout benchmark and the CPU around each toggle
//   network_faults.cpp   faults on the wire (loss, cuts, the backup node lost), the cut-off
//                        seats followed, and their checks
//   panel.cpp            cabin-panel beside the cabin (--panel)
//   resources.cpp        CPU and memory of the processes, and their scheduling
//   database_report.cpp  what the hub's database holds at the end, and its checks
//   report.cpp           the report and its checks; report_seats.cpp its per-seat section
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "agent_logs.hpp"
#include "cabin_records.hpp"
#include "cabin_sim/cabin_run.hpp"
#include "cabin_sim/hosts.hpp"
#include "cabin_sim/process.hpp"
#include "run_support.hpp"
#include "toggle_cpu.hpp"

namespace cabin_sim::detail {

inline constexpr double kHubPollMs = 100;   // hub status while nothing is pending
inline constexpr double kWatchPollMs = 10;  // while a lockout change awaits acknowledgement (the
                                            // hub stamps the acks itself: faster only loads it)
inline constexpr double kProgressEveryMs = 1000;
// The agents' hub-silence timeout (cabin.hub_silence_ms): a cut-off seat holds itself locked
// after it, which the network checks hold the seat to.
inline constexpr std::int64_t kAgentHubSilenceMs = 3000;
inline constexpr const char* kBackupHost = "backup";

// Where cabin-sim --panel serves the crew's panel.
struct PanelAddress {
  std::string host;        // IPv4
  std::uint16_t port = 0;  // 0: any free one
};
// "127.0.0.1:8443"; throws std::runtime_error saying what is wrong.
PanelAddress parse_panel_address(const std::string& text);

struct LockoutSection;
struct SeatSection;

// A seat's host name for --hosts netns: "seat-12c" (host names are lower case).
std::string seat_host(const std::string& seat_id);

class Cabin {
 public:
  Cabin(const RunOptions& o, const std::atomic<bool>& stop, std::ostream& progress)
      : o_(o), stop_(stop), progress_(progress) {}

  ojson run();

 private:
  // ---- set-up (cabin.cpp) ---------------------------------------------------------------------
  void prepare();
  void check_binaries() const;
  void make_work_dir();
  void write_hub_config();
  void write_seat_map();
  void make_pki();
  void make_hosts();
  // The command line that runs argv on host ("hub", "seat-12c"): itself, or inside its namespace.
  std::vector<std::string> on_host(const std::string& host, std::vector<std::string> argv) const;
  std::string dds_profile() const;  // "loopback", or "cabin" across namespaces
  // A node's directory in the flight's PKI ("cabin-hub", "seat-12C"); empty when --insecure.
  std::string security_dir_of(const std::string& node) const;
  std::unique_ptr<SeatRun> make_seat(const SeatPlan& p);

  // ---- talking to the hub and the seats (cabin.cpp) -------------------------------------------
  std::optional<json> control(const std::string& request);
  // A command the scenario gives the hub; a refusal is an event in the report.
  std::optional<json> hub_command(json request, const std::string& what);
  std::optional<json> hub_status();
  std::optional<json> agent_status(const SeatRun& s);
  void board_event(SeatRun& s, const std::string& line_text);

  // ---- the processes (cabin_processes.cpp) ----------------------------------------------------
  void start();
  void wait_for_ptys();
  void wait_until_heard();
  void throw_if_exited(SeatRun& s);
  void note_usage_start();
  void start_hub();
  void start_board(SeatRun& s);
  void start_agent(SeatRun& s);
  // --panel (panel.cpp): its certificate, demo account and panel.json; cabin-panel serving.
  void start_panel();
  Scheduling cabin_scheduling() const;
  // --discovery server or hub_peers: the hub's address:port
  std::string discovery_servers() const;
  Scheduling board_scheduling() const;
  // Why the process died and its last log lines; the work directory is then kept, and said.
  std::string death_of(Process& p);
  // During the flight: an event for each process that exited without cabin-sim stopping it.
  void watch_children();
  void report_unexpected_exit(Process& p, const std::string& what);
  // Stops it and says so when it was gone already or did not stop cleanly.
  void stop_and_report(Process& p, const std::string& what, milliseconds grace);
  void stop_for_report();  // the end: boards, the agents' last status, agents, hub
  void stop_all();         // on an error: every process, nothing reported
  ojson no_process_left() const;

  // ---- the flight (flight_director.cpp) -------------------------------------------------------
  double flight_s() const;
  double wall_s() const;
  void event(const std::string& what);
  void line(const std::string& text);  // a start-up progress line, at most once a second
  void fly();
  void wait_until(Clock::time_point deadline);
  void run_timed();
  void at(Clock::time_point when, std::function<void()> f);
  std::vector<SeatRun*> seats_of(const FlightAction& a) const;
  void execute(const FlightAction& a);
  void board_or_deboard(const FlightAction& a);
  void phase(const FlightAction& a);
  void lockout(const FlightAction& a);
  void flight(const FlightAction& a);
  void decompression(const FlightAction& a);
  void cabin_sensor_drift(const FlightAction& a);
  void supply_volts(const FlightAction& a);
  void unplug_or_replug(const FlightAction& a);
  void kill_agent(const FlightAction& a);
  void restart_agent(const FlightAction& a);
  void kill_hub(const FlightAction& a);
  void restart_hub(const FlightAction& a);
  void reset(const FlightAction& a);
  void reset_depressurization(const FlightAction& a);
  void maintain(const FlightAction& a);
  void comfort(const FlightAction& a);
  void toggle_lockouts(const FlightAction& a);

  // ---- faults on the wire (network_faults.cpp) ------------------------------------------------
  void net_loss(const FlightAction& a);
  void net_cut(const FlightAction& a);
  void lose_node(const FlightAction& a);
  // The hosts an action names: seat= its seats', host= that one, neither: every host.
  std::vector<std::string> hosts_of(const FlightAction& a) const;
  void set_links(const std::vector<std::string>& hosts, bool up);
  void restore(std::size_t cut);  // cuts_[cut]
  void mark_cut_off();            // each seat's cut_off from the links down
  void follow_cuts();             // the cut-off seats' agents, polled while a cut is followed
  void start_backup();
  void network_checks(ojson& report, ojson& checks) const;
  void wait_for_records(const Maintenance& m, double timeout_s);
  void sit_down(SeatRun& s);
  void comfort_mark(bool before);
  bool measure_comfort(SeatRun& s, bool before);

  // ---- following the hub (lockout_watch.cpp) --------------------------------------------------
  bool watch_pending() const;
  std::set<std::string> connected_seats() const;  // agent running, not cut off
  void poll(bool force = false);
  void track_lockout(const json& st);
  void begin_watch(const json& lockout, double wall);
  void follow_watch(LockoutWatch& w, const json& st, double wall);
  void show_progress(const std::optional<json>& st);

  // ---- the lockout benchmark (toggle_bench.cpp) -----------------------------------------------
  void run_toggles(int count, double gap_ms);
  bool bench_acked() const;
  void wait_for_bench_ack(Clock::time_point sent);

  // ---- resources (resources.cpp) --------------------------------------------------------------
  ojson measure_resources();
  ojson scheduling_json();

  // ---- the database (database_report.cpp) -----------------------------------------------------
  ojson read_database(ojson& checks);
  ojson records_exactly_once(std::size_t stored, int duplicates) const;
  void maintenance_checks(const std::vector<storage::StoredRecord>& history, ojson& checks) const;
  void learned_settings_check(storage::CabinStore& store, ojson& out, ojson& checks) const;
  void drift_check(const std::vector<storage::StoredRecord>& history, ojson& checks) const;

  // ---- the report (report.cpp, report_seats.cpp) ----------------------------------------------
  ojson finish();
  ojson build_report(ojson resources);
  AckTimings ack_timings() const;
  LockoutSection lockout_section() const;
  SeatSection seat_section() const;
  void seat_checks(const SeatSection& seats, ojson& checks) const;
  ojson run_fields() const;
  void settle_work_dir(ojson& report, bool all_checks_passed);

  const RunOptions& o_;
  const std::atomic<bool>& stop_;
  std::ostream& progress_;
  // With --hosts netns; declared before the processes, so it is removed after they stop.
  std::optional<NetnsCabin> hosts_;
  std::vector<SeatPlan> plan_;
  Seats seats_;
  std::unique_ptr<Process> hub_;
  std::unique_ptr<Process> backup_;  // --discovery-backup
  std::unique_ptr<Process> panel_;   // --panel
  std::set<std::string> links_down_;
  std::vector<NetCut> cuts_;
  ojson net_losses_ = ojson::array();
  ojson nodes_lost_ = ojson::array();
  Clock::time_point last_cut_poll_{};
  std::vector<ToggleAndQuiet> toggle_cpu_;
  int hub_starts_ = 0;
  bool hub_down_ = false;
  std::vector<pid_t> pids_;
  std::set<pid_t> deaths_reported_;
  int domain_ = 0;
  std::string dir_, db_, hub_socket_, hub_config_;
  std::string seat_map_, pki_dir_;  // pki_dir_ empty: --insecure
  bool made_dir_ = false;
  bool keep_dir_ = false;  // a process died: its logs are what explains it
  Clock::time_point started_ = Clock::now();
  Clock::time_point t0_ = Clock::now();
  Clock::time_point last_poll_{};
  Clock::time_point last_progress_{};
  Clock::time_point last_child_check_{};
  double startup_s_ = 0;
  std::multimap<Clock::time_point, std::function<void()>> timed_;
  std::vector<LockoutWatch> watches_;
  std::string pending_cause_;
  static constexpr const char* kHubRestartCause = "hub restart";
  bool pending_bench_ = false;
  std::optional<json> last_hub_;
  std::optional<double> decompression_wall_ms_;
  std::set<std::string> drifting_seats_;
  std::vector<Maintenance> maintenance_;
  ojson events_ = ojson::array();
  std::vector<std::string> errors_;
  std::map<pid_t, Usage> usage_start_;
  Clock::time_point usage_start_at_{};
};

}  // namespace cabin_sim::detail
