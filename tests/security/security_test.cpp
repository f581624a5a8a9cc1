// Attacks on a real cabin (cabin-hub, seat-agents on seat-board-sim, cabin-ctl) by a real
// attacker process (cabin-intruder: the Fast DDS API and the project's generated types). Each
// attack runs twice: against an --insecure cabin, where it must succeed (so the test can fail),
// and against the secured cabin, where DDS Security and the code's own checks must stop it.
// Domain offsets 40..49 (test_domain.hpp).
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_packet.h>
#include <net/ethernet.h>
#include <net/if.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "test_support/agent_socket.hpp"
#include "test_support/child_process.hpp"
#include "test_support/live_cabin.hpp"

namespace {

using namespace std::chrono_literals;
using agent_test::ask;
using agent_test::status_of;
using nlohmann::json;
using test_support::poll_until;
using test_support::read_file;
using test_support::run_to_end;
using test_support::RunResult;
using test_support::Seat;

// Whether the cabin under attack runs with DDS Security.
class Attack : public test_support::LiveCabin, public ::testing::WithParamInterface<bool> {
 protected:
  void SetUp() override {
    LiveCabin::SetUp();
    if (!GetParam()) use_insecure();
  }

  // Starts the hub and seat 1A, and waits until the hub hears it in auto.
  Seat& start_cabin(int domain_offset) {
    use_domain(domain_offset);
    start_hub();
    Seat& seat = add_seat("1A");
    json s;
    EXPECT_TRUE(poll_until(
        [&] {
          s = hub_status();
          const json* one = seat_in(s, "1A");
          return one != nullptr && one->value("heard", false) && one->value("mode", "") == "auto";
        },
        test_support::kDiscoveryLimit))
        << s.dump(2) << hub_->output() << agent_logs();
    return seat;
  }

  // The crew's lockout, applied and acknowledged by the seat.
  void lock(const Seat& seat) {
    const Run on = ctl({"lockout", "on", "--reason", "crew"});
    ASSERT_EQ(on.code, 0) << on.output;
    ASSERT_TRUE(poll_until(
        [&] {
          const json a = status_of(seat.socket);
          return a.contains("lockout") && a["lockout"]["active"] == true;
        },
        10s))
        << agent_logs();
  }

  // cabin-intruder with these arguments (its identity: `node`'s files, or none), to its end.
  // Meanwhile `watch` runs every 50 ms; `seen` tells whether it ever returned true: the hub's
  // own state, republished every second, would hide an attack that worked only for a moment.
  struct Attempt {
    int code = -1;
    std::string output;
    bool seen = false;
  };
  template <typename Watch>
  Attempt intrude_watching(std::vector<std::string> args, const std::string& node, Watch watch) {
    std::vector<std::string> argv{CABIN_INTRUDER, "--domain", std::to_string(domain_), "--wait-ms",
                                  "8000"};
    if (!node.empty()) {
      argv.push_back("--security");
      argv.push_back(node_dir(node));
    }
    argv.insert(argv.end(), args.begin(), args.end());
    test_support::ChildProcess intruder(std::move(argv));
    Attempt a;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (intruder.running() && std::chrono::steady_clock::now() < deadline) {
      a.seen = a.seen || watch();
      std::this_thread::sleep_for(50ms);
    }
    a.seen = a.seen || watch();
    const int status = intruder.stop();
    a.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    a.output = intruder.output();
    return a;
  }
  RunResult intrude(std::vector<std::string> args, const std::string& node = {}) {
    const Attempt a = intrude_watching(std::move(args), node, [] { return false; });
    return {a.code, a.output};
  }
  // Whether the seat is out of its lockout now.
  static bool unlocked(const Seat& seat) {
    const json a = status_of(seat.socket);
    return a.contains("lockout") && a["lockout"]["active"] == false;
  }
  static bool in_mode(const Seat& seat, const std::string& mode) {
    const json a = status_of(seat.socket);
    return a.contains("control") && a["control"]["mode"] == mode;
  }
  static json outcome(const RunResult& r) {
    const auto at = r.output.rfind("{\"created\"");
    if (at == std::string::npos) return json();
    return json::parse(r.output.substr(at), nullptr, false);
  }
  bool insecure() const { return !GetParam(); }
};

std::string cabin_name(const ::testing::TestParamInfo<bool>& info) {
  return info.param ? "Secured" : "Insecure";
}

// A node with no certificate publishes "cruise, lockout off" as if it were the hub.
using ForgedCabinState = Attack;
TEST_P(ForgedCabinState, LiftsTheLockoutOnlyInAnInsecureCabin) {
  Seat& seat = start_cabin(40);
  ASSERT_NO_FATAL_FAILURE(lock(seat));
  const Attempt r = intrude_watching(
      {"--repeat", "20", "--period-ms", "100", "state", "--lockout", "off", "--seq", "1000"}, "",
      [&] { return unlocked(seat); });
  if (insecure()) {
    EXPECT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(r.seen) << "the forged state lifted the seat's lockout";
    return;
  }
  EXPECT_EQ(r.code, 3) << "no one matched a node without a certificate: " << r.output;
  EXPECT_EQ(outcome({r.code, r.output})["statuses_heard"], 0) << r.output;
  EXPECT_FALSE(r.seen) << agent_logs();
}
INSTANTIATE_TEST_SUITE_P(Cabin, ForgedCabinState, ::testing::Bool(), cabin_name);

// A seat's own certificate cannot speak as the hub: no cabin_state writer is allowed it.
using SeatAsHub = Attack;
TEST_P(SeatAsHub, CannotPublishTheCabinStateWithASeatsIdentity) {
  Seat& seat = start_cabin(41);
  ASSERT_NO_FATAL_FAILURE(lock(seat));
  const std::string identity = insecure() ? "" : "seat-1B";
  const Attempt r = intrude_watching(
      {"--repeat", "20", "--period-ms", "100", "state", "--lockout", "off", "--seq", "1000"},
      identity, [&] { return unlocked(seat); });
  if (insecure()) {
    EXPECT_TRUE(r.seen) << r.output;
    return;
  }
  EXPECT_EQ(r.code, 4) << "the permissions refuse seat-1B a cabin_state writer: " << r.output;
  EXPECT_FALSE(r.seen) << agent_logs();
}
INSTANTIATE_TEST_SUITE_P(Cabin, SeatAsHub, ::testing::Bool(), cabin_name);

// A forged manual command with the compressor at full set-point.
using ForgedCommand = Attack;
TEST_P(ForgedCommand, TakesTheSeatToManualOnlyInAnInsecureCabin) {
  Seat& seat = start_cabin(42);
  const std::string identity = insecure() ? "" : "seat-1B";
  const Attempt r = intrude_watching({"command", "--seat", "1A", "--kind", "manual"}, identity,
                                     [&] { return in_mode(seat, "manual"); });
  if (insecure()) {
    EXPECT_TRUE(r.seen || poll_until([&] { return in_mode(seat, "manual"); }, 3s))
        << r.output << agent_logs();
    return;
  }
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_FALSE(r.seen) << agent_logs();
  EXPECT_TRUE(in_mode(seat, "auto")) << status_of(seat.socket)["control"].dump();
}
INSTANTIATE_TEST_SUITE_P(Cabin, ForgedCommand, ::testing::Bool(), cabin_name);

// Three seats that do not exist report 50 kPa: in an insecure cabin they become seats of the
// cabin. Secured, a seat identity cannot write in another seat's partition, and a sample naming
// another seat in its own partition is refused by the hub.
using SeatImpersonation = Attack;
TEST_P(SeatImpersonation, AnotherSeatsSamplesAreRefused) {
  start_cabin(43);
  if (insecure()) {
    const RunResult r =
        intrude({"--repeat", "5", "status", "--seat", "1B", "--pressure-kpa", "50"});
    EXPECT_EQ(r.code, 0) << r.output;
    ASSERT_TRUE(poll_until([&] { return seat_in(hub_status(), "1B") != nullptr; }, 10s))
        << "the forged seat joined: " << hub_status().dump(2);
    return;
  }
  const RunResult other_partition = intrude(
      {"--partition", "seat-1B", "status", "--seat", "1B", "--pressure-kpa", "50"}, "seat-1A");
  EXPECT_EQ(other_partition.code, 4) << other_partition.output;
  const RunResult own_partition = intrude(
      {"--partition", "seat-1A", "--repeat", "5", "status", "--seat", "1B", "--pressure-kpa", "50"},
      "seat-1A");
  EXPECT_EQ(own_partition.code, 0) << own_partition.output;
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(seat_in(hub_status(), "1B"), nullptr) << hub_status().dump(2);
  EXPECT_NE(hub_->output().find("a sample of seat 1B from seat 1A's writer"), std::string::npos)
      << hub_->output();
}
INSTANTIATE_TEST_SUITE_P(Cabin, SeatImpersonation, ::testing::Bool(), cabin_name);

// A seat id outside the cabin's layout, with a certificate of this cabin (a spare issued for a
// seat that is not fitted): without a seat map the hub registers it; with one, never.
using UnknownSeat = Attack;
TEST_P(UnknownSeat, IsRegisteredOnlyWithoutASeatMap) {
  if (!insecure()) use_seat_map({"1A"});
  start_cabin(48);
  const std::string identity = insecure() ? "" : "seat-9K";
  const RunResult r = intrude({"--repeat", "5", "status", "--seat", "9K"}, identity);
  EXPECT_EQ(r.code, 0) << r.output;
  std::this_thread::sleep_for(1s);
  const json status = hub_status();
  if (insecure()) {
    EXPECT_NE(seat_in(status, "9K"), nullptr) << status.dump(2);
    return;
  }
  EXPECT_EQ(seat_in(status, "9K"), nullptr) << status.dump(2);
  EXPECT_GE(status["counters"].value("unknown_seat", 0), 1) << status.dump(2);
  EXPECT_NE(hub_->output().find("unknown_seat"), std::string::npos) << hub_->output();
}
INSTANTIATE_TEST_SUITE_P(Cabin, UnknownSeat, ::testing::Bool(), cabin_name);

// A record waits in the seat's outbox while the hub is down; a forged "stored" acknowledgement
// would make the seat drop it for good.
using ForgedAck = Attack;
TEST_P(ForgedAck, EmptiesTheOutboxOnlyInAnInsecureCabin) {
  use_domain(44);
  start_hub();
  Seat& seat = add_seat("1A", {"--empty"}, nullptr, {{"cabin", {{"hub_silence_ms", 60000}}}});
  ASSERT_TRUE(poll_until(
      [&] {
        const json status = hub_status();
        const json* one = seat_in(status, "1A");
        return one != nullptr && one->value("mode", "") == "auto";
      },
      test_support::kDiscoveryLimit))
      << agent_logs();
  hub_->signal(SIGKILL);
  ASSERT_TRUE(poll_until([&] { return !hub_->running(); }, 5s));
  const json started = ask(seat.socket, {{"cmd", "maintain"}, {"kind", "zero_check"}});
  ASSERT_EQ(started["ok"], true) << started.dump() << agent_logs();
  std::string record_id;
  ASSERT_TRUE(poll_until(
      [&] {
        const json box = json::parse(read_file(seat.outbox), nullptr, false);
        if (!box.is_object() || box["records"].empty()) return false;
        record_id = box["records"][0]["record_id"];
        return true;
      },
      20s))
      << read_file(seat.outbox) << agent_logs();

  const std::string identity = insecure() ? "" : "seat-1B";
  const RunResult r = intrude({"ack", "--seat", "1A", "--record", record_id}, identity);
  const bool emptied = poll_until(
      [&] {
        const json box = json::parse(read_file(seat.outbox), nullptr, false);
        return box.is_object() && box["records"].empty();
      },
      3s);
  if (insecure()) {
    EXPECT_TRUE(emptied) << "the forged ack dropped the record: " << read_file(seat.outbox);
    return;
  }
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_FALSE(emptied) << read_file(seat.outbox);
}
INSTANTIATE_TEST_SUITE_P(Cabin, ForgedAck, ::testing::Bool(), cabin_name);

// ---- what the cabin's traffic shows -------------------------------------------------------------

// UDP payloads on the loopback interface to the RTPS ports of one domain, read raw (AF_PACKET,
// root only) on a thread until stop(); bounded by a byte budget.
class LoopbackCapture {
 public:
  explicit LoopbackCapture(int domain)
      : first_port_(7400 + 250 * domain), last_port_(first_port_ + 249) {
    fd_ = ::socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll where{};
    where.sll_family = AF_PACKET;
    where.sll_protocol = htons(ETH_P_ALL);
    where.sll_ifindex = static_cast<int>(::if_nametoindex("lo"));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&where), sizeof where) != 0) {
      ::close(fd_);
      fd_ = -1;
      return;
    }
    thread_ = std::thread([this] { read_until_stopped(); });
  }
  ~LoopbackCapture() { stop(); }
  LoopbackCapture(const LoopbackCapture&) = delete;
  LoopbackCapture& operator=(const LoopbackCapture&) = delete;

  bool open() const { return fd_ >= 0; }
  const std::string& stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return bytes_;
  }
  std::size_t packets() const { return packets_; }

 private:
  void read_until_stopped() {
    constexpr std::size_t kMaxBytes = 64 << 20;
    std::vector<unsigned char> frame(65536);
    while (!stop_ && bytes_.size() < kMaxBytes) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = ::recv(fd_, frame.data(), frame.size(), 0);
      if (n > 0) keep_if_ours(frame.data(), static_cast<std::size_t>(n));
    }
  }
  // Ethernet (14 bytes on lo), IPv4, UDP: keep the payload sent to one of the domain's ports.
  void keep_if_ours(const unsigned char* f, std::size_t n) {
    constexpr std::size_t kEthernet = 14;
    if (n < kEthernet + 20 || f[12] != 0x08 || f[13] != 0x00) return;
    const std::size_t ip_header = static_cast<std::size_t>(f[kEthernet] & 0x0F) * 4;
    if (f[kEthernet + 9] != IPPROTO_UDP || n < kEthernet + ip_header + 8) return;
    const unsigned char* udp = f + kEthernet + ip_header;
    const int port = (udp[2] << 8) | udp[3];
    if (port < first_port_ || port > last_port_) return;
    ++packets_;
    bytes_.append(reinterpret_cast<const char*>(udp + 8), n - kEthernet - ip_header - 8);
  }

  int first_port_, last_port_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::string bytes_;
  std::size_t packets_ = 0;
};

// A seat id as CDR writes a string: its length with the terminating zero, little-endian, then
// the characters and the zero. The certificates name "seat-9J" in discovery, in the open by the
// protocol's design; the samples' own fields must not show.
std::string cdr_string(const std::string& text) {
  const auto n = static_cast<std::uint32_t>(text.size() + 1);
  std::string out;
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  out += text;
  out.push_back('\0');
  return out;
}

using Traffic = Attack;
TEST_P(Traffic, ShowsNoSeatPassengerOrRecordOnlyWhenSecured) {
  if (::geteuid() != 0) GTEST_SKIP() << "a raw capture needs root";
  use_domain(49);
  LoopbackCapture capture(domain_);
  ASSERT_TRUE(capture.open()) << "AF_PACKET socket on lo";
  start_hub();
  Seat& seat = add_seat("9J", {"--empty"});
  ASSERT_TRUE(poll_until(
      [&] {
        const json status = hub_status();
        const json* one = seat_in(status, "9J");
        return one != nullptr && one->value("mode", "") == "auto";
      },
      test_support::kDiscoveryLimit))
      << agent_logs();
  const std::string passenger = "pax-capture-7f3a";
  const Run assigned = ctl({"assign", "9J", "--passenger", passenger});
  ASSERT_EQ(assigned.code, 0) << assigned.output;
  const Run maintain = ctl({"maintain", "9J", "zero_check"});
  ASSERT_EQ(maintain.code, 0) << maintain.output;
  json history;
  ASSERT_TRUE(poll_until(
      [&] {
        history = ctl_json({"history", "9J", "--db", db_});
        return history.is_array() && !history.empty();
      },
      20s))
      << agent_logs();
  std::this_thread::sleep_for(1s);
  const std::string bytes = capture.stop();
  const std::string record_id = history[0]["record_id"];
  ASSERT_GT(capture.packets(), 10U);
  // Little-endian as the payload writes it; big-endian as an unprotected key hash would.
  std::string key_hash = cdr_string("9J");
  std::swap(key_hash[0], key_hash[3]);
  std::swap(key_hash[1], key_hash[2]);
  const bool seat_seen = bytes.find(cdr_string("9J")) != std::string::npos;
  const bool key_seen = bytes.find(key_hash) != std::string::npos;
  const bool passenger_seen = bytes.find(passenger) != std::string::npos;
  const bool record_seen = bytes.find(record_id) != std::string::npos;
  (void)seat;
  if (insecure()) {
    EXPECT_TRUE(seat_seen && passenger_seen && record_seen)
        << "plaintext expected: seat " << seat_seen << " passenger " << passenger_seen << " record "
        << record_seen;
    return;
  }
  EXPECT_FALSE(seat_seen) << "the seat id in a sample";
  EXPECT_FALSE(key_seen) << "the seat id as an instance's key hash";
  EXPECT_FALSE(passenger_seen) << "the passenger id";
  EXPECT_FALSE(record_seen) << "the record " << record_id;
}
INSTANTIATE_TEST_SUITE_P(Cabin, Traffic, ::testing::Bool(), cabin_name);

// ---- identities that must not start ------------------------------------------------------------

class BadIdentity : public test_support::LiveCabin {
 protected:
  // seat-agent on a board with this node directory: exit code and output.
  RunResult start_agent_with(const std::string& dir, const std::string& seat_id) {
    use_domain(45);
    Seat& s = new_agent_files(seat_id, nullptr, nullptr);
    s.link = tmp("security-pty-" + seat_id);
    s.sim = spawn({SEAT_BOARD_SIM, "--protocol", "v1", "--pty-link", s.link, "--rate", "25"});
    EXPECT_TRUE(test_support::wait_for_path(s.link, 5s)) << s.sim->output();
    return run_to_end({SEAT_AGENT, "--seat-id", seat_id, "--device", s.link, "--protocol", "v1",
                       "--config", s.config, "--control-socket", s.socket, "--domain",
                       std::to_string(domain_), "--security", dir},
                      30s);
  }
};

TEST_F(BadIdentity, AnExpiredCertificateIsRefusedAtStart) {
  const RunResult issued = run_to_end({CABIN_PKI, "add-node", "--pki", pki_dir(), "--node",
                                       "seat-2C", "--valid-until", "2020-01-01"},
                                      30s);
  ASSERT_EQ(issued.code, 0) << issued.output;
  const RunResult r = start_agent_with(pki_dir() + "/seat-2C", "2C");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("expired"), std::string::npos) << r.output;
}

TEST_F(BadIdentity, AnotherSeatsIdentityIsRefusedAtStart) {
  const RunResult r = start_agent_with(node_dir("seat-1B"), "1A");
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("seat-1B, not seat-1A"), std::string::npos) << r.output;
}

TEST_F(BadIdentity, AForeignCabinsCertificateCannotJoin) {
  const std::string foreign = test_support::unique_tmp_path("security-foreign-pki");
  const RunResult made = run_to_end({CABIN_PKI, "init", "--out", foreign, "--seats", "1A-1B"}, 30s);
  ASSERT_EQ(made.code, 0) << made.output;
  // A seat of the other cabin talks to no one here: its CA is not this cabin's.
  use_domain(46);
  start_hub();
  const RunResult r =
      run_to_end({CABIN_INTRUDER, "--domain", std::to_string(domain_), "--wait-ms", "8000",
                  "--security", foreign + "/seat-1A", "status", "--seat", "1A"},
                 60s);
  std::filesystem::remove_all(foreign);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_EQ(seat_in(hub_status(), "1A"), nullptr) << hub_status().dump(2);
}

TEST_F(BadIdentity, NoSecurityAndNoInsecureIsRefused) {
  use_domain(47);
  const RunResult r = run_to_end({CABIN_HUB, "--db", db_, "--domain", std::to_string(domain_),
                                  "--control-socket", hub_socket_},
                                 30s);
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_NE(r.output.find("--security"), std::string::npos) << r.output;
}

}  // namespace
