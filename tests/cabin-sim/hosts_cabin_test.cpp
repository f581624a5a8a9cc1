// The cabin across hosts: cabin-sim --hosts netns puts the hub and each seat in a network
// namespace of its own, joined by a bridge, so the cabin's DDS traffic is real UDP through real
// interfaces (label hosts: needs root, as CI runs). Each check of the flight must pass, and
// nothing cabin-sim made in the kernel may be left.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <vector>

#include "cabin_run_support.hpp"

namespace {

using namespace cabin_test;

// Namespaces named for a process that is gone: cabin-sim's, once it has exited, if it left any
// (other tests' cabins may be running at the same time: theirs are not stale).
std::vector<std::string> stale_cabin_namespaces() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/var/run/netns", ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t dash = name.find('-');
    if (name.rfind("cs", 0) != 0 || dash == std::string::npos || dash == 2) continue;
    const std::string digits = name.substr(2, dash - 2);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(digits)), 0) != 0 && errno == ESRCH) {
      out.push_back(name);
    }
  }
  return out;
}

TEST(HostsCabin, TwelveSeatsOnTheirOwnHostsFlyTheNormalFlight) {
  if (::geteuid() != 0) GTEST_SKIP() << "--hosts netns needs root (CAP_NET_ADMIN)";
  const CabinRun r = cabin_sim({"--seats", "12", "--speed", "90", "--hosts", "netns"}, 60,
                               std::chrono::seconds(500));
  EXPECT_EQ(r.exit_code, 0) << explain(r);
  expect_cabin_sound(r);
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  EXPECT_EQ(r.report.value("hosts", ""), "netns");
  EXPECT_EQ(r.report.value("security", ""), "dds-security");
  EXPECT_TRUE(stale_cabin_namespaces().empty()) << "every namespace cabin-sim made is gone";
}

}  // namespace
