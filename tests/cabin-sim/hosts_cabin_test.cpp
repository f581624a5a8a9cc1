// The cabin across hosts: cabin-sim --hosts netns puts the hub and each seat in a network
// namespace of its own, joined by a bridge, so the cabin's DDS traffic is real UDP through real
// interfaces (label hosts: needs root, as CI runs). Each check of the flight must pass, and
// nothing cabin-sim made in the kernel may be left. Then the faults on the wire, each its own
// scenario on six seats: loss on every link, a seat cut off, the hub cut off, the backup
// discovery server's node lost.
#include <gtest/gtest.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "cabin_run_support.hpp"
#include "cabin_sim/hosts.hpp"

namespace {

using namespace cabin_test;

TEST(HostsCabin, TwelveSeatsOnTheirOwnHostsFlyTheNormalFlight) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  const CabinRun r = cabin_test::cabin_sim({"--seats", "12", "--speed", "90", "--hosts", "netns"},
                                           60, std::chrono::seconds(500));
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report.value("hosts", ""), "netns");
  EXPECT_EQ(r.report.value("security", ""), "dds-security");
  // cabin-sim has exited: a namespace of its pid would be stale (other tests' cabins are not).
  EXPECT_TRUE(cabin_sim::stale_namespaces(cabin_sim::list_namespaces()).empty())
      << "every namespace cabin-sim made is gone";
}

// A fault scenario on six seats across hosts, at the scenarios' own speed (their cuts are wall
// time): about 90 s of flight.
CabinRun fault_scenario(const char* name, std::vector<std::string> extra, int domain_offset) {
  std::vector<std::string> args = {"--seats", "6",          "--hosts",
                                   "netns",   "--scenario", scenario(name)};
  args.insert(args.end(), extra.begin(), extra.end());
  return cabin_test::cabin_sim(args, domain_offset, std::chrono::seconds(400));
}

void expect_nothing_left(const CabinRun& r) {
  EXPECT_TRUE(cabin_sim::stale_namespaces(cabin_sim::list_namespaces()).empty()) << explain(r);
}

TEST(HostsCabin, LossOnEveryLinkStillGetsEveryLockoutAcknowledgedAndLosesNoRecord) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  // At 20 % per link a lost sample waits for a heartbeat or two to be repaired: 3 s, not 1 s.
  const CabinRun r = fault_scenario("network-loss", {"--ack-bound-ms", "3000"}, 61);
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report["network"]["losses"].size(), 3U) << explain(r);
  // Both rounds of toggles under loss, every one acknowledged by every seat.
  EXPECT_EQ(r.report["benchmark"].value("toggles", 0), 40) << explain(r);
  EXPECT_EQ(r.report["benchmark"].value("not_acknowledged", -1), 0) << explain(r);
  // The over-voltage latched under 20 % loss reached the hub, once.
  EXPECT_EQ(r.report["database"]["records"].value("fault", 0), 1) << explain(r);
  expect_nothing_left(r);
}

TEST(HostsCabin, ASeatCutOffHoldsItselfLockedAndRejoinsWithItsRecordOnItsOwn) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  const CabinRun r = fault_scenario("seat-cut", {}, 62);
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  expect_check(r, "cut_off_seats_held_locked");
  expect_check(r, "cut_off_seats_rejoined");
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report["network"]["cuts"][0].value("seats_cut_off", 0), 1) << explain(r);
  // The lockout set while it was cut off waited for the five others only; the one after its
  // return for all six.
  const json& lockouts = r.report["lockouts"];
  ASSERT_GE(lockouts.size(), 2U) << explain(r);
  EXPECT_EQ(lockouts[lockouts.size() - 2].value("seats", 0), 6) << explain(r);
  EXPECT_EQ(r.report["database"]["records"].value("fault", 0), 1) << explain(r);
  expect_nothing_left(r);
}

TEST(HostsCabin, TheHubCutOffLeavesEverySeatLockedAndEverySeatRejoins) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  const CabinRun r = fault_scenario("hub-cut", {}, 63);
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  expect_check(r, "cut_off_seats_held_locked");
  expect_check(r, "cut_off_seats_rejoined");
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report["network"]["cuts"][0].value("seats_cut_off", 0), 6) << explain(r);
  EXPECT_EQ(r.report["database"]["records"].value("fault", 0), 1) << explain(r);
  expect_nothing_left(r);
}

TEST(HostsCabin, TheBackupDiscoveryServerLostLeavesTheHubServingDiscovery) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  // Fast DDS 2.9 secures no discovery server (docs/cabin-network.md "Discovery"): insecure.
  const CabinRun r = fault_scenario(
      "backup-lost", {"--insecure", "--discovery", "server", "--discovery-backup"}, 64);
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report["network"]["nodes_lost"].size(), 1U) << explain(r);
  // The agent started after the loss found the hub: the last lockout waited for all six seats.
  const json& lockouts = r.report["lockouts"];
  ASSERT_GE(lockouts.size(), 1U) << explain(r);
  EXPECT_EQ(lockouts.back().value("seats", 0), 6) << explain(r);
  EXPECT_EQ(r.report["per_seat"][3].value("agent_starts", 0), 2) << explain(r);
  expect_nothing_left(r);
}

}  // namespace
