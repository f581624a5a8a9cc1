// The gate link end to end: fleet-server processes with mutual TLS on a PostgreSQL of the
// test's own, the aircraft's uplink (fleet/uplink.hpp) sending through a proxy that cuts the
// link (fleet/cut_proxy.hpp).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "fleet/batch_json.hpp"
#include "fleet/cut_proxy.hpp"
#include "fleet/uplink.hpp"
#include "gate_fixture.hpp"

namespace {

using fleet::CutProxy;
using fleet::ItemKind;
using fleet_test::client_options;
using fleet_test::FleetServerProcess;
using fleet_test::kAircraft;
using fleet_test::kOtherAircraft;

// `count` items of every kind but removals, their ids numbered from `first` (unique per test).
fleet::Batch items(int first, int count, const std::string& aircraft = kAircraft) {
  fleet::Batch b{.aircraft_id = aircraft};
  for (int n = first; n < first + count; ++n) {
    fleet::Batch one = fleet_test::mixed_batch(1, n);
    b.records.push_back(one.records[0]);
    b.calibration_sets.push_back(one.calibration_sets[0]);
    b.findings.push_back(one.findings[0]);
    b.audit_rows.push_back(one.audit_rows[0]);
    b.contributions.push_back(one.contributions[0]);
    b.installations.push_back(one.installations[0]);
  }
  return b;
}

fleet::Batch numbered(fleet::Batch b, std::int64_t seq) {
  b.batch_seq = seq;
  return b;
}

class GateLink : public fleet_test::GateTest {
 protected:
  fleet::Result<fleet::HttpsResponse> post(const FleetServerProcess& server, const std::string& who,
                                           const fleet::Batch& batch) {
    fleet::HttpsClient client(client_options(pki_, who, server.port()));
    return client.request("POST", "/v1/batches", fleet::batch_to_json(batch));
  }

  fleet::UplinkOptions uplink_options(std::uint16_t port, std::size_t max_items = 30) {
    fleet::UplinkOptions o;
    o.ground = client_options(pki_, kAircraft, port);
    o.ground.timeout = std::chrono::milliseconds(5000);
    o.state_path = pki_.path("uplink-state.json");
    o.max_batch_items = max_items;
    o.backoff = {.first_ms = 0, .max_ms = 0};  // the tests pass no time between attempts
    return o;
  }

  std::int64_t confirmed(const std::string& aircraft = kAircraft) {
    auto s = store().sync_state(aircraft);
    return s.ok() ? s->confirmed_seq : 0;
  }
};

// The server may log a refusal after the client has seen it: waited for, up to 5 s.
bool logs(const FleetServerProcess& server, const std::string& text) {
  return test_support::wait_until([&] { return server.log().find(text) != std::string::npos; },
                                  std::chrono::milliseconds(5000), std::chrono::milliseconds(20));
}

TEST_F(GateLink, AClientWithoutACertificateIsServedOnlyWhereTheCheckIsOff) {
  {  // the attack, where the server does not ask for a certificate
    FleetServerProcess open_server(pki_, conninfo(), /*insecure=*/true);
    ASSERT_TRUE(open_server.listening()) << open_server.log();
    auto response = post(open_server, "", numbered(items(1, 1), 1));
    ASSERT_TRUE(response.ok()) << response.to_string();
    EXPECT_EQ(response->status, 200) << response->body;
    EXPECT_EQ(count(ItemKind::kRecord), 1);
  }
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto response = post(server, "", numbered(items(10, 1), 2));
  ASSERT_FALSE(response.ok()) << response->status << " " << response->body;
  EXPECT_EQ(response.code(), fleet::ErrorCode::kRefused) << response.to_string();
  EXPECT_EQ(count(ItemKind::kRecord), 1);
  EXPECT_TRUE(logs(server, "TLS handshake")) << server.log();
}

TEST_F(GateLink, ACertificateFromAnotherCaWithTheSameNamesIsRefused) {
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto response = post(server, "impostor", numbered(items(1, 1), 1));
  ASSERT_FALSE(response.ok()) << response->status << " " << response->body;
  EXPECT_EQ(response.code(), fleet::ErrorCode::kRefused) << response.to_string();
  EXPECT_EQ(count(ItemKind::kRecord), 0);
  auto genuine = post(server, kAircraft, numbered(items(1, 1), 1));
  ASSERT_TRUE(genuine.ok()) << genuine.to_string();
  EXPECT_EQ(genuine->status, 200) << genuine->body;
  EXPECT_EQ(count(ItemKind::kRecord), 1);
}

TEST_F(GateLink, TheClientRefusesAServerWhoseCertificateIsNotTheGrounds) {
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto options = client_options(pki_, kAircraft, server.port());
  options.tls.peer_ca_path = pki_.path("aircraft-ca.pem");  // trusts another CA
  auto response = fleet::HttpsClient(options).request("GET", "/v1/sync");
  ASSERT_FALSE(response.ok());
  EXPECT_EQ(response.code(), fleet::ErrorCode::kRefused);
  EXPECT_NE(response.error().message.find("TLS handshake"), std::string::npos)
      << response.error().message;
}

TEST_F(GateLink, AnAircraftCertificateCannotSendAnotherAircraftsBatch) {
  {  // the attack, where the server does not compare the certificate with the batch
    FleetServerProcess open_server(pki_, conninfo(), /*insecure=*/true);
    ASSERT_TRUE(open_server.listening()) << open_server.log();
    auto response = post(open_server, kOtherAircraft, numbered(items(1, 1), 1));
    ASSERT_TRUE(response.ok()) << response.to_string();
    EXPECT_EQ(response->status, 200) << response->body;
    EXPECT_EQ(confirmed(kAircraft), 1);  // C-FTJP wrote into C-GSEA's history
  }
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto response = post(server, kOtherAircraft, numbered(items(10, 1), 2));
  ASSERT_TRUE(response.ok()) << response.to_string();
  EXPECT_EQ(response->status, 403) << response->body;
  EXPECT_EQ(nlohmann::json::parse(response->body).at("message"),
            "the certificate of C-FTJP sent a batch for C-GSEA");
  EXPECT_EQ(confirmed(kAircraft), 1);
  EXPECT_EQ(count(ItemKind::kRecord), 1);
  EXPECT_TRUE(logs(server, "refused 127.0.0.1:")) << server.log();
  EXPECT_TRUE(logs(server, "the certificate of C-FTJP sent a batch for C-GSEA")) << server.log();
  // and its own batch is taken
  auto own = post(server, kOtherAircraft, numbered(items(20, 1, kOtherAircraft), 1));
  ASSERT_TRUE(own.ok()) << own.to_string();
  EXPECT_EQ(own->status, 200) << own->body;
}

TEST_F(GateLink, AMalformedBatchIsRefusedWithTheFieldNamedAndNothingStored) {
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  nlohmann::json doc = nlohmann::json::parse(fleet::batch_to_json(numbered(items(1, 2), 1)));
  doc["records"][1].erase("kind");
  auto response = fleet::HttpsClient(client_options(pki_, kAircraft, server.port()))
                      .request("POST", "/v1/batches", doc.dump());
  ASSERT_TRUE(response.ok()) << response.to_string();
  EXPECT_EQ(response->status, 400);
  EXPECT_EQ(nlohmann::json::parse(response->body).at("message"),
            "batch: records[1]: missing field 'kind'");
  EXPECT_EQ(count(ItemKind::kRecord), 0);
}

// 50 syncs, each with a new batch of items on top of whatever is still pending, each cut once at
// a random byte (seeded): nothing lost, nothing stored twice, every batch confirmed at the end.
TEST_F(GateLink, TheLinkCutAtRandomBytesFiftyTimesLosesAndDuplicatesNothing) {
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  CutProxy proxy(server.port());
  auto uplink = fleet::Uplink::open(kAircraft, uplink_options(proxy.port()));
  ASSERT_TRUE(uplink.ok()) << uplink.to_string();

  // One uncut sync first: how many bytes a sync of one batch takes, to draw cuts within it.
  FLEET_ASSERT_OK(uplink->enqueue(items(1, 5), {}));
  auto first = uplink->sync(0, 10);
  ASSERT_TRUE(first.ok()) << first.to_string();
  const std::int64_t exchange_bytes = proxy.bytes_up() + proxy.bytes_down();
  ASSERT_GT(exchange_bytes, 1000);

  // Rounds until the link was cut 50 times: each adds a batch and draws the cut within 1.25 times
  // the bytes of what is pending, so most syncs are cut somewhere and some get through.
  std::mt19937 random(20261218);
  constexpr int kCuts = 50;
  constexpr int kMaxRounds = 200;
  constexpr int kPerRound = 5;  // items of each kind per round: 30 items, one batch
  int rounds = 0;
  int failed_syncs = 0;
  std::int64_t duplicates = 0;
  while (proxy.cuts() < kCuts && rounds < kMaxRounds) {
    ++rounds;
    FLEET_ASSERT_OK(uplink->enqueue(items(1 + rounds * kPerRound, kPerRound), {}));
    const auto pending = static_cast<std::int64_t>(uplink->planner().pending_batches());
    std::uniform_int_distribution<std::int64_t> at(0, exchange_bytes * pending * 5 / 4);
    proxy.cut_after(at(random));
    auto outcome = uplink->sync(rounds, 20);
    if (outcome.ok()) {
      duplicates += static_cast<std::int64_t>(outcome->counts.duplicates);
    } else {
      ++failed_syncs;
      EXPECT_EQ(outcome.code(), fleet::ErrorCode::kUnreachable) << outcome.to_string();
    }
  }
  proxy.cut_after(CutProxy::kNever);
  auto rest = uplink->sync(kMaxRounds + 1, 1000);
  ASSERT_TRUE(rest.ok()) << rest.to_string();
  duplicates += static_cast<std::int64_t>(rest->counts.duplicates);
  EXPECT_EQ(proxy.cuts(), kCuts);
  // Only a cut fails a sync; a cut after the reply's last byte (in the server's closing alert)
  // fails none.
  EXPECT_LE(failed_syncs, kCuts);
  EXPECT_GT(failed_syncs, kCuts / 2);

  const std::int64_t made = (rounds + 1) * kPerRound;
  EXPECT_EQ(uplink->planner().pending_batches(), 0u);
  EXPECT_EQ(confirmed(), uplink->planner().state().next_seq - 1);
  for (ItemKind kind : {ItemKind::kRecord, ItemKind::kCalibrationSet, ItemKind::kFinding,
                        ItemKind::kAuditRow, ItemKind::kContribution, ItemKind::kInstallation}) {
    EXPECT_EQ(count(kind), made) << fleet::to_string(kind);
  }
  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok()) << conflicts.to_string();
  EXPECT_TRUE(conflicts->empty());
  std::cout << rounds << " rounds, " << proxy.cuts() << " cuts, " << duplicates
            << " items resent after a lost reply\n";
}

TEST_F(GateLink, ABatchStoredButItsReplyLostIsResentAndConfirmedAsDuplicates) {
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  CutProxy proxy(server.port());
  auto uplink = fleet::Uplink::open(kAircraft, uplink_options(proxy.port(), 1000));
  ASSERT_TRUE(uplink.ok()) << uplink.to_string();
  // Two batches of the same size in bytes (ids of as many digits): the first measures what goes
  // up in a whole exchange (the handshake and the request); in the second, what comes down once
  // nearly that much went up is lost (a signature's length varies by a few bytes, and the
  // request's last bytes still pass).
  FLEET_ASSERT_OK(uplink->enqueue(items(101, 4), {}));
  ASSERT_TRUE(uplink->sync(0, 1).ok());
  const std::int64_t request_bytes = proxy.bytes_up() - 16;

  FLEET_ASSERT_OK(uplink->enqueue(items(201, 4), {}));
  proxy.reset_counts();
  proxy.lose_reply_after_up(request_bytes);
  auto lost = uplink->sync(1, 1);
  ASSERT_FALSE(lost.ok()) << "the reply should have been lost";
  EXPECT_EQ(lost.code(), fleet::ErrorCode::kUnreachable) << lost.to_string();
  EXPECT_EQ(uplink->planner().pending_batches(), 1u);
  // The ground stored it all the same (the server finishes its transaction).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (confirmed() < 2 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(confirmed(), 2);
  EXPECT_EQ(count(ItemKind::kRecord), 8);

  auto resent = uplink->sync(2, 1);
  ASSERT_TRUE(resent.ok()) << resent.to_string();
  EXPECT_EQ(resent->counts.inserted, 0u);
  EXPECT_EQ(resent->counts.duplicates, 24u);  // 4 of each of 6 kinds
  EXPECT_EQ(resent->counts.conflicts, 0u);
  EXPECT_EQ(resent->confirmed_seq, 2);
  EXPECT_EQ(uplink->planner().pending_batches(), 0u);
  EXPECT_EQ(count(ItemKind::kRecord), 8);
}

// Two fleet-server processes on one database; four aircraft send each of their batches to both
// at the same moment, from two threads each.
TEST_F(GateLink, TwoServersOnOneDatabaseIngestAtOnceExactlyOnce) {
  FleetServerProcess a(pki_, conninfo());
  FleetServerProcess b(pki_, conninfo());
  ASSERT_TRUE(a.listening()) << a.log();
  ASSERT_TRUE(b.listening()) << b.log();
  const std::vector<std::string> fleet_ids = {"C-GSEA", "C-FTJP", "C-GAAA", "C-GBBB"};
  for (const auto& id : {"C-GAAA", "C-GBBB"}) pki_.add_aircraft(id);
  constexpr int kBatches = 12;
  constexpr int kPerBatch = 10;
  std::atomic<std::int64_t> inserted{0};
  std::atomic<int> failures{0};
  std::vector<std::thread> senders;
  for (std::size_t f = 0; f < fleet_ids.size(); ++f) {
    for (const FleetServerProcess* server : {&a, &b}) {
      senders.emplace_back([&, f, server] {
        const std::string& id = fleet_ids[f];
        fleet::HttpsClient client(client_options(pki_, id, server->port()));
        for (int seq = 1; seq <= kBatches; ++seq) {
          // ids unique per aircraft: records carry the seat's id, so prefix them
          fleet::Batch batch =
              numbered(items(static_cast<int>(f) * 10000 + seq * kPerBatch, kPerBatch, id), seq);
          for (auto& r : batch.records) r.record_id = id + "-" + r.record_id;
          for (auto& s : batch.calibration_sets) s.set_id = id + "-" + s.set_id;
          for (auto& x : batch.findings) x.finding_id = id + "-" + x.finding_id;
          for (auto& i : batch.installations) i.installation_id = id + "-" + i.installation_id;
          auto response = client.request("POST", "/v1/batches", fleet::batch_to_json(batch));
          if (!response.ok() || response->status != 200) {
            ++failures;
            continue;
          }
          inserted +=
              static_cast<std::int64_t>(fleet::reply_from_json(response->body)->counts.inserted);
        }
      });
    }
  }
  for (auto& t : senders) t.join();
  EXPECT_EQ(failures.load(), 0) << a.log() << b.log();
  const std::int64_t per_kind = static_cast<std::int64_t>(fleet_ids.size()) * kBatches * kPerBatch;
  EXPECT_EQ(inserted.load(), per_kind * 6);  // each item new in exactly one of the two replies
  EXPECT_EQ(count(ItemKind::kRecord), per_kind);
  EXPECT_EQ(count(ItemKind::kAuditRow), per_kind);
  for (const auto& id : fleet_ids) EXPECT_EQ(confirmed(id), kBatches) << id;
  auto conflicts = store().conflicts();
  ASSERT_TRUE(conflicts.ok());
  EXPECT_TRUE(conflicts->empty());
}

TEST_F(GateLink, TheNextFlightsProfilesComeDownMergedAndUnknownPassengersListed) {
  fleet::Batch flights{.aircraft_id = kAircraft, .batch_seq = 1};
  flights.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC871-2026-03-01", 3.0, 2.0, 3'600'000));
  flights.contributions.push_back(
      fleet_test::contribution("p-7f3a", "AC872-2026-03-02", 4.0, 3.0, 1'800'000));
  FLEET_ASSERT_OK(store().ingest(flights));
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto uplink = fleet::Uplink::open(kOtherAircraft, [&] {
    auto o = uplink_options(server.port());
    o.ground = client_options(pki_, kOtherAircraft, server.port());  // another aircraft's flight
    return o;
  }());
  ASSERT_TRUE(uplink.ok()) << uplink.to_string();
  auto down = uplink->fetch_profiles({"p-7f3a", "p-new", "odd&id"});
  ASSERT_TRUE(down.ok()) << down.to_string();
  ASSERT_EQ(down->profiles.size(), 1u);
  auto expected = store().profile("p-7f3a");
  ASSERT_TRUE(expected.ok());
  EXPECT_EQ(down->profiles[0], *expected);
  EXPECT_EQ(down->profiles[0].flights, 2u);
  EXPECT_EQ(down->unknown, (std::vector<std::string>{"p-new", "odd&id"}));

  fleet::HttpsClient anonymous(client_options(pki_, "", server.port()));
  auto refused = anonymous.request("GET", fleet::profiles_target({"p-7f3a"}));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.code(), fleet::ErrorCode::kRefused);
}

TEST_F(GateLink, AUnitsSetFromAnotherAircraftComesDownToTheCertificatesAircraft) {
  fleet::Batch a{.aircraft_id = kAircraft, .batch_seq = 1};
  a.installations.push_back({.installation_id = "a-1",
                             .unit_serial = "SU-1042",
                             .seat_id = "12C",
                             .from_ms = fleet_test::kNowMs});
  a.calibration_sets.push_back({.set_id = "12C-1-1-cal",
                                .seat_id = "12C",
                                .mat_name = "thesis",
                                .created_ms = fleet_test::kNowMs,
                                .calibration_json = R"({"gains": [1.0], "unit": "SU-1042"})"});
  FLEET_ASSERT_OK(store().ingest(a));
  fleet::Batch b{.aircraft_id = kOtherAircraft, .batch_seq = 1};
  b.installations.push_back({.installation_id = "b-1",
                             .unit_serial = "SU-1042",
                             .seat_id = "3B",
                             .from_ms = fleet_test::kNowMs + 1000});
  FLEET_ASSERT_OK(store().ingest(b));
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  const auto fetch = [&](const std::string& aircraft) {
    auto o = uplink_options(server.port());
    o.ground = client_options(pki_, aircraft, server.port());
    o.state_path = pki_.path("state-" + aircraft + ".json");
    auto uplink = fleet::Uplink::open(aircraft, o);
    EXPECT_TRUE(uplink.ok()) << uplink.to_string();
    return uplink->fetch_unit_calibrations();
  };
  auto down = fetch(kOtherAircraft);
  ASSERT_TRUE(down.ok()) << down.to_string();
  ASSERT_EQ(down->size(), 1u);
  EXPECT_EQ(down->front().set_id, "12C-1-1-cal");
  EXPECT_EQ(down->front().aircraft_id, kAircraft);
  EXPECT_EQ(down->front().installed_seat_id, "3B");
  auto none = fetch(kAircraft);  // the unit is not there any more
  ASSERT_TRUE(none.ok()) << none.to_string();
  EXPECT_TRUE(none->empty());

  fleet::HttpsClient anonymous(client_options(pki_, "", server.port()));
  auto refused = anonymous.request("GET", "/v1/calibrations");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.code(), fleet::ErrorCode::kRefused);
}

// The certificates as docs/fleet.md tells an airline to make them, with the openssl command.
TEST_F(GateLink, CertificatesMadeWithTheOpensslCommandsOfTheDocsWork) {
  const auto dir = [&](const std::string& name) { return pki_.path(name); };
  const std::string ec = "ec_paramgen_curve:prime256v1";
  const std::vector<std::vector<std::string>> commands = {
      {"req", "-x509", "-newkey", "ec", "-pkeyopt", ec, "-nodes", "-days", "3650", "-subj",
       "/O=airline/CN=aircraft-ca", "-keyout", dir("aircraft-ca.key"), "-out",
       dir("aircraft-ca.pem")},
      {"req", "-newkey", "ec", "-pkeyopt", ec, "-nodes", "-subj", "/O=airline/CN=C-GSEA", "-keyout",
       dir("C-GSEA.key"), "-out", dir("C-GSEA.csr")},
      {"x509", "-req", "-in", dir("C-GSEA.csr"), "-CA", dir("aircraft-ca.pem"), "-CAkey",
       dir("aircraft-ca.key"), "-CAcreateserial", "-days", "730", "-out", dir("C-GSEA.pem")},
      {"req", "-x509", "-newkey", "ec", "-pkeyopt", ec, "-nodes", "-days", "3650", "-subj",
       "/O=airline/CN=ground-ca", "-keyout", dir("ground-ca.key"), "-out", dir("ground-ca.pem")},
      {"req", "-newkey", "ec", "-pkeyopt", ec, "-nodes", "-subj", "/O=airline/CN=fleet.ground",
       "-addext", "subjectAltName=DNS:fleet.ground", "-keyout", dir("ground.key"), "-out",
       dir("ground.csr")},
      {"x509", "-req", "-in", dir("ground.csr"), "-CA", dir("ground-ca.pem"), "-CAkey",
       dir("ground-ca.key"), "-CAcreateserial", "-days", "730", "-copy_extensions", "copy", "-out",
       dir("ground.pem")},
  };
  for (auto argv : commands) {  // over the files the fixture's PKI made
    argv.insert(argv.begin(), "/usr/bin/openssl");
    std::string output;
    ASSERT_EQ(test_support::run_tool(argv, &output), 0) << argv[1] << ": " << output;
  }
  FleetServerProcess server(pki_, conninfo());
  ASSERT_TRUE(server.listening()) << server.log();
  auto response = post(server, kAircraft, numbered(items(1, 1), 1));
  ASSERT_TRUE(response.ok()) << response.to_string();
  EXPECT_EQ(response->status, 200) << response->body;
  // C-FTJP's certificate is still the fixture's, from a CA this server no longer trusts
  auto other = post(server, kOtherAircraft, numbered(items(2, 1, kOtherAircraft), 1));
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.code(), fleet::ErrorCode::kRefused);
}

}  // namespace
