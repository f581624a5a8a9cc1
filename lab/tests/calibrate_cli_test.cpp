// seat-lab calibrate and seat-lab analyze --calibration as a seat maker runs them on a new mat:
// CSV grids of raw counts at known uniform loads (the loads in the file names), a calibration
// file written, then a grid at a load between them read back in kPa, and one beyond the range
// flagged. The mat is made here (4 x 6 cells, each its own power law, 1 % noise), so the test
// needs no recording from elsewhere.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_support/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kRows = 4;
constexpr int kCols = 6;

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(test_support::unique_tmp_path("calibrate-cli"));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Cell k reads gain_k * load^0.8 counts (gains 8..31), times (1 + 1 % noise), on a 10-bit ADC.
  std::string grid(const std::string& name, double load_kpa, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.01);
    std::ostringstream text;
    for (int r = 0; r < kRows; ++r) {
      for (int c = 0; c < kCols; ++c) {
        const double gain = 8.0 + r * kCols + c;
        const double counts = gain * std::pow(load_kpa, 0.8) * (1.0 + noise(rng));
        text << std::lround(std::min(counts, 1023.0)) << ",";
      }
      text << "\n";
    }
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text.str();
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  static test_support::RunResult lab(std::vector<std::string> args) {
    args.insert(args.begin(), SEAT_LAB);
    return test_support::run_to_end(std::move(args), std::chrono::seconds(60));
  }

  // The mat's calibration loads: 2 .. 32 kPa, written as "mat_<load>kpa.csv".
  std::vector<std::string> calibration_files() const {
    std::vector<std::string> files;
    unsigned seed = 1;
    for (double load : {2.0, 4.0, 8.0, 16.0, 32.0}) {
      std::ostringstream name;
      name << "mat_" << load << "kpa.csv";
      files.push_back(grid(name.str(), load, seed++));
    }
    return files;
  }

  fs::path dir_;
};

// The JSON lines of an analyze --json run: the frames, then {"summary": ...}.
std::vector<json> json_lines(const std::string& output) {
  std::vector<json> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() == '{') lines.push_back(json::parse(line));
  }
  return lines;
}

TEST_F(CalibrateCli, GridsAtKnownLoadsCalibrateTheMatAndAGridBetweenThemReadsItsLoad) {
  std::vector<std::string> args = {
      "calibrate",          "--format",      "csv",    "--layout", "matrix",
      "--loads-from-name",  "_([0-9.]+)kpa", "--unit", "kPa",      "--out",
      path("mat-cal.json"), "--json"};
  for (const std::string& f : calibration_files()) args.push_back(f);
  const test_support::RunResult fit = lab(args);
  ASSERT_EQ(fit.code, 0) << fit.output;
  const std::vector<json> fit_json = json_lines(fit.output);
  ASSERT_EQ(fit_json.size(), 1u) << fit.output;
  const json& report = fit_json[0];
  EXPECT_EQ(report["rows"], kRows);
  EXPECT_EQ(report["cols"], kCols);
  EXPECT_EQ(report["folds"], 3);  // the interior loads: no fold asks a method to extrapolate
  EXPECT_EQ(report["cells_calibrated"], kRows * kCols);
  // Leave-one-load-out scored every method; the chosen one is the best scored, and on a power
  // law with 1 % noise its median error is a few per cent at most.
  const std::string chosen = report["chosen_by_cross_validation"];
  ASSERT_TRUE(report["cross_validation"].contains(chosen)) << report.dump(2);
  for (const auto& [method, score] : report["cross_validation"].items()) {
    EXPECT_GE(score["median_relative_error"].get<double>(),
              report["cross_validation"][chosen]["median_relative_error"].get<double>())
        << method;
  }
  EXPECT_LT(report["cross_validation"][chosen]["median_relative_error"].get<double>(), 0.05)
      << report.dump(2);
  ASSERT_TRUE(fs::exists(path("mat-cal.json")));

  // 12 kPa, between the calibration's loads: every cell reads it within its noise.
  const std::string probe = grid("probe.csv", 12.0, 99);
  const test_support::RunResult read = lab(
      {"analyze", probe, "--layout", "matrix", "--calibration", path("mat-cal.json"), "--json"});
  ASSERT_EQ(read.code, 0) << read.output;
  const std::vector<json> lines = json_lines(read.output);
  ASSERT_EQ(lines.size(), 2u) << read.output;
  const json& frame = lines[0];
  EXPECT_EQ(frame["pressure_unit"], "kPa");
  ASSERT_EQ(frame["pressure_grid"].size(), static_cast<std::size_t>(kRows)) << frame.dump();
  for (const json& row : frame["pressure_grid"]) {
    ASSERT_EQ(row.size(), static_cast<std::size_t>(kCols));
    for (const json& kpa : row) {
      ASSERT_TRUE(kpa.is_number()) << frame.dump();
      EXPECT_NEAR(kpa.get<double>(), 12.0, 12.0 * 0.05) << frame.dump();
    }
  }
  EXPECT_EQ(frame["calibration_flags"]["above_range"], 0);
  EXPECT_EQ(frame["calibration_flags"]["saturated"], 0);

  // 60 kPa is beyond the calibrated 2..32: flagged, not read as a silent extrapolation.
  const std::string beyond = grid("beyond.csv", 60.0, 100);
  const test_support::RunResult high = lab(
      {"analyze", beyond, "--layout", "matrix", "--calibration", path("mat-cal.json"), "--json"});
  ASSERT_EQ(high.code, 0) << high.output;
  const std::vector<json> high_lines = json_lines(high.output);
  ASSERT_EQ(high_lines.size(), 2u) << high.output;
  EXPECT_GT(high_lines[0]["calibration_flags"]["above_range"].get<int>() +
                high_lines[0]["calibration_flags"]["saturated"].get<int>(),
            kRows * kCols / 2)
      << high_lines[0].dump();
  EXPECT_GT(high_lines[1]["summary"]["calibration_flags"]["frames_out_of_range"].get<int>(), 0)
      << high_lines[1].dump();
}

TEST_F(CalibrateCli, AFileWithoutALoadInItsNameOrANonNumberIsNamedAndNothingIsWritten) {
  std::vector<std::string> files = calibration_files();
  const std::vector<std::string> base = {
      "calibrate",         "--format",      "csv",    "--layout", "matrix",
      "--loads-from-name", "_([0-9.]+)kpa", "--unit", "kPa",      "--out",
      path("mat-cal.json")};
  std::vector<std::string> args = base;
  args.insert(args.end(), files.begin(), files.end());
  args.push_back(grid("unlabelled.csv", 10.0, 7));
  const test_support::RunResult unlabelled = lab(args);
  EXPECT_NE(unlabelled.code, 0);
  EXPECT_NE(unlabelled.output.find("unlabelled.csv"), std::string::npos) << unlabelled.output;

  const std::string bad = path("mat_64kpa.csv");
  std::ofstream(bad) << "1,2,3,4,5,6\n1,2,3,4,5,6\n1,2,x,4,5,6\n1,2,3,4,5,6\n";
  args = base;
  args.insert(args.end(), files.begin(), files.end());
  args.push_back(bad);
  const test_support::RunResult not_a_number = lab(args);
  EXPECT_NE(not_a_number.code, 0);
  EXPECT_NE(not_a_number.output.find("mat_64kpa.csv:3"), std::string::npos) << not_a_number.output;
  EXPECT_FALSE(fs::exists(path("mat-cal.json")));
}

}  // namespace
