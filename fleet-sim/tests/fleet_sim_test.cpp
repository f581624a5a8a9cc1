// fleet-sim end to end: a real PostgreSQL and fleet-server, two simulated cabins (cabin-sim,
// every process real) flying two legs, every gate sync through a link cut at a random byte.
// What the fleet is for must hold: nothing lost or duplicated, passengers who change aircraft
// board warm, the moved unit's calibration set in its new aircraft's hub.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

TEST(FleetSim, TwoAircraftFlyARotationAndTheGroundEndsWithEverythingOnceAndWarm) {
  const std::string dir = "/tmp/fleet-sim-test-" + std::to_string(::getpid());
  const std::string report_path = dir + ".json";
  // Every sync run may be cut (the last of a gate's never is): the resume path is taken.
  const test_support::RunResult run = test_support::run_to_end(
      {FLEET_SIM, "--seats", "2", "--speed", "90", "--cut-chance", "1", "--seed", "3", "--domain",
       std::to_string(proto_test::test_domain(80)), "--quiet", "--work-dir", dir, "--report",
       report_path},
      std::chrono::minutes(15), std::chrono::milliseconds(200));
  const auto report = nlohmann::json::parse(test_support::read_file(report_path), nullptr, false);
  ASSERT_TRUE(report.is_object()) << run.output;
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_EQ(report["aircraft"], 2);
  EXPECT_EQ(report["flights"], 4);
  const auto& records = report["records"];
  EXPECT_GT(records["produced"].get<int>(), 0);
  EXPECT_EQ(records["on_ground"], records["produced"]);
  EXPECT_EQ(records["lost"], 0);
  EXPECT_EQ(records["duplicated"], 0);
  EXPECT_EQ(report["audit_rows"]["on_ground"], report["audit_rows"]["produced"]);
  const auto& profiles = report["profiles"];
  EXPECT_EQ(profiles["returning_passengers"], 2);  // one a cabin on the second leg
  EXPECT_EQ(profiles["started_warm"], profiles["returning_passengers"]);
  EXPECT_GE(profiles["contributions_on_ground"].get<int>(), 8);  // every passenger, every flight
  EXPECT_EQ(report["units_moved"]["count"], 1);
  EXPECT_EQ(report["units_moved"]["calibration_followed"], 1);
  EXPECT_GT(report["sync"]["cut"].get<int>(), 0);
  EXPECT_GT(report["sync"]["resumed_after_cut"].get<int>(), 0);
  EXPECT_GT(report["sync"]["batches"].get<int>(), 0);
  for (const auto& [name, check] : report["checks"].items()) {
    EXPECT_TRUE(check["passed"].get<bool>()) << name << ": " << check["detail"];
  }
  if (!HasFailure()) {
    std::filesystem::remove_all(dir);
    std::filesystem::remove(report_path);
  }
}

}  // namespace
