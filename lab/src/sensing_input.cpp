#include "sensing_input.hpp"

#include <fstream>
#include <stdexcept>

#include "recording/csv_grid.hpp"
#include "recording/files.hpp"
#include "recording/grid_calibration_file.hpp"
#include "recording/recording.hpp"
#include "sensing/grid_mat.hpp"
#include "sensing/pressure_pipeline.hpp"

namespace lab {

bool looks_like_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  char c = 0;
  while (in.get(c)) {
    if (c != ' ' && c != '\n' && c != '\r' && c != '\t') return c == '{';
  }
  return false;
}

void add_sensing_input_options(CLI::App& command, SensingInputOptions& o) {
  command.add_option("--mat", o.mat_path,
                     "mat file (config/mats/*.json); default: the thesis mat "
                     "for recordings, a generated grid for CSV");
  command.add_option("--calibration", o.calibration_path,
                     "calibration-set file (recordings) or grid-calibration file (CSV counts, "
                     "seat-lab calibrate)");
  command.add_flag("--no-creep", o.no_creep, "switch the creep gate (Eq. 3-40) off");
  command.add_option("--format", o.format, "auto | recording | csv")
      ->check(CLI::IsMember({"auto", "recording", "csv"}));
  command.add_option("--layout", o.layout, "CSV: line (one frame per line) | matrix (per file)")
      ->check(CLI::IsMember({"line", "matrix"}));
  command.add_option("--columns", o.columns, "CSV line layout: fields A:B (1-based, inclusive)");
  command.add_option("--rows", o.rows, "CSV grid rows");
  command.add_option("--cols", o.cols, "CSV grid columns");
  command.add_option("--units", o.units, "CSV values: counts | kPa | Pa | psi | mmHg | N")
      ->check(CLI::IsMember({"counts", "kPa", "Pa", "psi", "mmHg", "N"}));
  command.add_option("--scale", o.scale, "CSV: value x scale is in --units");
  command.add_option("--pitch-m", o.pitch_m, "generated grid mat: sensor pitch in metres");
  command.add_option("--pitch-along-m", o.pitch_along_m, "generated grid: pitch along the rows");
  command.add_option("--pitch-across-m", o.pitch_across_m, "generated grid: pitch across");
  command.add_option("--period-ms", o.period_ms, "CSV: time between frames");
  command.add_flag("--bottom-first", o.bottom_first, "CSV: the first row read is the bottom row");
}

InputSummary for_each_map(const std::vector<std::string>& files, const SensingInputOptions& o,
                          const MapCallback& on_map) {
  if (files.empty()) throw std::runtime_error("no input file");
  seat_agent::SensingConfig config;
  config.creep.enabled = !o.no_creep;
  InputSummary summary;
  const bool recording =
      o.format == "recording" || (o.format == "auto" && looks_like_recording(files[0]));
  if (recording) {
    summary.kind = "recording";
    const mat::MatSpec spec =
        o.mat_path.empty() ? mat::MatSpec::thesis() : mat::MatSpec::load(o.mat_path);
    seat_agent::CalibrationSet cal = o.calibration_path.empty()
                                         ? seat_agent::CalibrationSet::from_mat(spec)
                                         : seat_agent::load_calibration_file(o.calibration_path);
    seat_agent::PressurePipeline pipeline(spec, std::move(cal), config);
    for (const std::string& path : files) {
      seat_agent::RecordingReader reader(path);
      seat_agent::RecordedFrame frame;
      bool more = true;
      while (more && reader.next(frame)) {
        ++summary.frames;
        more = on_map(pipeline.spec(), pipeline.process(frame.frame, frame.t_ms), pipeline.config(),
                      nullptr);
      }
      summary.problems.insert(summary.problems.end(), reader.problems().begin(),
                              reader.problems().end());
      if (!more) break;
    }
    return summary;
  }
  summary.kind = "csv";
  seat_agent::CsvOptions csv;
  csv.layout = *seat_agent::parse_csv_layout(o.layout);
  if (!o.columns.empty()) {
    const auto colon = o.columns.find(':');
    try {
      csv.first_column = std::stoi(o.columns.substr(0, colon));
      csv.last_column =
          colon == std::string::npos ? csv.first_column : std::stoi(o.columns.substr(colon + 1));
    } catch (const std::exception&) {
      throw std::runtime_error("--columns: expected A:B, got '" + o.columns + "'");
    }
  }
  csv.rows = o.rows;
  csv.cols = o.cols;
  csv.units = *seat_agent::parse_pressure_unit(o.units);
  csv.scale = o.scale;
  if (!o.calibration_path.empty() &&
      (csv.units != seat_agent::PressureUnit::kCounts || o.scale != 1)) {
    throw std::runtime_error("--calibration reads raw counts: drop --units and --scale");
  }
  csv.period_ms = o.period_ms;
  csv.bottom_first = o.bottom_first;
  std::optional<mat::MatSpec> given;
  if (!o.mat_path.empty()) given = mat::MatSpec::load(o.mat_path);
  const double area = given ? given->active_area_m2
                            : (o.pitch_along_m > 0 ? o.pitch_along_m : o.pitch_m) *
                                  (o.pitch_across_m > 0 ? o.pitch_across_m : o.pitch_m);
  const seat_agent::CsvFrames frames = seat_agent::read_csv_grids(files, csv, area);
  summary.problems = frames.problems;
  if (frames.pressure_kpa.empty()) return summary;
  const mat::MatSpec spec =
      given ? *given
            : seat_agent::make_grid_mat(
                  frames.rows, frames.cols, o.pitch_along_m > 0 ? o.pitch_along_m : o.pitch_m,
                  o.pitch_across_m > 0 ? o.pitch_across_m : o.pitch_m,
                  "grid " + std::to_string(frames.rows) + "x" + std::to_string(frames.cols));
  if (spec.rows != frames.rows || spec.cols != frames.cols) {
    throw std::runtime_error("mat '" + spec.name + "' is " + std::to_string(spec.rows) + " x " +
                             std::to_string(spec.cols) + " but the CSV grid is " +
                             std::to_string(frames.rows) + " x " + std::to_string(frames.cols));
  }
  std::optional<seat_agent::GridCalibration> grid_cal;
  if (!o.calibration_path.empty()) {
    grid_cal = seat_agent::load_grid_calibration_file(o.calibration_path);
    if (grid_cal->rows != frames.rows || grid_cal->cols != frames.cols) {
      throw std::runtime_error(o.calibration_path + ": calibrates a " +
                               std::to_string(grid_cal->rows) + " x " +
                               std::to_string(grid_cal->cols) + " grid, the CSV grid is " +
                               std::to_string(frames.rows) + " x " + std::to_string(frames.cols));
    }
  }
  const auto cal_unit = grid_cal ? seat_agent::parse_pressure_unit(grid_cal->unit)
                                 : std::optional<seat_agent::PressureUnit>{};
  if (grid_cal && !cal_unit) {
    throw std::runtime_error(o.calibration_path + ": unit '" + grid_cal->unit +
                             "' is not one of kPa, Pa, psi, mmHg, N");
  }
  seat_agent::PressureMap map = seat_agent::make_pressure_map(spec);
  std::vector<double> by_sensor(spec.sensor_count(), std::numeric_limits<double>::quiet_NaN());
  std::vector<double> counts(static_cast<std::size_t>(frames.rows * frames.cols));
  seat_agent::CalibratedGrid calibrated;
  // The grid calibration is in the files' order (row 0 = the first line); frames are in the
  // mat's (row 0 = bottom).
  auto file_cell = [&](int row, int col) {
    const int file_row = o.bottom_first ? row : spec.rows - 1 - row;
    return static_cast<std::size_t>(file_row * spec.cols + col);
  };
  for (std::size_t k = 0; k < frames.pressure_kpa.size(); ++k) {
    const std::vector<double>& frame = frames.pressure_kpa[k];
    if (grid_cal) {
      for (int row = 0; row < spec.rows; ++row) {
        for (int col = 0; col < spec.cols; ++col) {
          counts[file_cell(row, col)] = frame[static_cast<std::size_t>(row * spec.cols + col)];
        }
      }
      seat_agent::apply_grid_calibration(*grid_cal, counts, calibrated);
    }
    for (int row = 0; row < spec.rows; ++row) {
      for (int col = 0; col < spec.cols; ++col) {
        const int id = spec.sensor_id_at(row, col);
        if (id == 0) continue;
        by_sensor[static_cast<std::size_t>(id - 1)] =
            grid_cal
                ? seat_agent::to_kpa(calibrated.load[file_cell(row, col)], *cal_unit, 1.0, area)
                : frame[static_cast<std::size_t>(row * spec.cols + col)];
      }
    }
    seat_agent::set_pressures(spec, by_sensor, frames.t_ms[k], map);
    if (grid_cal) {
      for (int row = 0; row < spec.rows; ++row) {
        for (int col = 0; col < spec.cols; ++col) {
          const int id = spec.sensor_id_at(row, col);
          if (id != 0 && (calibrated.flags[file_cell(row, col)] & seat_agent::kCellSaturated)) {
            map.flags[static_cast<std::size_t>(id - 1)] |= seat_agent::kFlagSaturated;
            ++map.saturated_count;
          }
        }
      }
    }
    const GridReading reading{grid_cal ? &*grid_cal : nullptr, &calibrated};
    ++summary.frames;
    if (!on_map(spec, map, config, grid_cal ? &reading : nullptr)) break;
  }
  return summary;
}

}  // namespace lab
