// Pressure frames from plain CSV grids of other mats (docs/sensing.md "CSV grids"): either one
// frame per line (the fields first_column..last_column, 1-based, fill the grid) or one matrix
// per file (each line one grid row). Values are converted to kPa: value x scale in the given
// unit; "counts" are uncalibrated and shown as kPa = counts x scale. The grid is filled as it is
// printed: the first row read is the top row (row rows - 1) unless bottom_first.
//
//   seat_agent::CsvOptions o;
//   o.layout = seat_agent::CsvLayout::kFramePerLine;
//   o.first_column = 13; o.last_column = 24; o.rows = 4; o.cols = 3;
//   seat_agent::CsvFrames f = seat_agent::read_csv_grids({"user1_s1.csv"}, o, cell_area_m2);
//   // f.pressure_kpa[k] holds frame k in sensor order (row-major from row 0); f.problems lists
//   // "FILE:LINE: what" for skipped lines.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace seat_agent {

enum class CsvLayout { kFramePerLine, kMatrixPerFile };
enum class PressureUnit { kCounts, kKpa, kPa, kPsi, kMmHg, kNewton };

std::optional<PressureUnit> parse_pressure_unit(std::string_view text);  // counts|kPa|Pa|psi|mmHg|N
std::optional<CsvLayout> parse_csv_layout(std::string_view text);        // line|matrix

struct CsvOptions {
  CsvLayout layout = CsvLayout::kFramePerLine;
  int first_column = 1;  // 1-based, inclusive (frame per line)
  int last_column = 0;   // 0: up to the last numeric field of the first good line
  int rows = 0;          // 0: frame per line -> 1 row; matrix -> lines in the file
  int cols = 0;          // 0: fields per row
  PressureUnit units = PressureUnit::kCounts;
  double scale = 1.0;      // value x scale is in `units`
  double period_ms = 100;  // frame spacing (the files carry no time)
  bool bottom_first = false;
  std::size_t max_frames = 0;  // 0: all
};

struct CsvFrames {
  int rows = 0, cols = 0;
  std::vector<std::vector<double>> pressure_kpa;  // per frame, row-major from row 0 (bottom)
  std::vector<double> t_ms;
  std::vector<std::string> problems;  // "FILE:LINE: what"
};

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Converts value x scale in unit to kPa; kNewton needs the cell's area.
double to_kpa(double value, PressureUnit unit, double scale, double cell_area_m2);

// Throws CsvError if a file cannot be opened or the options cannot describe a grid; bad lines
// are listed in problems and skipped.
CsvFrames read_csv_grids(const std::vector<std::string>& paths, const CsvOptions& options,
                         double cell_area_m2);

// Splits on ',' ';' or tab; drops one trailing empty field (a trailing separator).
std::vector<std::string_view> split_csv_fields(std::string_view line);

}  // namespace seat_agent
