// Recordings, CSV grids from other mats and calibration files: round trips and bad input.
#include "recording/recording.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>

#include "mat/mat_spec.hpp"
#include "recording/csv_grid.hpp"
#include "recording/files.hpp"
#include "sensing/pressure_pipeline.hpp"

using namespace seat_agent;
namespace fs = std::filesystem;

namespace {

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / ("seat_sensing_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

firmware_bridge::BoardFrame thesis_frame(std::uint32_t seq) {
  firmware_bridge::BoardFrame f;
  f.protocol = firmware_bridge::Protocol::kThesis;
  f.seq = seq;
  for (std::size_t i = 0; i < f.conductance_us.size(); ++i) {
    f.conductance_us[i] = 0.01f * static_cast<float>(i * 997 % 50000);
  }
  f.conductance_us[5] = std::numeric_limits<float>::infinity();
  f.pressure_adc = {100, 200, 300, 0};
  f.pneumatic_channels = 3;
  return f;
}

}  // namespace

TEST(Recording, RoundTripKeepsRawFramesAndComputedPressure) {
  const std::string path = temp_path("round_trip.jsonl");
  PressurePipeline pipeline(mat::MatSpec::thesis());
  const firmware_bridge::BoardFrame a = thesis_frame(1);
  firmware_bridge::BoardFrame b;
  b.protocol = firmware_bridge::Protocol::kV1;
  b.seq = 70000;
  b.board_time_ms = 123456;
  std::array<std::uint16_t, 72> adc{};
  for (std::size_t i = 0; i < adc.size(); ++i) adc[i] = static_cast<std::uint16_t>(i * 14);
  b.fsr_adc = adc;
  b.supply_adc = 777;
  b.pneumatic_channels = 4;
  b.pressure_adc = {1, 2, 3, 4};
  {
    RecordingWriter out(path, {"thesis-g5000-backrest", "thesis-default", "test"});
    out.write(a, 10.5, &pipeline.process(a, 10.5));
    out.write(b, 50.25);
  }
  RecordingReader in(path);
  EXPECT_EQ(in.header().mat_name, "thesis-g5000-backrest");
  EXPECT_EQ(in.header().calibration_id, "thesis-default");
  RecordedFrame f;
  ASSERT_TRUE(in.next(f));
  EXPECT_DOUBLE_EQ(f.t_ms, 10.5);
  EXPECT_EQ(f.frame.seq, 1u);
  EXPECT_EQ(f.frame.conductance_us, a.conductance_us);  // floats printed shortest-round-trip
  EXPECT_TRUE(std::isinf(f.frame.conductance_us[5]));   // null <-> +inf
  EXPECT_EQ(f.frame.pneumatic_channels, 3);
  ASSERT_EQ(f.pressure_kpa.size(), 72u);
  EXPECT_TRUE(std::isnan(f.pressure_kpa[5]));  // the shorted sensor
  EXPECT_DOUBLE_EQ(f.pressure_kpa[10], pipeline.map().pressure_kpa[10]);
  ASSERT_TRUE(in.next(f));
  EXPECT_EQ(f.frame.protocol, firmware_bridge::Protocol::kV1);
  EXPECT_EQ(f.frame.seq, 70000u);
  EXPECT_EQ(f.frame.board_time_ms, 123456u);
  ASSERT_TRUE(f.frame.fsr_adc.has_value());
  EXPECT_EQ(*f.frame.fsr_adc, adc);
  EXPECT_EQ(f.frame.supply_adc, 777);
  EXPECT_TRUE(f.pressure_kpa.empty());
  EXPECT_FALSE(in.next(f));
  EXPECT_EQ(in.bad_lines(), 0u);
  fs::remove(path);
}

TEST(Recording, ACorruptedLineIsReportedWithFileAndLineAndSkipped) {
  const std::string path = temp_path("corrupt.jsonl");
  {
    std::ofstream out(path);
    out << recording_header_line({"m", "", ""}) << "\n";
    out << recording_frame_line(thesis_frame(1), 0.0, nullptr);
    out << "{\"t_ms\": 40, \"protocol\": \"thesis\", \"conductance_us\": [1, 2, 3]}\n";  // short
    out << "garbage{\n";
    out << recording_frame_line(thesis_frame(2), 80.0, nullptr);
  }
  RecordingReader in(path);
  RecordedFrame f;
  int frames = 0;
  for (int guard = 0; guard < 10 && in.next(f); ++guard) ++frames;
  EXPECT_EQ(frames, 2);
  EXPECT_EQ(f.frame.seq, 2u);
  ASSERT_EQ(in.bad_lines(), 2u);
  EXPECT_EQ(in.problems()[0], path + ":3: 'conductance_us' must hold 72 values");
  EXPECT_EQ(in.problems()[1], path + ":4: not valid JSON");
  fs::remove(path);
}

TEST(Recording, AMissingHeaderIsAnErrorNamingTheFile) {
  const std::string path = temp_path("no_header.jsonl");
  { std::ofstream(path) << recording_frame_line(thesis_frame(1), 0.0, nullptr); }
  try {
    RecordingReader in(path);
    FAIL() << "expected RecordingError";
  } catch (const RecordingError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":1: header field 'format' must be \"seat-recording\"");
  }
  fs::remove(path);
}

TEST(Recording, ANumberTooLargeForADoubleIsABadLineNotAnException) {
  RecordedFrame f;
  EXPECT_EQ(parse_recording_frame("1e999", f), "not valid JSON");
  EXPECT_EQ(parse_recording_frame(R"({"t_ms": 1e999, "protocol": "thesis"})", f), "not valid JSON");
}

TEST(Recording, AHeaderFieldOfTheWrongTypeIsARecordingError) {
  const std::string path = temp_path("header_types.jsonl");
  for (const char* header :
       {R"({"format": 5, "version": 1})", R"({"format": "seat-recording", "version": "1"})",
        R"({"format": "seat-recording", "version": 1e999})"}) {
    { std::ofstream(path) << header << "\n"; }
    EXPECT_THROW(RecordingReader in(path), RecordingError) << header;
  }
  {
    std::ofstream(path) << R"({"format": "seat-recording", "version": 1, "mat": 7})"
                        << "\n";
  }
  EXPECT_EQ(RecordingReader(path).header().mat_name, "") << "a mat that is not a name is none";
  fs::remove(path);
}

TEST(CsvGrid, ALineEndingBeforeTheFirstColumnIsSkipped) {
  const std::string path = temp_path("short.csv");
  { std::ofstream(path) << "1,2,3\n4,5,6,7\n"; }
  for (const int rows : {0, 1}) {
    CsvOptions o;
    o.first_column = 4;  // one past the first line's fields: it selects nothing
    o.rows = rows;
    const CsvFrames f = read_csv_grids({path}, o, 1e-4);
    ASSERT_EQ(f.problems.size(), 1u) << rows;
    EXPECT_EQ(f.problems[0], path + ":1: has 3 fields, needs 4");
    ASSERT_EQ(f.pressure_kpa.size(), 1u);
    EXPECT_EQ(f.pressure_kpa[0], std::vector<double>{7.0});
  }
  fs::remove(path);
}

TEST(CsvGrid, ReadsWillowecMatricesOneFramePerFile) {
  CsvOptions o;
  o.layout = CsvLayout::kMatrixPerFile;
  o.units = PressureUnit::kCounts;
  const std::string dir = SEAT_TEST_DATA_DIR "/willowec/";
  const CsvFrames f = read_csv_grids(
      {dir + "matreading_0.0000000000pa.csv", dir + "matreading_0.8874868463pa.csv"}, o, 1e-4);
  EXPECT_TRUE(f.problems.empty());
  ASSERT_EQ(f.pressure_kpa.size(), 2u);
  EXPECT_EQ(f.rows, 28);
  EXPECT_EQ(f.cols, 56);
  // Sums of all counts in the two files (checked with a script): 32677 and 287595.
  EXPECT_DOUBLE_EQ(std::accumulate(f.pressure_kpa[0].begin(), f.pressure_kpa[0].end(), 0.0), 32677);
  EXPECT_DOUBLE_EQ(std::accumulate(f.pressure_kpa[1].begin(), f.pressure_kpa[1].end(), 0.0),
                   287595);
  // First printed value (206, zero-padded fields are decimal) is the top-left cell: row 27.
  EXPECT_DOUBLE_EQ(f.pressure_kpa[1][27 * 56 + 0], 206);
  EXPECT_DOUBLE_EQ(f.t_ms[1], 100.0);
}

TEST(CsvGrid, ReadsScaiBackrestCountsFromColumns13To24AndSkipsTheShortFirstLine) {
  CsvOptions o;
  o.layout = CsvLayout::kFramePerLine;
  o.first_column = 13;
  o.last_column = 24;
  o.rows = 4;
  o.cols = 3;
  o.units = PressureUnit::kCounts;
  o.scale = 0.5;
  const std::string path = SEAT_TEST_DATA_DIR "/scai/user1_s1_head12.csv";
  const CsvFrames f = read_csv_grids({path}, o, 1e-4);
  ASSERT_EQ(f.problems.size(), 1u);
  EXPECT_EQ(f.problems[0], path + ":1: has 20 fields, needs 24");
  ASSERT_EQ(f.pressure_kpa.size(), 11u);
  // Line 2, fields 13..24: 12,52,3 | 64,1,1 | 19,1,43 | 0,9,0; the first printed row is the top
  // (row 3, cells 9..11); scale 0.5.
  EXPECT_DOUBLE_EQ(f.pressure_kpa[0][9], 6.0);
  EXPECT_DOUBLE_EQ(f.pressure_kpa[0][10], 26.0);
  EXPECT_DOUBLE_EQ(f.pressure_kpa[0][0], 0.0);
  EXPECT_DOUBLE_EQ(f.pressure_kpa[0][1], 4.5);
}

TEST(CsvGrid, ConvertsUnitsToKpa) {
  EXPECT_NEAR(to_kpa(1.0, PressureUnit::kPsi, 1.0, 0), 6.894757, 1e-6);
  EXPECT_NEAR(to_kpa(2000.0, PressureUnit::kPa, 1.0, 0), 2.0, 1e-12);
  // 1.69 N on 1.69e-4 m^2 = 10 kPa.
  EXPECT_NEAR(to_kpa(1.69, PressureUnit::kNewton, 1.0, 1.69e-4), 10.0, 1e-12);
  EXPECT_NEAR(to_kpa(100.0, PressureUnit::kMmHg, 1.0, 0), 13.3322, 1e-4);
}

TEST(CalibrationFile, RoundTripsAndNamesFileAndFieldOnErrors) {
  const std::string path = temp_path("cal.json");
  CalibrationSet cal = CalibrationSet::from_mat(mat::MatSpec::thesis());
  cal.load_points_n = {0.5, 1.57, 5.0};
  cal.gains.clear();
  for (int i = 0; i < 72; ++i) cal.gains.insert(cal.gains.end(), {0.9, 1.0, 1.1 + 0.001 * i});
  save_calibration_file(path, cal);
  const CalibrationSet back = load_calibration_file(path);
  EXPECT_EQ(back.load_points_n, cal.load_points_n);
  EXPECT_EQ(back.gains, cal.gains);
  EXPECT_EQ(back.curve_of_sensor, cal.curve_of_sensor);
  EXPECT_EQ(back.curves[4].valid_max_conductance_us, cal.curves[4].valid_max_conductance_us);
  fs::remove(path);

  std::string text = cal.to_json_text();
  text.replace(text.find("\"gains\": ["), 10, "\"gains\": [7, ");
  try {
    CalibrationSet::from_json_text(text, "bad.json");
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bad.json: sensors[0]: field 'gains' needs 3 values (one per load point)");
  }
}

TEST(CalibrationFile, CarriesTheUnitItWasMeasuredOnWhenItNamesOne) {
  CalibrationSet cal = CalibrationSet::from_mat(mat::MatSpec::thesis());
  EXPECT_EQ(cal.to_json_text().find("\"unit\""), std::string::npos);  // the factory default
  EXPECT_EQ(CalibrationSet::from_json_text(cal.to_json_text(), "t").unit_serial, "");
  cal.unit_serial = "SU-2231-0457";
  EXPECT_EQ(CalibrationSet::from_json_text(cal.to_json_text(), "t").unit_serial, "SU-2231-0457");

  std::string text = cal.to_json_text();
  text.replace(text.find("SU-2231-0457"), 12, "su 1");
  try {
    CalibrationSet::from_json_text(text, "bad.json");
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bad.json: field 'unit' must start with an upper-case letter or a digit");
  }
}
