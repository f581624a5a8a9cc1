// The cabin's hosts as real network namespaces carrying real UDP through veth links and a
// bridge, with nftables loss and a cut link (label hosts: needs root, as CI runs). Every
// namespace a test makes is gone when it ends.
#include "cabin_sim/hosts.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace {

using cabin_sim::NetnsCabin;

// ---- real namespaces ---------------------------------------------------------------------

bool is_root() { return ::geteuid() == 0; }

// In a child process inside host's namespace: sends `count` datagrams to `to`:port, or receives
// for `listen_ms` and exits with how many arrived (capped at 250).
int in_namespace(const NetnsCabin& hosts, const std::string& host, auto body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string path = "/var/run/netns/" + hosts.commands().namespace_of(host);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::setns(fd, CLONE_NEWNET) != 0) ::_exit(255);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

constexpr int kPort = 47999;

int receive_for(int listen_ms) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(kPort);
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return 254;
  timeval tv{0, 50'000};
  ::setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  int got = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(listen_ms);
  char buf[64];
  while (std::chrono::steady_clock::now() < until && got < 250) {
    if (::recv(s, buf, sizeof buf, 0) > 0) ++got;
  }
  return got;
}

int send_to(const std::string& to, int count) {
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(kPort);
  ::inet_pton(AF_INET, to.c_str(), &addr.sin_addr);
  int sent = 0;
  for (int i = 0; i < count; ++i) {
    if (::sendto(s, "x", 1, 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 1) ++sent;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return sent > 0 ? 0 : 1;
}

// Datagrams from `from` that reach `to` out of `count` (sender and receiver in their hosts).
int delivered(const NetnsCabin& hosts, const std::string& from, const std::string& to, int count) {
  int got = -1;
  std::thread receiver([&] { got = in_namespace(hosts, to, [] { return receive_for(1500); }); });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // bound before the first send
  const std::string address = hosts.address_of(to);
  EXPECT_EQ(in_namespace(hosts, from, [&] { return send_to(address, count); }), 0);
  receiver.join();
  return got;
}

std::vector<std::string> ours(const std::string& prefix) {
  std::vector<std::string> out;
  for (const std::string& n : cabin_sim::list_namespaces()) {
    if (n.rfind(prefix, 0) == 0) out.push_back(n);
  }
  return out;
}

TEST(NetnsCabin, HostsTalkUdpThroughTheSwitchAndLoseWhatTheyAreTold) {
  if (!is_root()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN)";
  auto made = NetnsCabin::create({"hub", "seat-1a", "seat-1b"});
  ASSERT_TRUE(std::holds_alternative<NetnsCabin>(made)) << std::get<std::string>(made);
  NetnsCabin& hosts = std::get<NetnsCabin>(made);
  const std::string prefix = hosts.commands().prefix();
  EXPECT_EQ(ours(prefix).size(), 4U) << "three hosts and the switch";

  EXPECT_EQ(delivered(hosts, "seat-1a", "hub", 100), 100) << "a clean link loses nothing";
  EXPECT_EQ(delivered(hosts, "seat-1b", "seat-1a", 50), 50);

  ASSERT_EQ(hosts.set_loss("hub", 0.5), "");
  const int half = delivered(hosts, "seat-1a", "hub", 200);
  EXPECT_GT(half, 60) << "50 % loss on the hub's link";  // binomial(200, 0.5): sd 7
  EXPECT_LT(half, 140);
  ASSERT_EQ(hosts.set_loss("hub", 0.0), "");
  EXPECT_EQ(delivered(hosts, "seat-1a", "hub", 50), 50) << "the loss is gone";

  ASSERT_EQ(hosts.set_link("seat-1a", false), "");
  EXPECT_EQ(delivered(hosts, "seat-1a", "hub", 20), 0) << "a cut link carries nothing";
  ASSERT_EQ(hosts.set_link("seat-1a", true), "");
  // What the sender's kernel held while the link was down (waiting for ARP) may come too.
  EXPECT_GE(delivered(hosts, "seat-1a", "hub", 20), 20) << "and again once reconnected";

  EXPECT_TRUE(hosts.remove().empty());
  EXPECT_TRUE(ours(prefix).empty()) << "every namespace removed";
}

std::vector<std::string> own_links() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/sys/class/net")) {
    out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(NetnsCabin, TheMachinesOwnLinksAreUntouchedAndAllGoesAtScopeEnd) {
  if (!is_root()) GTEST_SKIP() << "needs root (CAP_NET_ADMIN)";
  const auto links_before = own_links();
  std::string prefix;
  {
    auto made = NetnsCabin::create({"hub", "seat-2c"});
    ASSERT_TRUE(std::holds_alternative<NetnsCabin>(made)) << std::get<std::string>(made);
    prefix = std::get<NetnsCabin>(made).commands().prefix();
    EXPECT_EQ(ours(prefix).size(), 3U);
    EXPECT_EQ(own_links(), links_before) << "no link in the machine's own namespace";
  }
  EXPECT_TRUE(ours(prefix).empty()) << "removed when it goes out of scope";
}

}  // namespace
