// The cabin across hosts: cabin-sim --hosts netns puts the hub and each seat in a network
// namespace of its own, joined by a bridge, so the cabin's DDS traffic is real UDP through real
// interfaces (label hosts: needs root, as CI runs). Each check of the flight must pass, and
// nothing cabin-sim made in the kernel may be left.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cabin_run_support.hpp"

namespace {

using namespace cabin_test;

std::vector<std::string> cabin_namespaces() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/var/run/netns", ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("cs", 0) == 0) out.push_back(name);
  }
  return out;
}

TEST(HostsCabin, TwelveSeatsOnTheirOwnHostsFlyTheNormalFlight) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  const std::vector<std::string> before = cabin_namespaces();
  const CabinRun r = cabin_sim({"--seats", "12", "--speed", "90", "--hosts", "netns"}, 60,
                               std::chrono::seconds(500));
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report.value("hosts", ""), "netns");
  EXPECT_EQ(r.report.value("security", ""), "dds-security");
  EXPECT_EQ(cabin_namespaces(), before) << "every namespace cabin-sim made is gone";
}

}  // namespace
