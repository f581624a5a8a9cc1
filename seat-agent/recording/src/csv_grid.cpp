#include "recording/csv_grid.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>

#include "common/numbers.hpp"

namespace seat_agent {
namespace {

constexpr double kKpaPerPsi = 6.894757293;
constexpr double kKpaPerMmHg = 0.133322387;

std::optional<double> parse_number(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '"')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '"')) text.remove_suffix(1);
  return common::parse_number<double>(text);
}

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line) + ": ";
}

// Places the value read in printed order (row_read 0 = first printed row) into the grid.
std::size_t cell_index(const CsvOptions& o, int rows, int cols, int row_read, int col) {
  const int row = o.bottom_first ? row_read : rows - 1 - row_read;
  return static_cast<std::size_t>(row * cols + col);
}

}  // namespace

std::optional<PressureUnit> parse_pressure_unit(std::string_view text) {
  if (text == "counts") return PressureUnit::kCounts;
  if (text == "kPa" || text == "kpa") return PressureUnit::kKpa;
  if (text == "Pa" || text == "pa") return PressureUnit::kPa;
  if (text == "psi") return PressureUnit::kPsi;
  if (text == "mmHg" || text == "mmhg") return PressureUnit::kMmHg;
  if (text == "N" || text == "n") return PressureUnit::kNewton;
  return std::nullopt;
}

std::optional<CsvLayout> parse_csv_layout(std::string_view text) {
  if (text == "line") return CsvLayout::kFramePerLine;
  if (text == "matrix") return CsvLayout::kMatrixPerFile;
  return std::nullopt;
}

double to_kpa(double value, PressureUnit unit, double scale, double cell_area_m2) {
  const double v = value * scale;
  switch (unit) {
    case PressureUnit::kCounts:
    case PressureUnit::kKpa:
      return v;
    case PressureUnit::kPa:
      return v * 1e-3;
    case PressureUnit::kPsi:
      return v * kKpaPerPsi;
    case PressureUnit::kMmHg:
      return v * kKpaPerMmHg;
    case PressureUnit::kNewton:
      return v / cell_area_m2 * 1e-3;
  }
  return v;
}

std::vector<std::string_view> split_csv_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',' || line[i] == ';' || line[i] == '\t') {
      fields.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  if (fields.size() > 1 && fields.back().find_first_not_of(" \r") == std::string_view::npos) {
    fields.pop_back();
  }
  return fields;
}

CsvFrames read_csv_grids(const std::vector<std::string>& paths, const CsvOptions& o,
                         double cell_area_m2) {
  if (paths.empty()) throw CsvError("no CSV files given");
  if (o.first_column < 1 || (o.last_column != 0 && o.last_column < o.first_column)) {
    throw CsvError("--columns: need 1 <= first <= last");
  }
  if (o.rows < 0 || o.cols < 0) throw CsvError("--rows/--cols must be >= 0");
  if (!(std::isfinite(o.scale)) || !(o.period_ms > 0)) {
    throw CsvError("--scale must be finite and --period-ms > 0");
  }
  if (o.units == PressureUnit::kNewton && !(cell_area_m2 > 0)) {
    throw CsvError("units N need the cell's active area");
  }
  CsvFrames out;
  auto full = [&] { return o.max_frames != 0 && out.pressure_kpa.size() >= o.max_frames; };
  for (const std::string& path : paths) {
    if (full()) break;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw CsvError(path + ": cannot open CSV file");
    std::string line;
    std::size_t line_number = 0;
    if (o.layout == CsvLayout::kFramePerLine) {
      while (!full() && std::getline(in, line)) {
        ++line_number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        const auto fields = split_csv_fields(line);
        int last = o.last_column;
        if (last == 0)
          last = out.cols > 0 && out.rows > 0 ? o.first_column - 1 + out.rows * out.cols
                                              : static_cast<int>(fields.size());
        // A line too short for the first column selected (last < first_column) selects nothing.
        if (static_cast<int>(fields.size()) < std::max(last, o.first_column)) {
          out.problems.push_back(where(path, line_number) + "has " + std::to_string(fields.size()) +
                                 " fields, needs " +
                                 std::to_string(std::max(last, o.first_column)));
          continue;
        }
        const int count = last - o.first_column + 1;
        if (out.pressure_kpa.empty() && out.rows == 0) {
          out.cols = o.cols > 0 ? o.cols : (o.rows > 0 ? count / o.rows : count);
          out.rows = o.rows > 0 ? o.rows : count / out.cols;
          if (out.rows * out.cols != count) {
            throw CsvError(path + ": --rows x --cols (" + std::to_string(out.rows) + " x " +
                           std::to_string(out.cols) + ") must equal the " + std::to_string(count) +
                           " columns selected");
          }
        }
        std::vector<double> frame(static_cast<std::size_t>(count));
        bool ok = true;
        for (int k = 0; k < count && ok; ++k) {
          const auto v = parse_number(fields[static_cast<std::size_t>(o.first_column - 1 + k)]);
          if (!v) {
            out.problems.push_back(where(path, line_number) + "field " +
                                   std::to_string(o.first_column + k) + " is not a number");
            ok = false;
            break;
          }
          frame[cell_index(o, out.rows, out.cols, k / out.cols, k % out.cols)] =
              to_kpa(*v, o.units, o.scale, cell_area_m2);
        }
        if (!ok) continue;
        out.t_ms.push_back(static_cast<double>(out.pressure_kpa.size()) * o.period_ms);
        out.pressure_kpa.push_back(std::move(frame));
      }
    } else {
      std::vector<std::vector<double>> grid_rows;
      std::vector<std::size_t> grid_lines;  // the file line of each grid row
      bool ok = true;
      while (std::getline(in, line)) {
        ++line_number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos) continue;
        std::vector<double> values;
        const auto fields = split_csv_fields(line);
        for (std::size_t f = 0; f < fields.size(); ++f) {
          const auto v = parse_number(fields[f]);
          if (!v) {
            out.problems.push_back(where(path, line_number) + "field " + std::to_string(f + 1) +
                                   " ('" + std::string(fields[f].substr(0, 20)) +
                                   "') is not a number");
            ok = false;
            break;
          }
          values.push_back(to_kpa(*v, o.units, o.scale, cell_area_m2));
        }
        if (!ok) break;
        grid_rows.push_back(std::move(values));
        grid_lines.push_back(line_number);
      }
      if (!ok) continue;  // the whole matrix is one frame: a bad line spoils it
      const int rows = o.rows > 0 ? o.rows : static_cast<int>(grid_rows.size());
      const int cols =
          o.cols > 0 ? o.cols : (grid_rows.empty() ? 0 : static_cast<int>(grid_rows[0].size()));
      if (rows == 0 || cols == 0 || static_cast<int>(grid_rows.size()) < rows) {
        out.problems.push_back(where(path, line_number) + "has " +
                               std::to_string(grid_rows.size()) + " rows, needs " +
                               std::to_string(rows));
        continue;
      }
      if (out.rows == 0) out.rows = rows, out.cols = cols;
      if (rows != out.rows || cols != out.cols) {
        // The line where the grids part: the first row too many, the end, or the first row.
        const std::size_t at = rows > out.rows   ? grid_lines[static_cast<std::size_t>(out.rows)]
                               : rows < out.rows ? line_number
                                                 : grid_lines[0];
        out.problems.push_back(where(path, at) + "grid is " + std::to_string(rows) + " x " +
                               std::to_string(cols) + ", the first file's is " +
                               std::to_string(out.rows) + " x " + std::to_string(out.cols));
        continue;
      }
      std::vector<double> frame(static_cast<std::size_t>(rows * cols));
      for (int r = 0; r < rows && ok; ++r) {
        const std::size_t have = grid_rows[static_cast<std::size_t>(r)].size();
        // Without --cols every row must be as wide as the first: a ragged grid is no grid.
        if (static_cast<int>(have) < cols || (o.cols == 0 && static_cast<int>(have) != cols)) {
          out.problems.push_back(where(path, grid_lines[static_cast<std::size_t>(r)]) + "row has " +
                                 std::to_string(have) + " fields, needs " + std::to_string(cols));
          ok = false;
          break;
        }
        for (int c = 0; c < cols; ++c) {
          frame[cell_index(o, rows, cols, r, c)] =
              grid_rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
        }
      }
      if (!ok) continue;
      out.t_ms.push_back(static_cast<double>(out.pressure_kpa.size()) * o.period_ms);
      out.pressure_kpa.push_back(std::move(frame));
    }
  }
  return out;
}

}  // namespace seat_agent
