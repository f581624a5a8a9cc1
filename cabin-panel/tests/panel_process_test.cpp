// cabin-panel as a process in front of a real cabin-hub with three seats on loopback DDS:
// logins over HTTPS, the cabin, the live stream, actions through the hub audited with the user,
// and the defences (no session, no CSRF token, another origin, too many failed logins) each
// shown against the same request that works.
#include <gtest/gtest.h>

#include "panel_cabin.hpp"

namespace panel_test {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

class PanelProcess : public PanelCabin {};

bool all_seats(const json& view, const std::string& mode) {
  for (const char* seat : {"1A", "1B", "1C"}) {
    if (mode_of(view, seat) != mode) return false;
  }
  return true;
}

TEST_F(PanelProcess, LogsInReadsTheCabinAndFollowsALockoutLive) {
  start_cabin(66);
  const Login crew = login("fa2");
  EXPECT_EQ(crew.cookie.rfind("__Host-panel=", 0), 0u) << crew.cookie;
  EXPECT_EQ(crew.csrf.size(), 64u);

  const Reply first = https().request("POST", "/login",
                                      json{{"user", "tech"}, {"password", "tech-password"}}.dump());
  const std::string set_cookie = first.headers.at("Set-Cookie");
  EXPECT_NE(set_cookie.find("; Secure"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; HttpOnly"), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("; SameSite=Strict"), std::string::npos) << set_cookie;

  ASSERT_TRUE(wait_for_view(crew, [](const json& v) { return all_seats(v, "auto"); }))
      << panel_->output();
  const json view = https().request("GET", "/api/cabin", "", {{"Cookie", crew.cookie}}).json();
  EXPECT_TRUE(view["hub"]["reachable"]);
  EXPECT_EQ(view["phase"], "boarding");
  EXPECT_EQ(view["layout"]["groups"], json::parse(R"([["A","B"],["C"]])"));
  EXPECT_EQ(mode_of(view, "2A"), "unknown");  // in the seat map, never heard by the hub
  EXPECT_EQ(view["you"]["role"], "crew");

  EventStream events(port_, cert_, crew.cookie);
  EXPECT_NE(events.head().find("text/event-stream"), std::string::npos) << events.head();
  const std::optional<Event> initial = events.next(milliseconds(5000));
  ASSERT_TRUE(initial);
  EXPECT_EQ(initial->name, "cabin");

  const Reply on =
      https().request("POST", "/api/lockout", json{{"on", true}, {"reason", "turbulence"}}.dump(),
                      {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}});
  ASSERT_EQ(on.status, 200) << on.body;
  EXPECT_TRUE(on.json()["result"]["active"]);

  // The stream shows the seats going to locked, without asking.
  bool locked = false;
  for (int i = 0; i < 200 && !locked; ++i) {
    const std::optional<Event> e = events.next(milliseconds(15'000));
    ASSERT_TRUE(e) << "no event after " << i << ": " << events.last_error() << "\n"
                   << panel_->output();
    if (e->name == "cabin") {
      locked = e->data["lockout"].value("active", false) && all_seats(e->data, "locked");
    }
  }
  EXPECT_TRUE(locked);

  // The hub audited the lockout with the panel's user as the actor.
  const auto audit = [&] {
    return test_support::run_to_end(
        {CABIN_CTL, "audit", "--db", db_, "--kind", "lockout", "--json"}, std::chrono::seconds(10));
  };
  EXPECT_TRUE(test_support::wait_until(
      [&] { return audit().output.find("\"panel:fa2\"") != std::string::npos; },
      milliseconds(10'000), milliseconds(200)))
      << audit().output;
}

// The hub's CabinState on the cabin network rings the panel: a lockout the crew set with
// cabin-ctl reaches the live stream long before the next poll, which is a minute away. Without
// the doorbell the stream stays silent for that minute.
TEST_F(PanelProcess, ALockoutAtTheHubReachesTheStreamBeforeTheNextPoll) {
  panel_on_dds_ = true;
  start_cabin(73, {"--poll-ms", "60000"});
  const Login crew = login("fa2");
  // The seats come up through the doorbell too (seats reporting is part of what it compares).
  ASSERT_TRUE(wait_for_view(crew, [](const json& v) { return all_seats(v, "auto"); }))
      << panel_->output();
  EventStream events(port_, cert_, crew.cookie);
  const std::optional<Event> initial = events.next(milliseconds(5000));
  ASSERT_TRUE(initial);
  ASSERT_FALSE(initial->data["lockout"].value("active", true));

  const test_support::RunResult on = test_support::run_to_end(
      {CABIN_CTL, "--control-socket", socket_, "lockout", "on", "--reason", "turbulence"},
      std::chrono::seconds(10));
  ASSERT_EQ(on.code, 0) << on.output;

  bool locked = false;
  for (int i = 0; i < 50 && !locked; ++i) {
    const std::optional<Event> e = events.next(milliseconds(20'000));
    ASSERT_TRUE(e) << "no event after " << i << ": " << events.last_error() << "\n"
                   << panel_->output();
    if (e->name == "cabin") {
      locked = e->data["lockout"].value("active", false) && all_seats(e->data, "locked");
    }
  }
  EXPECT_TRUE(locked);
}

// In a hub_peers cabin a seat announces itself to the hub's listed nodes only, so a panel that
// reads the seats' maps is one of them: here entry 1, beside the hub at entry 0.
TEST_F(PanelProcess, AsAListedNodeOfAHubPeersCabinItReadsARealSeatsMap) {
  hub_peers_ = true;
  start_cabin(74, {}, /*real_seat=*/true);
  EXPECT_NE(panel_->output().find(R"("event":"ready")"), std::string::npos) << panel_->output();
  const Login crew = login("fa2");
  json detail;
  ASSERT_TRUE(wait_for_seat(
      crew, "1C", [](const json& d) { return d.contains("pressure_map") && d.contains("comfort"); },
      &detail))
      << detail.dump() << "\n"
      << panel_->output();
  EXPECT_EQ(detail["pressure_map"]["kpa"].size(), 72U);
  // The hub heard the seat through the same list.
  ASSERT_TRUE(wait_for_view(crew, [](const json& v) { return mode_of(v, "1C") == "auto"; }))
      << hub_->output();
}

TEST(PanelArguments, HubPeersNeedsTheListAndThePanelsEntryInIt) {
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{"--discovery", "hub_peers"},
        std::vector<std::string>{"--discovery", "hub_peers", "--discovery-servers",
                                 "127.0.0.1:7600", "--discovery-server-id", "1"},
        std::vector<std::string>{"--discovery", "hub_peers", "--discovery-servers", "hub:7600",
                                 "--discovery-server-id", "0"}}) {
    std::vector<std::string> argv = {CABIN_PANEL,        "serve",       "--cert",
                                     "/nonexistent.crt", "--key",       "/nonexistent.key",
                                     "--accounts",       "/nonexistent"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    const test_support::RunResult r = test_support::run_to_end(argv, std::chrono::seconds(10));
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("--discovery hub_peers: "), std::string::npos) << r.output;
  }
}

TEST_F(PanelProcess, WithoutASessionOrItsCsrfTokenNothingIsReadOrChanged) {
  start_cabin(67);
  const Login crew = login("fa2");
  const std::string body = json{{"on", true}, {"reason", "crew"}}.dump();

  // No session: refused, for reads and writes.
  EXPECT_EQ(https().request("GET", "/api/cabin").status, 401);
  EXPECT_EQ(https().request("GET", "/api/events").status, 401);
  EXPECT_EQ(https().request("POST", "/api/lockout", body, {{"X-CSRF-Token", crew.csrf}}).status,
            401);
  EXPECT_EQ(
      https()
          .request("GET", "/api/cabin", "", {{"Cookie", "__Host-panel=" + std::string(64, 'a')}})
          .status,
      401);

  // The session's cookie alone (what a cross-site request would carry): refused.
  const Reply no_token = https().request("POST", "/api/lockout", body, {{"Cookie", crew.cookie}});
  EXPECT_EQ(no_token.status, 403);
  EXPECT_EQ(no_token.json()["error"], "csrf");
  const Reply wrong_token =
      https().request("POST", "/api/lockout", body,
                      {{"Cookie", crew.cookie}, {"X-CSRF-Token", std::string(64, '0')}});
  EXPECT_EQ(wrong_token.status, 403);
  const Reply other_origin = https().request(
      "POST", "/api/lockout", body,
      {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}, {"Origin", "https://evil.example"}});
  EXPECT_EQ(other_origin.status, 403);
  const Reply as_form = https().request("POST", "/api/lockout", "on=true",
                                        {{"Cookie", crew.cookie},
                                         {"X-CSRF-Token", crew.csrf},
                                         {"Content-Type", "application/x-www-form-urlencoded"}});
  EXPECT_EQ(as_form.status, 415);
  const json view = https().request("GET", "/api/cabin", "", {{"Cookie", crew.cookie}}).json();
  EXPECT_FALSE(view["lockout"].value("active", true)) << view["lockout"];

  // The same request with the token: done. The defence above is what stopped it.
  const Reply ok = https().request(
      "POST", "/api/lockout", body,
      {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}, {"Origin", "https://127.0.0.1"}});
  EXPECT_EQ(ok.status, 200) << ok.body;

  // Logged out, the cookie is worth nothing.
  EXPECT_EQ(
      https()
          .request("POST", "/logout", "{}", {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}})
          .status,
      200);
  EXPECT_EQ(https().request("GET", "/api/cabin", "", {{"Cookie", crew.cookie}}).status, 401);
}

TEST_F(PanelProcess, RolesDecideAndTheHubRefusesMaintenanceDuringALockout) {
  start_cabin(68);
  const Login viewer = login("watch");
  const Login crew = login("fa2");
  const Login tech = login("tech");
  ASSERT_TRUE(wait_for_view(crew, [](const json& v) { return all_seats(v, "auto"); }));
  const auto post = [&](const Login& who, const std::string& path, const json& body) {
    return https().request("POST", path, body.dump(),
                           {{"Cookie", who.cookie}, {"X-CSRF-Token", who.csrf}});
  };
  EXPECT_EQ(post(viewer, "/api/lockout", {{"on", true}, {"reason", "crew"}}).status, 403);
  EXPECT_EQ(post(crew, "/api/seats/1A/maintain", {{"kind", "zero_check"}}).status, 403);
  const Reply illegal = post(crew, "/api/phase", {{"phase", "takeoff"}});
  EXPECT_EQ(illegal.status, 409) << illegal.body;  // the hub: boarding -> takeoff not allowed
  EXPECT_EQ(illegal.json()["error"], "refused");
  EXPECT_EQ(post(crew, "/api/phase", {{"phase", "taxi_out"}}).status, 200);  // a lockout phase
  const Reply during = post(tech, "/api/seats/1A/maintain", {{"kind", "zero_check"}});
  EXPECT_EQ(during.status, 409) << during.body;
  EXPECT_EQ(post(tech, "/api/seats/9K/reset", json::object()).status, 404);  // not in the hub
  EXPECT_EQ(https().request("GET", "/api/seats/1A", "", {{"Cookie", viewer.cookie}}).json()["seat"],
            "1A");
  // The maintenance pages read the hub's database.
  const Reply due = https().request("GET", "/api/maintenance/due?older_than=90d", "",
                                    {{"Cookie", viewer.cookie}});
  EXPECT_EQ(due.status, 200) << due.body;
  EXPECT_FALSE(due.json()["due"].empty());
  EXPECT_EQ(
      https()
          .request("GET", "/api/maintenance/history?kind=polish", "", {{"Cookie", viewer.cookie}})
          .status,
      400);
}

TEST_F(PanelProcess, AClientThatStopsReadingIsDroppedAndTheOthersGoOn) {
  start_cabin(71, {"--client-queue-events", "4"});
  const Login crew = login("fa2");
  ASSERT_TRUE(wait_for_view(crew, [](const json& v) { return all_seats(v, "auto"); }));
  // A client that never reads after its request, with a small receive buffer: the kernel's
  // buffers fill, then the panel's queue of 4.
  EventStream slow(port_, cert_, crew.cookie, 4096);
  EventStream reader(port_, cert_, crew.cookie);
  ASSERT_TRUE(reader.next(milliseconds(5000)));
  bool dropped = false;
  int received = 0;
  for (int toggle = 0; toggle < 120 && !dropped; ++toggle) {
    const json body =
        toggle % 2 == 0 ? json{{"on", true}, {"reason", "turbulence"}} : json{{"on", false}};
    ASSERT_EQ(https()
                  .request("POST", "/api/lockout", body.dump(),
                           {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}})
                  .status,
              200);
    // The reader takes what comes within a poll or two: it keeps up.
    while (reader.next(milliseconds(300))) ++received;
    dropped = panel_->output().find("\"client_dropped\"") != std::string::npos;
  }
  EXPECT_TRUE(dropped) << panel_->output();
  EXPECT_GT(received, 10);
  // The panel goes on serving, the reader still gets the changes.
  EXPECT_EQ(https().request("GET", "/api/cabin", "", {{"Cookie", crew.cookie}}).status, 200);
  https().request("POST", "/api/phase", json{{"phase", "taxi_out"}}.dump(),
                  {{"Cookie", crew.cookie}, {"X-CSRF-Token", crew.csrf}});
  EXPECT_TRUE(reader.next(milliseconds(10'000)));
}

TEST_F(PanelProcess, FailedLoginsAreRateLimited) {
  start_cabin(69);
  const auto attempt = [&](const std::string& password) {
    return https().request("POST", "/login", json{{"user", "fa2"}, {"password", password}}.dump());
  };
  for (int i = 0; i < 5; ++i) EXPECT_EQ(attempt("wrong-password").status, 401) << i;
  const Reply limited = attempt("crew-password");  // even the right one, now
  EXPECT_EQ(limited.status, 429) << limited.body;
  EXPECT_EQ(limited.headers.count("Retry-After"), 1u);
  EXPECT_EQ(attempt("wrong-password").status, 429);
  // Another user from the same address is blocked too (the address is a key).
  EXPECT_EQ(
      https()
          .request("POST", "/login", json{{"user", "tech"}, {"password", "tech-password"}}.dump())
          .status,
      429);
  EXPECT_NE(panel_->output().find("\"login_limited\""), std::string::npos);
}

// Under systemd (Type=notify, WatchdogSec=1s; the test is the manager): READY=1 once the panel
// listens, keep-alives from the thread that owns its state, none while it is stopped.
TEST_F(PanelProcess, UnderItsServiceManagerReadyWhenListeningKeepAlivesFromItsLoop) {
  test_support::NotifyListener listener("@panel-notify-test-" + std::to_string(::getpid()));
  notify_ = &listener;
  start_cabin(72);
  ASSERT_TRUE(listener.wait_for("READY=1", kStartLimit)) << panel_->output();
  EXPECT_EQ(https().request("GET", "/").status, 200);
  test_support::expect_keepalives_stop_while_stalled(*panel_, listener);
  test_support::expect_stopping_at_sigterm(*panel_, listener);
}

}  // namespace
}  // namespace panel_test
