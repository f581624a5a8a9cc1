// Simple discovery by unicast toward the hub (proto::DiscoveryMode::kHubPeers) with DDS Security
// on, in one process on loopback: a secured seat discovers, authenticates and matches the hub and
// never discovers another secured seat; with plain simple discovery it does (so the first test can
// fail); a hub that is stopped and started again is found again. The PKI is cabin-pki's
// (pki::init_pki) in a directory of the test's own, removed at the end; the hub listens on
// proto::default_discovery_port of the test's own domain (test_domain.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "discovered.hpp"
#include "pki/pki_dir.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

// Secured participants in one process on a shared 2-core machine: each handshake is a few
// RSA/ECDSA operations, so matching is given more time than the insecure tests give it.
constexpr milliseconds kMatchLimit{20'000};
// How long a seat is watched for another seat once both matched the hub: simple discovery
// announces every 100 ms at start and every 3 s after (Fast DDS's defaults), and the secured
// seats of the simple-discovery test find each other within it.
constexpr milliseconds kOtherSeatLimit{5'000};

using proto_test::knows;
using proto_test::names_of;
using proto_test::wait_until;

// The hub's node of the cabin on loopback, at the domain's first discovery port.
proto::Discovery hub_peers(int domain, int server_id) {
  return {.mode = proto::DiscoveryMode::kHubPeers,
          .servers = {{"127.0.0.1", proto::default_discovery_port(domain, 0)}},
          .server_id = server_id};
}

struct Seat {
  Seat(const proto::ParticipantOptions& options)
      : participant(options),
        status(participant),
        state(participant, [](const cabin::CabinState&, const proto::SampleMeta&) {}) {}
  proto::Participant participant;
  proto::Publisher<cabin::SeatStatus> status;
  proto::Subscriber<cabin::CabinState> state;
};

struct Hub {
  explicit Hub(const proto::ParticipantOptions& options)
      : participant(options),
        state(participant),
        statuses(participant, [](const cabin::SeatStatus&, const proto::SampleMeta&) {}) {}
  proto::Participant participant;
  proto::Publisher<cabin::CabinState> state;
  proto::Subscriber<cabin::SeatStatus> statuses;
};

class DdsHubPeers : public ::testing::Test {
 protected:
  void SetUp() override {
    proto_test::ignore_profiles_from_environment();
    dir_ = test_support::unique_tmp_path("dds-hub-peers-test");
    pki::InitOptions o;
    o.seats = {"1A", "1B"};
    o.crew = 0;
    o.tech = 0;
    pki::init_pki(dir_, o, std::chrono::system_clock::now());
  }
  void TearDown() override { fs::remove_all(dir_); }

  proto::ParticipantOptions hub_options(int domain, proto::Discovery discovery) const {
    return {.domain_id = domain,
            .network = proto::Network::kLoopback,
            .name = "cabin-hub",
            .profiles_file = CABIN_DDS_PROFILES,
            .role = proto::Role::kHub,
            .seat_id = {},
            .security_dir = (dir_ / "cabin-hub").string(),
            .discovery = std::move(discovery)};
  }
  proto::ParticipantOptions seat_options(int domain, const std::string& seat,
                                         proto::Discovery discovery) const {
    return {.domain_id = domain,
            .network = proto::Network::kLoopback,
            .name = "seat-" + seat,
            .profiles_file = CABIN_DDS_PROFILES,
            .role = proto::Role::kSeat,
            .seat_id = seat,
            .security_dir = (dir_ / ("seat-" + seat)).string(),
            .discovery = std::move(discovery)};
  }

  fs::path dir_;
};

TEST_F(DdsHubPeers, ASecuredSeatFindsTheHubAndNoOtherSeat) {
  const int domain = proto_test::test_domain(18);
  Hub hub(hub_options(domain, hub_peers(domain, 0)));
  ASSERT_TRUE(hub.participant.secured());
  EXPECT_EQ(hub.participant.discovery_mode(), proto::DiscoveryMode::kHubPeers);
  Seat a(seat_options(domain, "1A", hub_peers(domain, proto::kNotListed)));
  Seat b(seat_options(domain, "1B", hub_peers(domain, proto::kNotListed)));

  // Authenticated and matched both ways with the hub.
  ASSERT_TRUE(wait_until(
      [&] {
        return hub.state.matched() == 2 && hub.statuses.matched() == 2 && a.state.matched() == 1 &&
               b.state.matched() == 1 && a.status.matched() == 1 && b.status.matched() == 1;
      },
      kMatchLimit))
      << "hub state writer matched " << hub.state.matched() << ", status reader "
      << hub.statuses.matched() << "; seat 1A knows " << names_of(a.participant);
  EXPECT_TRUE(knows(hub.participant, "seat-1A") && knows(hub.participant, "seat-1B"))
      << names_of(hub.participant);

  // The cabin state reaches a seat.
  const std::uint64_t before = a.state.received();
  ASSERT_TRUE(hub.state.write(proto::make_cabin_state(proto::wall_clock_ms())));
  EXPECT_TRUE(wait_until([&] { return a.state.received() > before; }, kMatchLimit));

  // Neither seat ever hears of the other.
  EXPECT_FALSE(wait_until([&] { return knows(a.participant, "seat-1B"); }, kOtherSeatLimit))
      << names_of(a.participant);
  EXPECT_EQ(a.participant.discovered_participants(), std::vector<std::string>{"cabin-hub"});
  EXPECT_EQ(b.participant.discovered_participants(), std::vector<std::string>{"cabin-hub"});
}

TEST_F(DdsHubPeers, WithSimpleDiscoveryASecuredSeatFindsTheOtherSeat) {
  const int domain = proto_test::test_domain(33);
  Hub hub(hub_options(domain, {}));
  Seat a(seat_options(domain, "1A", {}));
  Seat b(seat_options(domain, "1B", {}));
  ASSERT_TRUE(wait_until(
      [&] {
        return hub.statuses.matched() == 2 && a.state.matched() == 1 && b.state.matched() == 1;
      },
      kMatchLimit))
      << "hub status reader matched " << hub.statuses.matched();
  EXPECT_TRUE(wait_until([&] { return knows(a.participant, "seat-1B"); }, kOtherSeatLimit))
      << names_of(a.participant);
  EXPECT_TRUE(wait_until([&] { return knows(b.participant, "seat-1A"); }, kOtherSeatLimit))
      << names_of(b.participant);
}

// The hub stops and starts again (a new participant at the same port): the seat loses its match
// and finds the new hub again (its own periodic announcements reach the hub's port; on loopback
// the new hub's initial announcements reach the seat's port too).
TEST_F(DdsHubPeers, AHubStartedAgainIsFoundAgain) {
  const int domain = proto_test::test_domain(34);
  auto hub = std::make_unique<Hub>(hub_options(domain, hub_peers(domain, 0)));
  Seat a(seat_options(domain, "1A", hub_peers(domain, proto::kNotListed)));
  ASSERT_TRUE(wait_until([&] { return a.state.matched() == 1 && hub->statuses.matched() == 1; },
                         kMatchLimit));

  hub.reset();
  EXPECT_TRUE(wait_until([&] { return a.state.matched() == 0; }, kMatchLimit));

  hub = std::make_unique<Hub>(hub_options(domain, hub_peers(domain, 0)));
  ASSERT_TRUE(wait_until([&] { return a.state.matched() == 1 && hub->statuses.matched() == 1; },
                         kMatchLimit))
      << "seat 1A knows " << names_of(a.participant);
  const std::uint64_t before = a.state.received();
  ASSERT_TRUE(hub->state.write(proto::make_cabin_state(proto::wall_clock_ms())));
  EXPECT_TRUE(wait_until([&] { return a.state.received() > before; }, kMatchLimit));
}

TEST_F(DdsHubPeers, TheListOfHubNodesMustHoldTheListedNodesEntry) {
  const int domain = proto_test::test_domain(34);
  EXPECT_THROW(proto::Participant(hub_options(domain, hub_peers(domain, 2))), std::runtime_error);
  proto::Discovery none{
      .mode = proto::DiscoveryMode::kHubPeers, .servers = {}, .server_id = proto::kNotListed};
  EXPECT_THROW(proto::Participant(seat_options(domain, "1A", none)), std::runtime_error);
  EXPECT_EQ(proto::parse_discovery_mode("hub_peers"), proto::DiscoveryMode::kHubPeers);
}

}  // namespace
