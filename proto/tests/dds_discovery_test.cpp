// Discovery in one process on loopback: with the hub as a discovery server a seat (a client)
// finds the hub and matches its endpoints but never hears of another seat; with simple
// discovery it does. Servers listen on proto::default_discovery_port of the test's own domain
// (test_domain.hpp), so tests running at the same time do not meet.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "discovered.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

using std::chrono::milliseconds;

constexpr milliseconds kMatchLimit{10'000};
// How long a seat is given to hear of another seat once both match the hub: simple discovery
// announces every 100 ms at start (Fast DDS's initial announcements), a server relays at once.
constexpr milliseconds kOtherSeatLimit{3'000};

using proto_test::knows;
using proto_test::names_of;
using proto_test::wait_until;

proto::Discovery servers(int domain, int count, proto::DiscoveryMode mode, int id = 0) {
  proto::Discovery d{.mode = mode, .servers = {}, .server_id = id};
  for (int i = 0; i < count; ++i) {
    d.servers.push_back({"127.0.0.1", proto::default_discovery_port(domain, i)});
  }
  return d;
}

proto::ParticipantOptions hub_options(int domain, proto::Discovery discovery) {
  return {.domain_id = domain,
          .network = proto::Network::kLoopback,
          .name = "cabin-hub",
          .profiles_file = CABIN_DDS_PROFILES,
          .role = proto::Role::kHub,
          .seat_id = {},
          .security_dir = {},
          .discovery = std::move(discovery)};
}

proto::ParticipantOptions seat_options(int domain, const std::string& seat,
                                       proto::Discovery discovery) {
  return {.domain_id = domain,
          .network = proto::Network::kLoopback,
          .name = "seat-" + seat,
          .profiles_file = CABIN_DDS_PROFILES,
          .role = proto::Role::kSeat,
          .seat_id = seat,
          .security_dir = {},
          .discovery = std::move(discovery)};
}

// A seat's side of the cabin: it reads the cabin state and writes its status.
struct Seat {
  Seat(int domain, const std::string& id, const proto::Discovery& discovery)
      : participant(seat_options(domain, id, discovery)),
        status(participant),
        state(participant, [](const cabin::CabinState&, const proto::SampleMeta&) {}) {}
  proto::Participant participant;
  proto::Publisher<cabin::SeatStatus> status;
  proto::Subscriber<cabin::CabinState> state;
};

struct Hub {
  Hub(int domain, const proto::Discovery& discovery)
      : participant(hub_options(domain, discovery)),
        state(participant),
        statuses(participant, [](const cabin::SeatStatus&, const proto::SampleMeta&) {}) {}
  proto::Participant participant;
  proto::Publisher<cabin::CabinState> state;
  proto::Subscriber<cabin::SeatStatus> statuses;
};

class DdsDiscovery : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
};

TEST_F(DdsDiscovery, ASeatClientOfTheHubServerFindsTheHubAndNoOtherSeat) {
  const int domain = proto_test::test_domain(14);
  Hub hub(domain, servers(domain, 1, proto::DiscoveryMode::kServer));
  EXPECT_EQ(hub.participant.discovery_mode(), proto::DiscoveryMode::kServer);
  Seat a(domain, "1A", servers(domain, 1, proto::DiscoveryMode::kClient));
  Seat b(domain, "1B", servers(domain, 1, proto::DiscoveryMode::kClient));

  // Both seats' endpoints match the hub's, both ways.
  ASSERT_TRUE(wait_until(
      [&] {
        return hub.state.matched() == 2 && hub.statuses.matched() == 2 && a.state.matched() == 1 &&
               b.state.matched() == 1 && a.status.matched() == 1 && b.status.matched() == 1;
      },
      kMatchLimit))
      << "hub state writer matched " << hub.state.matched() << ", status reader "
      << hub.statuses.matched();
  EXPECT_TRUE(knows(a.participant, "cabin-hub")) << names_of(a.participant);
  EXPECT_TRUE(knows(hub.participant, "seat-1A") && knows(hub.participant, "seat-1B"))
      << names_of(hub.participant);

  // The seats never hear of each other: the server tells a client only of the participants
  // whose endpoints match its own.
  EXPECT_FALSE(wait_until([&] { return knows(a.participant, "seat-1B"); }, kOtherSeatLimit))
      << names_of(a.participant);
  EXPECT_EQ(a.participant.discovered_participants(), std::vector<std::string>{"cabin-hub"});
  EXPECT_EQ(b.participant.discovered_participants(), std::vector<std::string>{"cabin-hub"});
}

TEST_F(DdsDiscovery, WithSimpleDiscoveryASeatFindsEveryOtherSeat) {
  const int domain = proto_test::test_domain(15);
  Hub hub(domain, {});
  Seat a(domain, "1A", {});
  Seat b(domain, "1B", {});
  ASSERT_TRUE(wait_until([&] { return hub.statuses.matched() == 2 && a.state.matched() == 1; },
                         kMatchLimit));
  EXPECT_TRUE(wait_until([&] { return knows(a.participant, "seat-1B"); }, kMatchLimit))
      << names_of(a.participant);
  EXPECT_TRUE(wait_until([&] { return knows(b.participant, "seat-1A"); }, kMatchLimit))
      << names_of(b.participant);
}

// Two servers: the hub (id 0) and a plain one (id 1, what cabin-discovery-server runs), each
// seat a client of both. When the plain server goes, matched endpoints keep talking and a seat
// that starts later still finds the hub through the hub's server.
TEST_F(DdsDiscovery, WithTwoServersASeatStillFindsTheHubWhenOneServerIsGone) {
  const int domain = proto_test::test_domain(16);
  Hub hub(domain, servers(domain, 2, proto::DiscoveryMode::kServer, 0));
  proto::ParticipantOptions plain = hub_options(domain, servers(domain, 2, {}, 1));
  plain.discovery.mode = proto::DiscoveryMode::kServer;
  plain.name = "cabin-discovery-server";
  plain.role = proto::Role::kOpen;
  auto second = std::make_unique<proto::Participant>(plain);
  Seat a(domain, "1A", servers(domain, 2, proto::DiscoveryMode::kClient));
  ASSERT_TRUE(wait_until([&] { return a.state.matched() == 1 && hub.statuses.matched() == 1; },
                         kMatchLimit));
  EXPECT_TRUE(
      wait_until([&] { return knows(a.participant, "cabin-discovery-server"); }, kMatchLimit))
      << names_of(a.participant);

  second.reset();
  std::uint64_t before = a.state.received();
  cabin::CabinState state = proto::make_cabin_state(proto::wall_clock_ms());
  ASSERT_TRUE(hub.state.write(state));
  EXPECT_TRUE(wait_until([&] { return a.state.received() > before; }, kMatchLimit));

  Seat b(domain, "1B", servers(domain, 2, proto::DiscoveryMode::kClient));
  EXPECT_TRUE(wait_until([&] { return b.state.matched() == 1; }, kMatchLimit));
  EXPECT_FALSE(knows(b.participant, "seat-1A")) << names_of(b.participant);
}

// Fast DDS 2.9's discovery server authenticates nobody: a secured cabin on it discovers
// nothing, so the adapter refuses the combination before it touches the security files.
TEST_F(DdsDiscovery, AServerModeWithDdsSecurityIsRefusedOnFastDds29) {
  const int domain = proto_test::test_domain(17);
  proto::ParticipantOptions o = seat_options(domain, "1A", servers(domain, 1, {}));
  o.discovery.mode = proto::DiscoveryMode::kClient;
  o.security_dir = "/nonexistent/seat-1A";
  try {
    proto::Participant p(o);
    FAIL() << "a secured client was created";
  } catch (const proto::SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("Fast DDS 2.10"), std::string::npos) << e.what();
  }
}

TEST_F(DdsDiscovery, AServerNeedsItsOwnEntryInTheList) {
  const int domain = proto_test::test_domain(17);
  EXPECT_THROW(
      proto::Participant(hub_options(domain, servers(domain, 1, proto::DiscoveryMode::kServer, 3))),
      std::runtime_error);
  proto::Discovery none{.mode = proto::DiscoveryMode::kClient, .servers = {}, .server_id = 0};
  EXPECT_THROW(proto::Participant(seat_options(domain, "1A", none)), std::runtime_error);
}

TEST(DiscoveryServers, ParseTheCabinsList) {
  std::string why;
  const auto list = proto::parse_discovery_servers("10.0.0.1:7611,10.0.0.2:7613", &why);
  ASSERT_TRUE(list) << why;
  ASSERT_EQ(list->size(), 2U);
  EXPECT_EQ((*list)[1], (proto::DiscoveryServer{"10.0.0.2", 7613}));
  EXPECT_EQ(proto::format_discovery_servers(*list), "10.0.0.1:7611,10.0.0.2:7613");
  EXPECT_TRUE(proto::parse_discovery_servers("", &why)->empty());
  EXPECT_FALSE(proto::parse_discovery_servers("10.0.0.1", &why));
  EXPECT_FALSE(proto::parse_discovery_servers("10.0.0.1:0", &why));
  EXPECT_FALSE(proto::parse_discovery_servers("hub.local:7611", &why));
  EXPECT_NE(why.find("IPv4"), std::string::npos) << why;
  EXPECT_FALSE(proto::parse_discovery_servers("10.0.0.1:70000", &why));
  EXPECT_EQ(proto::parse_discovery_mode("server"), proto::DiscoveryMode::kServer);
  EXPECT_FALSE(proto::parse_discovery_mode("multicast"));
}

TEST(DiscoveryServers, ASeatIsNeverOneOfTheHubsNodes) {
  std::string why;
  const auto hub_peers =
      proto::seat_discovery(proto::DiscoveryMode::kHubPeers, "10.0.0.1:7600", &why);
  ASSERT_TRUE(hub_peers) << why;
  EXPECT_EQ(hub_peers->server_id, proto::kNotListed);
  EXPECT_EQ(hub_peers->servers, (std::vector<proto::DiscoveryServer>{{"10.0.0.1", 7600}}));
  const auto client = proto::seat_discovery(proto::DiscoveryMode::kClient, "10.0.0.1:7600", &why);
  ASSERT_TRUE(client) << why;
  EXPECT_EQ(client->mode, proto::DiscoveryMode::kClient);
  EXPECT_TRUE(proto::seat_discovery(proto::DiscoveryMode::kSimple, "", &why)->servers.empty());
  EXPECT_FALSE(proto::seat_discovery(proto::DiscoveryMode::kHubPeers, "", &why));
  EXPECT_EQ(why, "needed with hub_peers");
  EXPECT_FALSE(proto::seat_discovery(proto::DiscoveryMode::kClient, "hub:7600", &why));
  EXPECT_FALSE(proto::seat_discovery(proto::DiscoveryMode::kServer, "10.0.0.1:7600", &why));
}

TEST(DiscoveryServers, ADisplayIsListedAtItsOwnEntry) {
  std::string why;
  const auto panel = proto::listed_node_discovery("10.0.0.1:7600,10.0.0.1:7602", 1, &why);
  ASSERT_TRUE(panel) << why;
  EXPECT_EQ(panel->mode, proto::DiscoveryMode::kHubPeers);
  EXPECT_EQ(panel->server_id, 1);
  EXPECT_EQ(panel->servers.size(), 2u);
  EXPECT_FALSE(proto::listed_node_discovery("10.0.0.1:7600", 1, &why));
  EXPECT_EQ(why, "entry 1 is not one of the 1 listed nodes");
  EXPECT_FALSE(proto::listed_node_discovery("10.0.0.1:7600", -1, &why));
  EXPECT_FALSE(proto::listed_node_discovery("", 0, &why));
  EXPECT_EQ(why, "needed with hub_peers");
  EXPECT_FALSE(proto::listed_node_discovery("hub:7600", 0, &why));
}

TEST(DiscoveryServers, ThePortOfAServerIsAboveEveryParticipantsPortsOfItsDomain) {
  // Domain 3: participants' unicast ports are 7400 + 750 + 10 + 2p (and +1), p = 0..94.
  EXPECT_EQ(proto::default_discovery_port(3, 0), 7400 + 750 + 200);
  EXPECT_EQ(proto::default_discovery_port(3, 1), 7400 + 750 + 202);
  EXPECT_LT(proto::default_discovery_port(3, proto::kMaxDiscoveryServers - 1), 7400 + 1000);
}

}  // namespace
