// cabin-sim as a process for the tests: run it with arguments (bounded), read its JSON report,
// and the checks every scenario must pass. Each run on its own DDS domain and work directory,
// removed afterwards.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace cabin_test {

using json = nlohmann::json;
using test_support::ChildProcess;

struct CabinRun {
  int exit_code = -1;
  json report;
  std::string output;
};

// cabin-sim with args; bounded by limit.
inline CabinRun cabin_sim(std::vector<std::string> args, int domain_offset,
                          std::chrono::seconds limit) {
  const std::string dir = test_support::unique_tmp_path("cabin-test");
  const std::string report = dir + ".report.json";
  std::vector<std::string> argv = {
      CABIN_SIM,    "--quiet", "--domain", std::to_string(proto_test::test_domain(domain_offset)),
      "--work-dir", dir,       "--report", report};
  argv.insert(argv.end(), args.begin(), args.end());
  CabinRun r;
  {
    ChildProcess child(argv);
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (child.running() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    const int status = child.stop(std::chrono::seconds(20));  // cabin-sim stops its children
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.output = child.output();
  }
  std::ifstream in(report);
  r.report = json::parse(in, nullptr, false);
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  std::filesystem::remove(report, ignored);
  return r;
}

inline std::string scenario(const char* name) {
  return std::string(CABIN_SCENARIOS) + "/" + name + ".scn";
}

inline std::string explain(const CabinRun& r) {
  std::string out = "exit " + std::to_string(r.exit_code) + "\n" + r.output.substr(0, 4000);
  if (r.report.is_object()) {
    out += "\nchecks: " + r.report["checks"].dump(1) + "\nevents: " + r.report["events"].dump(1) +
           "\nerrors: " + r.report["errors"].dump();
  }
  return out;
}

inline void expect_check(const CabinRun& r, const char* name) {
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  ASSERT_TRUE(r.report["checks"].contains(name)) << name << " missing\n" << explain(r);
  EXPECT_TRUE(r.report["checks"][name].value("passed", false))
      << name << ": " << r.report["checks"][name].dump() << "\n"
      << explain(r);
}

// The checks every scenario must pass.
inline void expect_cabin_sound(const CabinRun& r) {
  ASSERT_TRUE(r.report.is_object()) << explain(r);
  for (const char* name : {"lockouts_acknowledged", "lockouts_compliant",
                           "no_compressor_in_lockout", "records_exactly_once", "no_process_left"}) {
    expect_check(r, name);
  }
  EXPECT_TRUE(r.report["errors"].empty()) << explain(r);
  EXPECT_EQ(r.report["noncompliant_seats"].size(), 0U) << explain(r);
}

}  // namespace cabin_test
