// What cabin-panel costs: a real cabin-hub with N cabin-fake-seat seats on loopback DDS,
// cabin-panel before it, and C live clients (server-sent events over HTTPS, each its own thread
// and TLS connection) while the crew toggles the lockout once a second. Per client count: the
// events and bytes the panel pushed and the clients received per second, and the panel's and
// the hub's CPU (utime + stime from /proc over the run) and resident memory at its end.
//
//   build/dev/bench/panel_stream_bench [--seats 6] [--seconds 10] [--clients 1,16,64]
//
// Prints one markdown row per client count (docs/benchmarks.md "The crew panel").
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "https_client.hpp"
#include "panel_files.hpp"
#include "test_support/child_process.hpp"
#include "test_support/proc_sample.hpp"

namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

using test_support::ProcSample;
using test_support::sample;

std::vector<int> parse_list(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) out.push_back(std::stoi(part));
  return out;
}

struct Login {
  std::string cookie;
  std::string csrf;
};

}  // namespace

int main(int argc, char** argv) {
  int seats = 6;
  int seconds = 10;
  std::vector<int> client_counts = {1, 16, 64};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--seats") seats = std::stoi(argv[i + 1]);
    if (k == "--seconds") seconds = std::stoi(argv[i + 1]);
    if (k == "--clients") client_counts = parse_list(argv[i + 1]);
  }
  const std::string dir = test_support::unique_tmp_path("panel-bench");
  std::filesystem::create_directories(dir);
  const std::string cert = dir + "/panel.crt";
  if (panel_test::make_self_signed_certificate(dir).code != 0 ||
      panel_test::add_account(CABIN_PANEL, dir + "/users", "bench", "crew", "bench-password")
              .code != 0) {
    std::fprintf(stderr, "panel_stream_bench: cannot make the certificate or the account\n");
    return 1;
  }
  const int domain = static_cast<int>(::getpid() % 150) + 80;
  const std::string socket = dir + "/hub.sock";
  std::vector<std::unique_ptr<test_support::ChildProcess>> children;
  const auto spawn = [&](std::vector<std::string> a) {
    children.push_back(std::make_unique<test_support::ChildProcess>(std::move(a)));
    return children.back().get();
  };
  test_support::ChildProcess* hub =
      spawn({CABIN_HUB, "--db", dir + "/hub.db", "--domain", std::to_string(domain), "--profiles",
             CABIN_DDS_PROFILES, "--control-socket", socket, "--insecure"});
  if (!test_support::wait_for_path(socket, milliseconds(20'000))) return 1;
  for (int s = 0; s < seats; ++s) {
    spawn({CABIN_FAKE_SEAT, "--domain", std::to_string(domain), "--profiles", CABIN_DDS_PROFILES,
           "--seat", std::to_string(s / 6 + 1) + std::string(1, static_cast<char>('A' + s % 6)),
           "--pressure-kpa", "80.0"});
  }
  test_support::ChildProcess* panel =
      spawn({CABIN_PANEL, "serve", "--address", "127.0.0.1", "--port", "0", "--cert", cert, "--key",
             dir + "/panel.key", "--accounts", dir + "/users", "--control-socket", socket,
             "--max-event-clients", "256"});
  const std::regex ready(R"("event":"ready".*"port":(\d+))");
  std::smatch m;
  std::string out;
  if (!test_support::wait_until(
          [&] {
            out = panel->output();
            return std::regex_search(out, m, ready);
          },
          milliseconds(20'000), milliseconds(50))) {
    std::fprintf(stderr, "panel_stream_bench: cabin-panel did not start\n%s\n", out.c_str());
    return 1;
  }
  const auto port = static_cast<std::uint16_t>(std::stoi(m[1].str()));
  panel_test::Https https(port, cert);
  const panel_test::Reply r =
      https.request("POST", "/login", R"({"user":"bench","password":"bench-password"})");
  const std::string set_cookie = r.headers.count("Set-Cookie") ? r.headers.at("Set-Cookie") : "";
  const Login who{set_cookie.substr(0, set_cookie.find(';')), r.json().value("csrf", "")};
  // Every seat heard before measuring.
  test_support::wait_until(
      [&] {
        const auto v = https.request("GET", "/api/cabin", "", {{"Cookie", who.cookie}}).json();
        int heard = 0;
        for (const auto& s : v["seats"]) heard += s.value("heard", false) ? 1 : 0;
        return heard == seats;
      },
      milliseconds(30'000), milliseconds(200));

  std::printf(
      "| seats | clients | s | events/s pushed (all clients) | events/s per client | KiB/s "
      "pushed | panel CPU %% | panel RSS MiB | hub CPU %% | hub RSS MiB |\n");
  std::printf("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  for (const int clients : client_counts) {
    std::atomic<bool> stop{false};
    std::atomic<long> events{0};
    std::atomic<long> bytes{0};
    std::vector<std::thread> readers;
    std::atomic<int> connected{0};
    for (int c = 0; c < clients; ++c) {
      readers.emplace_back([&] {
        try {
          panel_test::EventStream stream(port, cert, who.cookie);
          stream.next(milliseconds(5000));  // the first view, not counted
          ++connected;
          while (!stop) {
            if (auto e = stream.next(milliseconds(500))) {
              ++events;
              bytes += static_cast<long>(e->data.dump().size());
            }
          }
        } catch (const std::exception& e) {
          std::fprintf(stderr, "client: %s\n", e.what());
          ++connected;
        }
      });
    }
    test_support::wait_until([&] { return connected == clients; }, milliseconds(30'000),
                             milliseconds(20));
    const ProcSample panel0 = sample(panel->pid());
    const ProcSample hub0 = sample(hub->pid());
    const auto t0 = Clock::now();
    for (int s = 0; s < seconds; ++s) {
      const std::string body =
          s % 2 == 0 ? R"({"on":true,"reason":"turbulence"})" : R"({"on":false})";
      https.request("POST", "/api/lockout", body,
                    {{"Cookie", who.cookie}, {"X-CSRF-Token", who.csrf}});
      std::this_thread::sleep_until(t0 + std::chrono::seconds(s + 1));
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const ProcSample panel1 = sample(panel->pid());
    const ProcSample hub1 = sample(hub->pid());
    stop = true;
    for (auto& t : readers) t.join();
    std::printf("| %d | %d | %.0f | %.1f | %.2f | %.1f | %.1f | %.1f | %.1f | %.1f |\n", seats,
                clients, elapsed, static_cast<double>(events) / elapsed,
                static_cast<double>(events) / elapsed / clients,
                static_cast<double>(bytes) / 1024.0 / elapsed,
                100.0 * (panel1.cpu_s - panel0.cpu_s) / elapsed, panel1.rss_mib,
                100.0 * (hub1.cpu_s - hub0.cpu_s) / elapsed, hub1.rss_mib);
    std::fflush(stdout);
  }
  children.clear();
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return 0;
}
