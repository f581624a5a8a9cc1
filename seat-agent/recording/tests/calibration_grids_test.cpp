// Reading the grids of a grid-mat calibration: loads from the command line or the file names,
// and bad input named by file and line; the grid-calibration file's round trip.
#include "recording/calibration_grids.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "recording/grid_calibration_file.hpp"

using namespace seat_agent;
namespace fs = std::filesystem;

namespace {

class CalibrationGrids : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("seat_calibration_grids_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A rows x cols grid whose counts rise with the load (a trailing comma, as real mats write).
  std::string grid(const std::string& name, int rows, int cols, double load) {
    std::string text;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        text += std::to_string(static_cast<int>(20 + 30 * load + r + c)) + ",";
      }
      text += "\n";
    }
    return write(name, text);
  }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  // The message of the GridCalibrationError that reading throws ("" if none).
  static std::string error_of(const std::vector<std::string>& paths,
                              const CalibrationGridOptions& o) {
    try {
      (void)read_calibration_grids(paths, o);
    } catch (const GridCalibrationError& e) {
      return e.what();
    }
    return "";
  }
  static CalibrationGridOptions matrix(std::vector<double> loads = {}) {
    CalibrationGridOptions o;
    o.csv.layout = CsvLayout::kMatrixPerFile;
    o.loads = std::move(loads);
    return o;
  }

  fs::path dir_;
};

}  // namespace

TEST_F(CalibrationGrids, LoadsComeFromTheNamesFirstCaptureGroupScaled) {
  const std::vector<std::string> paths = {grid("mat_0.50pa.csv", 3, 4, 0.5),
                                          grid("mat_1.25pa.csv", 3, 4, 1.25)};
  CalibrationGridOptions o = matrix();
  o.loads_from_name = "_([0-9.]+)pa";
  o.load_scale = 2.0;
  const GridCalibrationData data = read_calibration_grids(paths, o);
  EXPECT_EQ(data.rows, 3);
  EXPECT_EQ(data.cols, 4);
  ASSERT_EQ(data.grids.size(), 2u);
  EXPECT_DOUBLE_EQ(data.grids[0].load, 1.0);
  EXPECT_DOUBLE_EQ(data.grids[1].load, 2.5);
  // Row 0 is the file's first line: 20 + 30 x 0.5 + 0 + 1 at (0, 1).
  EXPECT_DOUBLE_EQ(data.grids[0].counts[1], 36);
  EXPECT_DOUBLE_EQ(data.grids[0].counts[4], 36);  // (1, 0)
}

TEST_F(CalibrationGrids, AGridOfAnotherSizeIsNamedByFileAndLine) {
  const std::string a = grid("a.csv", 3, 4, 1), wide = grid("wide.csv", 3, 5, 2),
                    tall = grid("tall.csv", 4, 4, 2);
  const std::string wide_error = error_of({a, wide}, matrix({1, 2}));
  EXPECT_NE(wide_error.find("wide.csv:1: grid is 3 x 5, the first file's is 3 x 4"),
            std::string::npos)
      << wide_error;
  const std::string tall_error = error_of({a, tall}, matrix({1, 2}));
  EXPECT_NE(tall_error.find("tall.csv:4: grid is 4 x 4"), std::string::npos) << tall_error;
}

TEST_F(CalibrationGrids, ARaggedRowOrANonNumberIsNamedByFileAndLine) {
  const std::string a = grid("a.csv", 3, 4, 1);
  const std::string ragged = write("ragged.csv", "1,2,3,4\n1,2,3\n1,2,3,4\n");
  EXPECT_NE(error_of({a, ragged}, matrix({1, 2})).find("ragged.csv:2: row has 3 fields, needs 4"),
            std::string::npos);
  const std::string bad = write("bad.csv", "1,2,3,4\n\n1,2,x7,4\n1,2,3,4\n");
  const std::string message = error_of({a, bad}, matrix({1, 2}));
  EXPECT_NE(message.find("bad.csv:3: field 3 ('x7') is not a number"), std::string::npos)
      << message;
}

TEST_F(CalibrationGrids, AMissingLoadNamesTheFile) {
  const std::vector<std::string> paths = {grid("a.csv", 2, 2, 1), grid("b.csv", 2, 2, 2),
                                          grid("c.csv", 2, 2, 3)};
  const std::string short_list = error_of(paths, matrix({1, 2}));
  EXPECT_NE(short_list.find("c.csv: no load: --loads gives 2 loads for 3 files"), std::string::npos)
      << short_list;
  CalibrationGridOptions o = matrix();
  o.loads_from_name = "_([0-9.]+)pa";
  const std::string unnamed = error_of(paths, o);
  EXPECT_NE(unnamed.find("a.csv: no load: the name does not match"), std::string::npos) << unnamed;
  EXPECT_NE(error_of(paths, matrix()).find("a.csv: no load"), std::string::npos);
  o.loads_from_name = "([a-z])\\.csv";
  EXPECT_NE(error_of(paths, o).find("a.csv: no load: 'a' is not a number"), std::string::npos);
}

TEST_F(CalibrationGrids, TooFewLoadsToCrossValidateNameTheFiles) {
  const std::vector<std::string> paths = {grid("a.csv", 2, 2, 1), grid("b.csv", 2, 2, 2),
                                          grid("c.csv", 2, 2, 2)};
  const GridCalibrationData data = read_calibration_grids(paths, matrix({1, 2, 2}));
  try {
    (void)cross_validate(data, kAllGridMethods, GridFitOptions{});
    FAIL() << "cross-validated on 2 loads";
  } catch (const GridCalibrationError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("too few loads: 2 distinct"), std::string::npos) << what;
    EXPECT_NE(what.find("c.csv"), std::string::npos) << what;
  }
}

TEST_F(CalibrationGrids, FramePerLineFilesGiveTheMeanOfTheirFrames) {
  const std::string a = write("a.csv", "10,20\n12,22\n"), b = write("b.csv", "30,40\n");
  CalibrationGridOptions o;
  o.csv.layout = CsvLayout::kFramePerLine;
  o.csv.rows = 1;
  o.loads = {1, 2};
  const GridCalibrationData data = read_calibration_grids({a, b}, o);
  EXPECT_DOUBLE_EQ(data.grids[0].counts[0], 11);
  EXPECT_DOUBLE_EQ(data.grids[0].counts[1], 21);
  const std::string short_line = write("c.csv", "30\n");
  o.loads = {1, 2};
  EXPECT_NE(error_of({a, short_line}, o).find("c.csv:1: has 1 fields, needs 2"), std::string::npos);
}

TEST_F(CalibrationGrids, AGridCalibrationFileReadsBackTheSameLoads) {
  std::vector<std::string> paths;
  std::vector<double> loads;
  for (int i = 1; i <= 5; ++i) {
    loads.push_back(i * 0.5);
    paths.push_back(grid("g" + std::to_string(i) + ".csv", 3, 4, i * 0.5));
  }
  const GridCalibrationData data = read_calibration_grids(paths, matrix(loads));
  GridFitOptions fit;
  fit.unit = "psi";
  const CrossValidation cv = cross_validate(data, kAllGridMethods, fit);
  for (const auto method : kAllGridMethods) {
    const GridCalibration cal = fit_grid_calibration(data, method, fit);
    const std::string path = (dir_ / "cal.json").string();
    save_grid_calibration_file(path, cal, &cv);
    const GridCalibration back = load_grid_calibration_file(path);
    EXPECT_EQ(back.method, method);
    EXPECT_EQ(back.unit, "psi");
    EXPECT_EQ(back.rows, 3);
    for (const double count : {30.0, 52.0, 71.5, 200.0}) {
      std::uint8_t f1 = 0, f2 = 0;
      EXPECT_DOUBLE_EQ(back.load_at(7, count, f1), cal.load_at(7, count, f2)) << count;
      EXPECT_EQ(f1, f2);
    }
  }
  EXPECT_THROW((void)grid_calibration_from_json_text(
                   R"({"format":"seat-grid-calibration","version":1,"rows":1,"cols":1,)"
                   R"("unit":"kPa","method":"monotone","calibrated_range":{"min":0,"max":1},)"
                   R"("saturation_counts":255,"cells":[{"counts":[1,2],"knots":[[2,0],[1,1]]}]})",
                   "bad.json"),
               GridCalibrationError);
}
