// The cabin across hosts: cabin-sim --hosts netns puts the hub and each seat in a network
// namespace of its own, joined by a bridge, so the cabin's DDS traffic is real UDP through real
// interfaces (label hosts: needs root, as CI runs). Each check of the flight must pass, and
// nothing cabin-sim made in the kernel may be left.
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

}  // namespace
