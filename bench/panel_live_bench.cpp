// What the crew sees of a lockout, and what the panel costs while the seats stream: a real
// cabin-hub, N real seat-agents on simulated seats (seat-board-sim, a passenger in each, boards
// niced as in cabin-sim), cabin-panel reading their maps and statuses (--dds-insecure), and
// Debian's chromium showing the page with one seat's detail (its live heat map) open.
//
//   1. C lockout changes at the hub (its control socket, as cabin-ctl sends them), each from
//      just before the request until the page's DOM shows it: a MutationObserver in the page
//      stamps the summary's data-lockout change on the same wall clock. A pause of 0..poll ms
//      (fixed pseudo-random) after each, so the changes fall at every phase of the panel's poll.
//   2. The panel's CPU (utime + stime from /proc) and RSS over those changes, and the maps and
//      statuses it read a second (from its `stopped` log line), beside the hub's CPU.
//
//   build/dev/bench/panel_live_bench [--seats 30] [--changes 50] [--poll-ms 500]
//
// Prints one markdown row (docs/benchmarks.md "The crew panel").
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "devtools_client.hpp"
#include "https_client.hpp"
#include "hub_runtime/control_socket.hpp"
#include "panel_files.hpp"
#include "test_support/child_process.hpp"
#include "test_support/proc_sample.hpp"

namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kStartLimit{240'000};
constexpr milliseconds kChangeLimit{10'000};

using test_support::ProcSample;
using test_support::sample;

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(i, v.size() - 1)];
}

std::string seat_name(int i) {
  return std::to_string(i / 6 + 1) + std::string(1, static_cast<char>('A' + i % 6));
}

bool wait_page(panel_test::DevTools& page, const std::string& expression, milliseconds limit) {
  return test_support::wait_until(
      [&] {
        try {
          return page.evaluate(expression) == json(true);
        } catch (const std::exception&) {
          return false;
        }
      },
      limit, milliseconds(50));
}

// The page stamps each change of the summary's lockout: [state, wall ms].
constexpr const char* kObserver = R"((() => {
  window.__lockout = [];
  const s = document.getElementById('summary');
  new MutationObserver(() => window.__lockout.push([s.dataset.lockout,
      performance.timeOrigin + performance.now()])).observe(s, {attributes: true,
      attributeFilter: ['data-lockout']});
  return true;
})())";

}  // namespace

int main(int argc, char** argv) {
  int seats = 30;
  int changes = 50;
  int poll_ms = 500;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--seats") seats = std::stoi(argv[i + 1]);
    if (k == "--changes") changes = std::stoi(argv[i + 1]);
    if (k == "--poll-ms") poll_ms = std::stoi(argv[i + 1]);
  }
  const std::string dir = test_support::unique_tmp_path("panel-live-bench");
  std::filesystem::create_directories(dir);
  const std::string cert = dir + "/panel.crt";
  if (panel_test::make_self_signed_certificate(dir).code != 0 ||
      panel_test::add_account(CABIN_PANEL, dir + "/users", "fa2", "crew", "bench-password").code !=
          0) {
    std::fprintf(stderr, "panel_live_bench: cannot make the certificate or the account\n");
    return 1;
  }
  const int domain = static_cast<int>(::getpid() % 150) + 80;
  const std::string socket = dir + "/hub.sock";
  {
    std::ofstream map(dir + "/seats.txt");
    for (int s = 0; s < seats; ++s) map << seat_name(s) << "\n";
  }
  std::vector<std::unique_ptr<test_support::ChildProcess>> children;
  const auto spawn = [&](std::vector<std::string> a) {
    children.push_back(std::make_unique<test_support::ChildProcess>(std::move(a)));
    return children.back().get();
  };
  test_support::ChildProcess* hub =
      spawn({CABIN_HUB, "--db", dir + "/hub.db", "--domain", std::to_string(domain), "--profiles",
             CABIN_DDS_PROFILES, "--control-socket", socket, "--insecure", "--seat-map",
             dir + "/seats.txt"});
  if (!test_support::wait_for_path(socket, milliseconds(20'000))) return 1;
  for (int s = 0; s < seats; ++s) {
    const std::string stem = dir + "/seat-" + seat_name(s);
    const char* passengers[] = {"f05", "m50", "m95"};
    spawn({"/usr/bin/nice", "-n", "10", SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link",
           stem + ".pty", "--passenger", passengers[s % 3], "--recline", "100", "--seed",
           std::to_string(s + 1)});
  }
  for (int s = 0; s < seats; ++s) {
    const std::string stem = dir + "/seat-" + seat_name(s);
    if (!test_support::wait_for_path(stem + ".pty", milliseconds(20'000))) return 1;
    const json config = {
        {"controller", {{"mode", "auto"}}},
        {"lockout", {{"source", "hub"}}},
        {"paths", {{"status_file", stem + ".status.json"}, {"control_socket", stem + ".sock"}}},
        {"cabin",
         {{"domain_id", domain},
          {"dds_profile", "loopback"},
          {"profiles_file", CABIN_DDS_PROFILES},
          {"outbox", stem + ".outbox.json"}}},
        {"logging", {{"format", "json"}}}};
    std::ofstream(stem + ".agent.json") << config.dump(2);
    spawn({SEAT_AGENT, "--seat-id", seat_name(s), "--device", stem + ".pty", "--protocol", "v1",
           "--config", stem + ".agent.json", "--insecure"});
  }
  test_support::ChildProcess* panel = spawn({CABIN_PANEL,
                                             "serve",
                                             "--address",
                                             "127.0.0.1",
                                             "--port",
                                             "0",
                                             "--cert",
                                             cert,
                                             "--key",
                                             dir + "/panel.key",
                                             "--accounts",
                                             dir + "/users",
                                             "--control-socket",
                                             socket,
                                             "--seat-map",
                                             dir + "/seats.txt",
                                             "--poll-ms",
                                             std::to_string(poll_ms),
                                             "--dds-insecure",
                                             "--domain",
                                             std::to_string(domain),
                                             "--profiles",
                                             CABIN_DDS_PROFILES});
  const std::regex ready(R"("event":"ready".*"port":(\d+))");
  std::smatch m;
  std::string out;
  if (!test_support::wait_until(
          [&] {
            out = panel->output();
            return std::regex_search(out, m, ready);
          },
          milliseconds(20'000), milliseconds(50))) {
    std::fprintf(stderr, "panel_live_bench: cabin-panel did not start\n%s\n", out.c_str());
    return 1;
  }
  const auto port = static_cast<std::uint16_t>(std::stoi(m[1].str()));
  int heard = 0;
  test_support::wait_until(
      [&] {
        const auto r = cabin_hub::control_request(socket, R"({"cmd":"status"})", 2000);
        if (r.status != cabin_hub::ControlStatus::kOk) return false;
        heard = 0;
        const json answer = json::parse(r.line, nullptr, false);  // outlives the loop below
        if (!answer.is_object() || !answer.contains("result")) return false;
        for (const auto& s : answer["result"]["seats"]) {
          heard += s.value("heard", false) ? 1 : 0;
        }
        return heard == seats;
      },
      kStartLimit, milliseconds(500));
  if (heard < seats) {
    std::fprintf(stderr, "panel_live_bench: the hub heard %d of %d seats\n", heard, seats);
    for (auto& c : children) {
      if (!c->running()) std::fprintf(stderr, "exited: %s\n", c->output().substr(0, 600).c_str());
    }
    return 1;
  }

  panel_test::Chromium chromium(dir + "/chromium-profile");
  panel_test::DevTools page(chromium.port(), chromium.browser_path());
  page.open("https://127.0.0.1:" + std::to_string(port) + "/");
  if (!wait_page(page,
                 "!!document.getElementById('login-view') && "
                 "!document.getElementById('login-view').hidden",
                 milliseconds(30'000))) {
    return 1;
  }
  page.evaluate(
      "document.getElementById('login-user').value = 'fa2';"
      "document.getElementById('login-password').value = 'bench-password';"
      "document.getElementById('login-submit').click(); true");
  if (!wait_page(page, "!!document.querySelector('[data-seat=\"1A\"]')", milliseconds(30'000))) {
    return 1;
  }
  page.evaluate("document.querySelector('[data-seat=\"1A\"]').click(); true");
  if (!wait_page(page, "!!document.getElementById('heatmap')", milliseconds(30'000))) {
    std::fprintf(stderr, "panel_live_bench: no heat map on the page\n");
    return 1;
  }
  page.evaluate(kObserver);

  std::mt19937 gen(1);
  std::uniform_int_distribution<int> pause(0, poll_ms);
  std::vector<double> latencies;
  double rss_max = 0;
  const ProcSample panel0 = sample(panel->pid());
  const ProcSample hub0 = sample(hub->pid());
  const auto t_start = Clock::now();
  for (int c = 0; c < changes; ++c) {
    const bool on = c % 2 == 0;
    const json request =
        on ? json{{"cmd", "lockout"}, {"on", true}, {"reason", "crew"}, {"actor", "bench"}}
           : json{{"cmd", "lockout"}, {"on", false}, {"actor", "bench"}};
    const double sent = wall_ms();
    const auto reply = cabin_hub::control_request(socket, request.dump(), 5000);
    if (reply.status != cabin_hub::ControlStatus::kOk) {
      std::fprintf(stderr, "panel_live_bench: the hub did not answer: %s\n", reply.error.c_str());
      return 1;
    }
    const std::string want = on ? "on" : "off";
    const std::string seen_js = "(() => { const e = window.__lockout.find(x => x[0] === '" + want +
                                "' && x[1] >= " + std::to_string(sent - 1.0) +
                                "); return e ? e[1] : null; })()";
    json seen;
    test_support::wait_until(
        [&] {
          seen = page.evaluate(seen_js);
          return seen.is_number();
        },
        kChangeLimit, milliseconds(5));
    if (!seen.is_number()) {
      std::fprintf(stderr, "panel_live_bench: change %d not shown within 10 s\n", c);
      return 1;
    }
    latencies.push_back(seen.get<double>() - sent);
    page.evaluate("window.__lockout = []; true");
    rss_max = std::max(rss_max, sample(panel->pid()).rss_mib);
    std::this_thread::sleep_for(milliseconds(pause(gen)));
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - t_start).count();
  const ProcSample panel1 = sample(panel->pid());
  const ProcSample hub1 = sample(hub->pid());
  panel->stop();
  const std::string log = panel->output();
  const std::regex stopped(R"("dds_maps":(\d+).*"dds_statuses":(\d+))");
  std::smatch s;
  const bool counted = std::regex_search(log, s, stopped);
  std::printf(
      "| seats | changes | poll ms | lockout -> page p50 ms | p99 ms | max ms | panel CPU %% | "
      "panel RSS MiB (max) | hub CPU %% | maps + statuses read (whole run) |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  std::printf("| %d | %d | %d | %.0f | %.0f | %.0f | %.1f | %.1f | %.1f | %s |\n", seats, changes,
              poll_ms, percentile(latencies, 0.5), percentile(latencies, 0.99),
              *std::max_element(latencies.begin(), latencies.end()),
              100.0 * (panel1.cpu_s - panel0.cpu_s) / elapsed, rss_max,
              100.0 * (hub1.cpu_s - hub0.cpu_s) / elapsed,
              counted ? (s[1].str() + " + " + s[2].str()).c_str() : "-");
  std::fflush(stdout);
  children.clear();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
