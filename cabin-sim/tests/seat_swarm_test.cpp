// cabin-seat-swarm against a real cabin-hub, both as processes on loopback DDS, insecure: with
// hub_peers each light seat knows the hub only (one participant and its endpoints), with simple
// the other seats as well. Each test on its own domain id (test_support/test_domain.hpp); every
// wait is bounded; every child is stopped by its PID; the temporary files are removed.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "proto/discovery.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using test_support::ChildProcess;

constexpr milliseconds kStartLimit{15'000};
constexpr int kSeats = 4;
constexpr int kEndpointsPerSeat = 4;   // writers SeatStatus, CommandResult; readers CabinState,
                                       // SeatCommand
constexpr double kSwarmDurationS = 6;  // insecure discovery of 5 participants takes < 1 s

class SeatSwarm : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }
  void TearDown() override {
    for (const std::string& p : files_) std::remove(p.c_str());
  }
  std::string tmp(const std::string& stem) {
    files_.push_back(test_support::unique_tmp_path(stem));
    return files_.back();
  }

  // Runs a hub and a swarm of seats 1A-1D on `discovery` until the swarm's end; its report.
  json fly(int domain_offset, const std::string& discovery) {
    const std::string domain = std::to_string(proto_test::test_domain(domain_offset));
    const std::string hub_node = "127.0.0.1:" + std::to_string(proto::default_discovery_port(
                                                    proto_test::test_domain(domain_offset), 0));
    const std::string db = tmp("seat-swarm") + ".db";
    const std::string socket = tmp("seat-swarm") + ".sock";
    const std::string report = tmp("seat-swarm") + ".json";
    for (const char* suffix : {"-wal", "-shm", ".flight-state.json", ".flight-state.json.tmp"}) {
      files_.push_back(db + suffix);
    }
    std::vector<std::string> hub_args = {CABIN_HUB,
                                         "--db",
                                         db,
                                         "--domain",
                                         domain,
                                         "--profiles",
                                         DDS_PROFILES,
                                         "--control-socket",
                                         socket,
                                         "--insecure",
                                         "--discovery",
                                         discovery};
    std::vector<std::string> swarm_args = {
        CABIN_SEAT_SWARM, "--domain", domain,         "--profiles",
        DDS_PROFILES,     "--seats",  "1A-1D",        "--insecure",
        "--discovery",    discovery,  "--duration-s", std::to_string(kSwarmDurationS),
        "--report",       report};
    if (discovery == "hub_peers") {
      for (const std::string& arg : {std::string("--discovery-server-id"), std::string("0"),
                                     std::string("--discovery-servers"), hub_node}) {
        hub_args.push_back(arg);
      }
      swarm_args.push_back("--discovery-servers");
      swarm_args.push_back(hub_node);
    }
    ChildProcess hub(hub_args);
    if (!test_support::wait_for_path(socket, kStartLimit)) {
      ADD_FAILURE() << "the hub did not start: " << hub.output();
      return json();
    }
    const test_support::RunResult swarm = test_support::run_to_end(
        swarm_args, milliseconds(static_cast<int>(kSwarmDurationS * 1000)) + kStartLimit);
    EXPECT_EQ(swarm.code, 0) << swarm.output;
    const json out = json::parse(test_support::read_file(report), nullptr, false);
    EXPECT_TRUE(out.is_object()) << swarm.output;
    if (!out.is_object()) return json();
    EXPECT_EQ(out.value("discovery", ""), discovery);
    EXPECT_EQ(out["per_seat"].size(), static_cast<std::size_t>(kSeats));
    for (const json& seat : out["per_seat"]) {
      EXPECT_TRUE(seat.contains("matched_ms")) << seat.dump();
      EXPECT_TRUE(seat.contains("first_state_ms")) << seat.dump();
    }
    return out;
  }

  std::vector<std::string> files_;
};

// Every seat's value of key, or none when the report is not one.
std::vector<int> of_each_seat(const json& report, const std::string& key) {
  std::vector<int> out;
  if (!report.is_object()) return out;
  for (const json& seat : report["per_seat"]) out.push_back(seat.value(key, -1));
  return out;
}

TEST_F(SeatSwarm, WithHubPeersASeatKnowsTheHubOnlyAndWithSimpleTheOtherSeatsToo) {
  const json hub_peers = fly(35, "hub_peers");
  const json simple = fly(36, "simple");
  ASSERT_TRUE(hub_peers.is_object() && simple.is_object());

  EXPECT_EQ(of_each_seat(hub_peers, "remote_participants"), std::vector<int>(kSeats, 1));
  EXPECT_EQ(of_each_seat(simple, "remote_participants"), std::vector<int>(kSeats, kSeats));
  // The hub's endpoints, the same in both; with simple, the other seats' besides.
  const std::vector<int> hub_endpoints = of_each_seat(hub_peers, "remote_endpoints");
  ASSERT_EQ(hub_endpoints.size(), static_cast<std::size_t>(kSeats));
  EXPECT_GT(hub_endpoints.front(), 0);
  EXPECT_EQ(hub_endpoints, std::vector<int>(kSeats, hub_endpoints.front()));
  EXPECT_EQ(of_each_seat(simple, "remote_endpoints"),
            std::vector<int>(kSeats, hub_endpoints.front() + (kSeats - 1) * kEndpointsPerSeat));
  EXPECT_EQ(hub_peers["known"]["remote_participants"].value("max", -1), 1);
}

}  // namespace
