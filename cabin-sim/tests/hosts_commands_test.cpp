// The cabin's hosts as network namespaces, the pure part: which commands, names and addresses.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include "cabin_sim/hosts.hpp"

namespace {

using cabin_sim::HostCommands;

TEST(HostCommands, NamesAndAddressesAreTheRunsOwnAndDistinct) {
  std::vector<std::string> hosts = {"hub"};
  for (int i = 0; i < 300; ++i) hosts.push_back("seat-" + std::to_string(i));
  const HostCommands c(hosts, 4242);
  EXPECT_EQ(c.namespace_of("hub"), "cs4242-hub");
  EXPECT_EQ(c.address_of("hub"), "10.77.0.1");
  std::vector<std::string> addresses;
  for (const std::string& h : hosts) addresses.push_back(c.address_of(h));
  std::sort(addresses.begin(), addresses.end());
  EXPECT_EQ(std::unique(addresses.begin(), addresses.end()), addresses.end());
  for (const auto& argv : c.create()) {  // the kernel's limit on a link's name: 15 bytes
    for (std::size_t i = 0; i + 2 < argv.size(); ++i) {
      if (argv[i] == "link" && argv[i + 1] == "add") {
        EXPECT_LE(argv[i + 2].size(), 15U);
      }
    }
  }
  EXPECT_THROW(HostCommands({"hub", "hub"}, 1), std::invalid_argument);
  EXPECT_THROW(HostCommands({"Hub A"}, 1), std::invalid_argument);
  EXPECT_THROW((void)c.address_of("galley"), std::invalid_argument);
}

TEST(HostCommands, LossIsARandomDropBothWaysAndZeroRemovesIt) {
  const HostCommands c({"hub"}, 7);
  const std::string rules = c.loss_ruleset(0.05);
  EXPECT_NE(rules.find("numgen random mod 1000 < 50 drop"), std::string::npos) << rules;
  EXPECT_NE(rules.find("hook input"), std::string::npos);
  EXPECT_NE(rules.find("hook output"), std::string::npos);
  EXPECT_EQ(c.loss_ruleset(0.0).find("drop"), std::string::npos);
}

TEST(HostCommands, OnlyNamespacesOfRunsThatAreGoneAreStale) {
  const std::string mine = "cs" + std::to_string(::getpid()) + "-hub";
  EXPECT_EQ(cabin_sim::stale_namespaces({mine, "cs999999999-hub", "other-ns", "csx-hub"}),
            std::vector<std::string>{"cs999999999-hub"});
}

}  // namespace
