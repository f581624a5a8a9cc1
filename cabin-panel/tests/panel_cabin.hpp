// A cabin for the panel's process tests: a real cabin-hub on loopback DDS (its own domain),
// three cabin-fake-seat seats (1A, 1B, 1C), a throwaway certificate made with openssl, accounts
// made with `cabin-panel add-user`, and cabin-panel serving HTTPS on a free port. With
// real_seat, 1C is a real seat-agent on a simulated seat (seat-board-sim, a 50th-percentile man
// at 100 deg) publishing its pressure maps, and the panel reads them (--dds-insecure), as it also
// does with panel_on_dds_ set; with hub_peers_, the hub and the panel are the hub's listed nodes
// and the real seat announces itself to those two only. Every child is stopped by its PID and every
// file removed; every wait is bounded.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "https_client.hpp"
#include "panel_files.hpp"
#include "proto/discovery.hpp"
#include "test_support/child_process.hpp"
#include "test_support/notify_listener.hpp"
#include "test_support/test_domain.hpp"

namespace panel_test {

using std::chrono::milliseconds;

constexpr milliseconds kStartLimit{20'000};
constexpr milliseconds kSeatsLimit{30'000};

// Each account's password; accounts are made with the format's minimum iterations (quick tests).
inline const std::map<std::string, std::pair<std::string, std::string>> kAccounts = {
    {"fa2", {"crew", "crew-password"}},
    {"tech", {"maintenance", "tech-password"}},
    {"watch", {"viewer", "view-password"}}};

// The data-mode of a seat in a view ("" when the view lacks it).
inline std::string mode_of(const nlohmann::json& view, const std::string& seat) {
  for (const auto& s : view["seats"]) {
    if (s["seat"] == seat) return s["mode"].get<std::string>();
  }
  return "";
}

class PanelCabin : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
  void TearDown() override {
    children_.clear();
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

  // The whole cabin, the panel last; `panel_args` are added to cabin-panel serve's.
  void start_cabin(int domain_offset, std::vector<std::string> panel_args = {},
                   bool real_seat = false) {
    dir_ = test_support::unique_tmp_path("panel-test");
    std::filesystem::create_directories(dir_);
    make_certificate();
    make_accounts();
    domain_ = proto_test::test_domain(domain_offset);
    db_ = dir_ + "/hub.db";
    socket_ = dir_ + "/hub.sock";
    std::ofstream(dir_ + "/seats.txt") << "1A\n1B\n1C\n2A\n";
    std::vector<std::string> hub_argv = {CABIN_HUB,
                                         "--db",
                                         db_,
                                         "--domain",
                                         std::to_string(domain_),
                                         "--profiles",
                                         CABIN_DDS_PROFILES,
                                         "--control-socket",
                                         socket_,
                                         "--insecure",
                                         "--seat-map",
                                         dir_ + "/seats.txt"};
    if (hub_peers_) {
      listed_nodes_ = "127.0.0.1:" + std::to_string(proto::default_discovery_port(domain_, 0)) +
                      ",127.0.0.1:" + std::to_string(proto::default_discovery_port(domain_, 1));
      hub_argv.insert(hub_argv.end(), {"--discovery", "hub_peers", "--discovery-servers",
                                       listed_nodes_, "--discovery-server-id", "0"});
    }
    hub_ = spawn(hub_argv);
    ASSERT_TRUE(test_support::wait_for_path(socket_, kStartLimit)) << hub_->output();
    for (const char* seat : {"1A", "1B", "1C"}) {
      if (real_seat && std::string(seat) == "1C") {
        start_real_seat(seat);
        continue;
      }
      spawn({CABIN_FAKE_SEAT, "--domain", std::to_string(domain_), "--profiles", CABIN_DDS_PROFILES,
             "--seat", seat, "--pressure-kpa", "80.0"});
    }
    if (real_seat || panel_on_dds_) {
      for (const char* arg : {"--dds-insecure", "--profiles", CABIN_DDS_PROFILES, "--domain"}) {
        panel_args.emplace_back(arg);
      }
      panel_args.push_back(std::to_string(domain_));
    }
    if (hub_peers_) {
      panel_args.insert(panel_args.end(), {"--discovery", "hub_peers", "--discovery-servers",
                                           listed_nodes_, "--discovery-server-id", "1"});
    }
    std::vector<std::string> argv = {CABIN_PANEL,
                                     "serve",
                                     "--address",
                                     "127.0.0.1",
                                     "--port",
                                     "0",
                                     "--cert",
                                     cert_,
                                     "--key",
                                     dir_ + "/panel.key",
                                     "--accounts",
                                     dir_ + "/users",
                                     "--control-socket",
                                     socket_,
                                     "--seat-map",
                                     dir_ + "/seats.txt",
                                     "--layout",
                                     "AB-C",
                                     "--db",
                                     db_};
    if (std::find(panel_args.begin(), panel_args.end(), "--poll-ms") == panel_args.end()) {
      argv.insert(argv.end(), {"--poll-ms", "200"});
    }
    argv.insert(argv.end(), panel_args.begin(), panel_args.end());
    if (notify_ != nullptr) {
      children_.push_back(test_support::start_supervised(*notify_, argv));
      panel_ = children_.back().get();
    } else {
      panel_ = spawn(argv);
    }
    const std::regex ready(R"("event":"ready".*"port":(\d+))");
    // The match points into `out`, so `out` outlives the wait.
    std::string out;
    std::smatch m;
    ASSERT_TRUE(test_support::wait_until(
        [&] {
          out = panel_->output();
          return std::regex_search(out, m, ready);
        },
        kStartLimit, milliseconds(50)))
        << panel_->output();
    port_ = static_cast<std::uint16_t>(std::stoi(m[1].str()));
  }

  Https https() const { return Https(port_, cert_); }

  // Logs in; the cookie ("__Host-panel=...") and the CSRF token.
  struct Login {
    std::string cookie;
    std::string csrf;
  };
  Login login(const std::string& user) {
    const Reply r = https().request(
        "POST", "/login",
        nlohmann::json{{"user", user}, {"password", kAccounts.at(user).second}}.dump());
    EXPECT_EQ(r.status, 200) << r.body;
    const std::string set_cookie = r.headers.count("Set-Cookie") ? r.headers.at("Set-Cookie") : "";
    return {set_cookie.substr(0, set_cookie.find(';')), r.json().value("csrf", std::string())};
  }

  // Bounded: polls /api/cabin until pred holds for the view.
  template <typename Pred>
  bool wait_for_view(const Login& who, Pred pred, milliseconds limit = kSeatsLimit) {
    return test_support::wait_until(
        [&] {
          const Reply r = https().request("GET", "/api/cabin", "", {{"Cookie", who.cookie}});
          return r.status == 200 && pred(r.json());
        },
        limit, milliseconds(200));
  }

  // Bounded: polls /api/seats/<seat> until pred holds for its detail, left in *detail.
  template <typename Pred>
  bool wait_for_seat(const Login& who, const std::string& seat, Pred pred, nlohmann::json* detail,
                     milliseconds limit = milliseconds(60'000)) {
    return test_support::wait_until(
        [&] {
          const Reply r =
              https().request("GET", "/api/seats/" + seat, "", {{"Cookie", who.cookie}});
          if (r.status != 200) return false;
          *detail = r.json();
          return pred(*detail);
        },
        limit, milliseconds(500));
  }

  test_support::ChildProcess* spawn(std::vector<std::string> argv) {
    children_.push_back(std::make_unique<test_support::ChildProcess>(std::move(argv)));
    return children_.back().get();
  }

  std::string dir_;
  std::string cert_;
  std::string db_;
  std::string socket_;
  int domain_ = 0;
  std::uint16_t port_ = 0;
  test_support::ChildProcess* hub_ = nullptr;
  test_support::ChildProcess* panel_ = nullptr;
  // When set, the panel starts under this service manager's notify socket (the others do not).
  test_support::NotifyListener* notify_ = nullptr;
  bool panel_on_dds_ = false;  // set before start_cabin: the panel reads the cabin network
  // Set before start_cabin: the hub's listed nodes are the hub (entry 0) and the panel (entry 1),
  // and the real seat announces itself to them only.
  bool hub_peers_ = false;
  std::string listed_nodes_;

 private:
  // A seat-agent on its simulated boards, joined to the hub's domain without DDS Security.
  void start_real_seat(const std::string& seat) {
    const std::string stem = dir_ + "/seat-" + seat;
    spawn({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", stem + ".pty", "--passenger", "m50",
           "--recline", "100", "--seed", "7"});
    ASSERT_TRUE(test_support::wait_for_path(stem + ".pty", kStartLimit));
    const nlohmann::json config = {
        {"controller", {{"mode", "auto"}}},
        {"lockout", {{"source", "hub"}}},
        {"paths", {{"status_file", stem + ".status.json"}, {"control_socket", stem + ".sock"}}},
        {"cabin",
         {{"domain_id", domain_},
          {"dds_profile", "loopback"},
          {"profiles_file", CABIN_DDS_PROFILES},
          {"outbox", stem + ".outbox.json"}}},
        {"logging", {{"format", "json"}}}};
    std::ofstream(stem + ".agent.json") << config.dump(2);
    std::vector<std::string> argv = {SEAT_AGENT,           "--seat-id",  seat, "--device",
                                     stem + ".pty",        "--protocol", "v1", "--config",
                                     stem + ".agent.json", "--insecure"};
    if (hub_peers_) {
      argv.insert(argv.end(), {"--discovery", "hub_peers", "--discovery-servers", listed_nodes_});
    }
    spawn(argv);
  }

  void make_certificate() {
    cert_ = dir_ + "/panel.crt";
    const test_support::RunResult r = make_self_signed_certificate(dir_);
    ASSERT_EQ(r.code, 0) << r.output;
  }
  void make_accounts() {
    for (const auto& [user, role_password] : kAccounts) {
      const test_support::RunResult r = add_account(CABIN_PANEL, dir_ + "/users", user,
                                                    role_password.first, role_password.second);
      ASSERT_EQ(r.code, 0) << r.output;
    }
  }
  std::vector<std::unique_ptr<test_support::ChildProcess>> children_;
};

}  // namespace panel_test
