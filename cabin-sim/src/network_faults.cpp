// Faults on the wire, made with the kernel's own tools inside the hosts' namespaces (--hosts
// netns): a share of the packets dropped at random on links (nftables), a link down and up again
// (iproute2), the backup discovery server's node lost. While a link is down, cabin-sim follows
// the seats it cut off on their agents' control sockets (Unix sockets: files, reachable whatever
// the network does) to see each hold itself locked and, once the link is back, rejoin.
#include <signal.h>

#include <algorithm>
#include <cstdio>

#include "cabin.hpp"
#include "proto/discovery.hpp"

namespace cabin_sim::detail {
namespace {

// The agents' status is asked this often while a cut is followed: the held-locked time is known
// to this much.
constexpr double kCutPollMs = 200;
// A cut-off seat must hold itself locked within its hub-silence timeout and this: the agent's
// step (40 ms at 25 Hz) and the poll.
constexpr double kHeldLockedSlackMs = 1000;
// After its link is back, a seat must know the lockout again and be heard by the hub within this.
// Fast DDS drops a peer it has not heard for its lease (cabin profile: 10 s) and finds it again
// from its announcements (every 3 s), and with DDS Security repeats the handshake (its resends
// start at 500 ms and double), so a rejoin after a 30 s cut takes seconds, not milliseconds.
constexpr double kRejoinAfterCutMs = 30'000;

// Held locked: its lockout unknown (no word from the hub), no adjustment allowed.
bool held_locked(const json& status) {
  return !status["lockout"].value("known", true) &&
         !status["safety"].value("adjustments_allowed", true);
}

bool heard_by_hub(const std::optional<json>& hub, const std::string& seat_id) {
  if (!hub) return false;
  for (const json& seat : (*hub)["seats"]) {
    if (seat.value("seat", "") == seat_id) {
      return seat.value("heard", false) && !seat.value("silent", true);
    }
  }
  return false;
}

std::string percent_text(double percent) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", percent);
  return text;
}

}  // namespace

std::vector<std::string> Cabin::hosts_of(const FlightAction& a) const {
  if (a.has("host")) return {a.text("host", "")};
  if (a.has("seat")) {
    std::vector<std::string> out;
    for (SeatRun* s : seats_of(a)) out.push_back(seat_host(s->plan.seat_id));
    return out;
  }
  return hosts_->commands().hosts();
}

void Cabin::net_loss(const FlightAction& a) {
  const double percent = a.number("percent", 0);
  const std::vector<std::string> hosts = hosts_of(a);
  for (const std::string& host : hosts) {
    if (std::string why = hosts_->set_loss(host, percent / 100.0); !why.empty()) {
      throw std::runtime_error("net_loss on " + host + ": " + why);
    }
  }
  const std::string where = a.has("host")   ? a.text("host", "")
                            : a.has("seat") ? std::to_string(hosts.size()) + " seats' links"
                                            : "every link";
  net_losses_.push_back({{"wall_s", round2(wall_s())}, {"percent", percent}, {"where", where}});
  event("network: " + percent_text(percent) + " of packets dropped on " + where +
        " (each way, at random)");
}

void Cabin::set_links(const std::vector<std::string>& hosts, bool up) {
  for (const std::string& host : hosts) {
    if (up) {
      links_down_.erase(host);
    } else {
      links_down_.insert(host);
    }
    if (std::string why = hosts_->set_link(host, up); !why.empty()) {
      throw std::runtime_error(std::string("link of ") + host + (up ? " up: " : " down: ") + why);
    }
  }
  mark_cut_off();
}

void Cabin::mark_cut_off() {
  const bool hub_cut = links_down_.contains("hub");
  for (auto& s : seats_) {
    s->cut_off = hub_cut || links_down_.contains(seat_host(s->plan.seat_id));
    // A lockout change in flight no longer waits for a seat that cannot hear it.
    if (s->cut_off && !watches_.empty() && !watches_.back().all_acked_ms &&
        !watches_.back().ended_wall_ms) {
      watches_.back().expected_seats.erase(s->plan.seat_id);
    }
  }
}

void Cabin::net_cut(const FlightAction& a) {
  NetCut cut;
  cut.hosts = hosts_of(a);
  cut.what = a.has("host") ? "the " + a.text("host", "")
                           : (a.has("seat") ? "seat " + a.text("seat", "") : "every host");
  for (auto& s : seats_) {
    const bool was_cut_off = s->cut_off;
    const std::string host = seat_host(s->plan.seat_id);
    const bool cuts_it = std::find(cut.hosts.begin(), cut.hosts.end(), host) != cut.hosts.end() ||
                         std::find(cut.hosts.begin(), cut.hosts.end(), "hub") != cut.hosts.end();
    if (cuts_it && !was_cut_off && s->agent->running()) cut.seats.push_back(s.get());
  }
  cut.cut_wall_ms = wall_ms();
  set_links(cut.hosts, false);
  const double wall_s_cut = a.number("wall_s", 30);
  event("network: " + cut.what + " cut off for " + std::to_string(static_cast<int>(wall_s_cut)) +
        " wall s (" + std::to_string(cut.seats.size()) + " seats cut off from the hub)");
  cuts_.push_back(std::move(cut));
  const std::size_t index = cuts_.size() - 1;
  at(Clock::now() + s_duration(wall_s_cut), [this, index] { restore(index); });
}

void Cabin::restore(std::size_t index) {
  NetCut& cut = cuts_[index];
  set_links(cut.hosts, true);
  cut.restored_wall_ms = wall_ms();
  event("network: " + cut.what + " connected again");
}

// Polled from the flight's wait: each cut-off seat until it held itself locked, and after the
// restore until it rejoined; given up kRejoinAfterCutMs after the restore.
void Cabin::follow_cuts() {
  if (cuts_.empty() || ms_since(last_cut_poll_) < kCutPollMs) return;
  last_cut_poll_ = Clock::now();
  const double now = wall_ms();
  for (NetCut& cut : cuts_) {
    if (!cut.following) continue;
    bool pending = false;
    for (SeatRun* s : cut.seats) {
      const std::string& id = s->plan.seat_id;
      if (!s->agent->running()) continue;
      const bool need_held = !cut.held_locked_ms.contains(id) && !cut.restored_wall_ms;
      const bool need_rejoin = cut.restored_wall_ms && !cut.rejoined_ms.contains(id);
      if (!need_held && !need_rejoin) continue;
      pending = true;
      const std::optional<json> st = agent_status(*s);
      if (!st) continue;
      if (need_held && held_locked(*st)) cut.held_locked_ms[id] = now - cut.cut_wall_ms;
      if (need_rejoin && !s->cut_off && (*st)["lockout"].value("known", false) &&
          heard_by_hub(last_hub_, id)) {
        cut.rejoined_ms[id] = now - *cut.restored_wall_ms;
      }
    }
    const bool gave_up = cut.restored_wall_ms && now - *cut.restored_wall_ms > kRejoinAfterCutMs;
    if (cut.restored_wall_ms && (!pending || gave_up)) {
      cut.following = false;
      event("network: after " + cut.what + " was cut off, " +
            std::to_string(cut.rejoined_ms.size()) + " of " + std::to_string(cut.seats.size()) +
            " seats rejoined");
    }
  }
}

// ---- the backup discovery server ----------------------------------------------------------------

void Cabin::start_backup() {
  const std::vector<std::string> argv{o_.binaries.cabin_discovery_server,
                                      "--domain",
                                      std::to_string(domain_),
                                      "--dds-profile",
                                      dds_profile(),
                                      "--profiles",
                                      o_.binaries.dds_profiles,
                                      "--insecure",
                                      "--server-id",
                                      "1",
                                      "--discovery-servers",
                                      discovery_servers()};
  backup_ = std::make_unique<Process>(on_host(kBackupHost, argv), dir_ + "/backup-server.log",
                                      /*stdin_pipe=*/false, cabin_scheduling());
  pids_.push_back(backup_->pid());
}

void Cabin::lose_node(const FlightAction&) {
  backup_->signal(SIGKILL);
  backup_->stop(milliseconds(2000));
  if (hosts_) set_links({kBackupHost}, false);
  nodes_lost_.push_back({{"wall_s", round2(wall_s())}, {"node", kBackupHost}});
  event("network: the backup discovery server's node lost (process killed, link down)");
}

// ---- the report ---------------------------------------------------------------------------------

void Cabin::network_checks(ojson& report, ojson& checks) const {
  if (cuts_.empty() && net_losses_.empty() && nodes_lost_.empty()) return;
  ojson cuts = ojson::array();
  std::vector<std::string> late_held, not_rejoined;
  const double held_bound_ms = static_cast<double>(kAgentHubSilenceMs) + kHeldLockedSlackMs;
  for (const NetCut& cut : cuts_) {
    std::vector<double> held, rejoined;
    for (SeatRun* s : cut.seats) {
      const std::string& id = s->plan.seat_id;
      const auto h = cut.held_locked_ms.find(id);
      if (h == cut.held_locked_ms.end() || h->second > held_bound_ms) late_held.push_back(id);
      if (h != cut.held_locked_ms.end()) held.push_back(h->second);
      const auto r = cut.rejoined_ms.find(id);
      if (r == cut.rejoined_ms.end() || r->second > kRejoinAfterCutMs) not_rejoined.push_back(id);
      if (r != cut.rejoined_ms.end()) rejoined.push_back(r->second);
    }
    cuts.push_back(
        {{"what", cut.what},
         {"seats_cut_off", cut.seats.size()},
         {"cut_s", cut.restored_wall_ms
                       ? ojson(round1((*cut.restored_wall_ms - cut.cut_wall_ms) / 1000.0))
                       : ojson(nullptr)},
         {"held_locked_ms", summary_json(held)},
         {"rejoined_ms", summary_json(rejoined)}});
  }
  report["network"] = {
      {"losses", net_losses_}, {"cuts", std::move(cuts)}, {"nodes_lost", nodes_lost_}};
  if (cuts_.empty()) return;
  checks["cut_off_seats_held_locked"] = {
      {"passed", late_held.empty()},
      {"detail", late_held.empty()
                     ? "every cut-off seat held itself locked within its hub silence (" +
                           std::to_string(kAgentHubSilenceMs) + " ms) + " +
                           std::to_string(static_cast<int>(kHeldLockedSlackMs)) + " ms"
                     : "not held locked in time: " + join(late_held)}};
  checks["cut_off_seats_rejoined"] = {
      {"passed", not_rejoined.empty()},
      {"detail", not_rejoined.empty()
                     ? "every cut-off seat knew the lockout again and was heard by the hub "
                       "within " +
                           std::to_string(static_cast<int>(kRejoinAfterCutMs / 1000)) +
                           " s of its link coming back"
                     : "not rejoined in time: " + join(not_rejoined)}};
}

}  // namespace cabin_sim::detail
