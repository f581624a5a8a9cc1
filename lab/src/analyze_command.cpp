// seat-lab analyze FILE...: replay a recording (or CSV grids from other mats) through the
// sensing pipeline and print the metrics of every frame and a summary (docs/sensing.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "sensing/metrics.hpp"
#include "sensing_input.hpp"

namespace lab {
namespace {

struct AnalyzeOptions {
  std::vector<std::string> files;
  SensingInputOptions input;
  bool json = false, csv = false, summary_only = false;
};

constexpr const char* kRegionNames[] = {"A1", "A2", "A3", "A4", "A5"};

// The calibrated grid in the files' order, in the calibration's unit (null: no load read), and
// the cells flagged (GridCellFlag bits).
void add_grid_reading(const GridReading& reading, nlohmann::ordered_json& j) {
  const seat_agent::GridCalibration& cal = *reading.calibration;
  const seat_agent::CalibratedGrid& grid = *reading.grid;
  nlohmann::ordered_json pressure = nlohmann::ordered_json::array(),
                         mask = nlohmann::ordered_json::array();
  for (int row = 0; row < cal.rows; ++row) {
    nlohmann::ordered_json p_row = nlohmann::ordered_json::array(),
                           m_row = nlohmann::ordered_json::array();
    for (int col = 0; col < cal.cols; ++col) {
      const std::size_t k = static_cast<std::size_t>(row * cal.cols + col);
      if (std::isfinite(grid.load[k])) {
        p_row.push_back(grid.load[k]);
      } else {
        p_row.push_back(nullptr);
      }
      m_row.push_back(grid.flags[k]);
    }
    pressure.push_back(std::move(p_row));
    mask.push_back(std::move(m_row));
  }
  j["pressure_unit"] = cal.unit;
  j["pressure_grid"] = std::move(pressure);
  j["calibration_flags"] = {{"saturated", grid.saturated},     {"below_range", grid.below_range},
                            {"above_range", grid.above_range}, {"uncalibrated", grid.uncalibrated},
                            {"no_reading", grid.no_reading},   {"mask", std::move(mask)}};
}

nlohmann::ordered_json frame_json(const seat_agent::Metrics& m) {
  nlohmann::ordered_json j;
  j["t_ms"] = m.t_ms;
  j["has_contact"] = m.has_contact;
  j["active"] = m.active_count;
  j["contact_area_m2"] = m.contact_area_m2;
  j["total_force_n"] = m.total_force_n;
  j["peak_kpa"] = m.peak_kpa;
  j["peak_sensor_id"] = m.peak_sensor_id;
  j["mean_kpa"] = m.mean_kpa;
  j["sd_kpa"] = m.sd_kpa;
  j["cv_percent"] = m.cv_percent;
  j["brd_percent"] = m.brd_percent;
  j["ppi_kpa"] = m.ppi_kpa;
  j["dispersion_index_percent"] = m.dispersion_index_percent;
  j["cop_x_m"] = m.cop_x_m;
  j["cop_y_m"] = m.cop_y_m;
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    j["region_share"][kRegionNames[r]] = m.region_share[r];
  }
  j["zenk_distance"] = m.zenk.distance;
  j["mergl_distance"] = m.mergl.distance;
  j["excluded"] = m.excluded_count;
  j["saturated"] = m.saturated_count;
  j["creep_held"] = m.creep_held_count;
  return j;
}

struct Summary {
  std::size_t frames = 0, contact_frames = 0, inside_zenk = 0, inside_mergl = 0;
  double brd_sum = 0, brd_max = 0, peak_max = 0, mean_sum = 0, sd_sum = 0, zenk_sum = 0,
         mergl_sum = 0;
  seat_agent::RegionArray share_sum{};
  std::size_t max_excluded = 0, saturated_frames = 0;
  // Through a grid calibration: cells flagged, summed over frames.
  bool calibrated = false;
  std::size_t cells_saturated = 0, cells_below_range = 0, cells_above_range = 0,
              out_of_range_frames = 0;
  void add_reading(const GridReading& r) {
    calibrated = true;
    cells_saturated += static_cast<std::size_t>(r.grid->saturated);
    cells_below_range += static_cast<std::size_t>(r.grid->below_range);
    cells_above_range += static_cast<std::size_t>(r.grid->above_range);
    out_of_range_frames += r.grid->below_range + r.grid->above_range > 0;
  }
  void add(const seat_agent::Metrics& m) {
    ++frames;
    max_excluded = std::max(max_excluded, static_cast<std::size_t>(m.excluded_count));
    saturated_frames += m.saturated_count > 0;
    if (!m.has_contact) return;
    ++contact_frames;
    brd_sum += m.brd_percent;
    brd_max = std::max(brd_max, m.brd_percent);
    peak_max = std::max(peak_max, m.peak_kpa);
    mean_sum += m.mean_kpa;
    sd_sum += m.sd_kpa;
    zenk_sum += m.zenk.distance;
    mergl_sum += m.mergl.distance;
    inside_zenk += m.zenk.distance < 1e-9;
    inside_mergl += m.mergl.distance < 1e-9;
    for (std::size_t r = 0; r < mat::kRegionCount; ++r) share_sum[r] += m.region_share[r];
  }
};

nlohmann::ordered_json summary_json(const Summary& s, const seat_agent::MetricsAccumulator& acc,
                                    const InputSummary& input, const std::string& mat_name) {
  const double n = s.contact_frames > 0 ? static_cast<double>(s.contact_frames) : 1.0;
  nlohmann::ordered_json j;
  j["input"] = input.kind;
  j["mat"] = mat_name;
  j["frames"] = s.frames;
  j["bad_lines"] = input.problems.size();
  j["contact_frames"] = s.contact_frames;
  j["observed_s"] = acc.observed_seconds();
  j["brd_percent_mean"] = s.brd_sum / n;
  j["brd_percent_max"] = s.brd_max;
  j["peak_kpa_max"] = s.peak_max;
  j["mean_kpa_mean"] = s.mean_sum / n;
  j["sd_kpa_mean"] = s.sd_sum / n;
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    j["region_share_mean"][kRegionNames[r]] = s.share_sum[r] / n;
  }
  j["zenk_distance_mean"] = s.zenk_sum / n;
  j["mergl_distance_mean"] = s.mergl_sum / n;
  j["frames_inside_zenk"] = s.inside_zenk;
  j["frames_inside_mergl"] = s.inside_mergl;
  j["frames_with_saturation"] = s.saturated_frames;
  j["max_excluded_sensors"] = s.max_excluded;
  if (s.calibrated) {
    j["calibration_flags"] = {{"cells_saturated", s.cells_saturated},
                              {"cells_below_range", s.cells_below_range},
                              {"cells_above_range", s.cells_above_range},
                              {"frames_out_of_range", s.out_of_range_frames}};
  }
  for (std::size_t k = 0; k < seat_agent::kPressureThresholdsKpa.size(); ++k) {
    char key[16];
    std::snprintf(key, sizeof key, "%g", seat_agent::kPressureThresholdsKpa[k]);
    j["seconds_above_kpa"][key]["mat"] = acc.mat_seconds_above(k);
    for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
      j["seconds_above_kpa"][key][kRegionNames[r]] =
          acc.seconds_above(static_cast<mat::Region>(r), k);
    }
  }
  return j;
}

int run_analyze(const AnalyzeOptions& o) {
  Summary summary;
  seat_agent::MetricsAccumulator acc;
  std::string mat_name;
  if (o.csv && !o.summary_only) {
    std::printf(
        "t_ms,active,contact_area_m2,total_force_n,peak_kpa,mean_kpa,sd_kpa,cv_percent,"
        "brd_percent,ppi_kpa,dispersion_index_percent,cop_x_m,cop_y_m,share_a1,share_a2,"
        "share_a3,share_a4,share_a5,zenk_distance,mergl_distance,excluded,saturated,"
        "creep_held\n");
  } else if (!o.json && !o.summary_only) {
    std::printf("%10s %4s %7s %7s %6s %6s %7s %6s %6s %6s  %-29s %6s %6s %3s\n", "t_ms", "act",
                "peak", "mean", "sd", "cv%", "BRD%", "PPI", "DI%", "CoPy", "share A1 A2 A3 A4 A5",
                "Zenk", "Mergl", "exc");
  }
  const InputSummary input = for_each_map(
      o.files, o.input,
      [&](const mat::MatSpec& spec, const seat_agent::PressureMap& map,
          const seat_agent::SensingConfig& config, const GridReading* reading) {
        mat_name = spec.name;
        const seat_agent::Metrics m = seat_agent::compute_metrics(spec, config.metrics, map);
        summary.add(m);
        if (reading) summary.add_reading(*reading);
        acc.add(m);
        if (o.summary_only) return true;
        const auto& s = m.region_share;
        if (o.json) {
          nlohmann::ordered_json j = frame_json(m);
          if (reading) add_grid_reading(*reading, j);
          std::printf("%s\n", j.dump().c_str());
        } else if (o.csv) {
          std::printf(
              "%.3f,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
              "%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d\n",
              m.t_ms, m.active_count, m.contact_area_m2, m.total_force_n, m.peak_kpa, m.mean_kpa,
              m.sd_kpa, m.cv_percent, m.brd_percent, m.ppi_kpa, m.dispersion_index_percent,
              m.cop_x_m, m.cop_y_m, s[0], s[1], s[2], s[3], s[4], m.zenk.distance, m.mergl.distance,
              m.excluded_count, m.saturated_count, m.creep_held_count);
        } else {
          std::printf(
              "%10.1f %4d %7.2f %7.2f %6.2f %6.1f %7.2f %6.2f %6.1f %6.3f  %5.3f %5.3f "
              "%5.3f %5.3f %5.3f %6.3f %6.3f %3d\n",
              m.t_ms, m.active_count, m.peak_kpa, m.mean_kpa, m.sd_kpa, m.cv_percent, m.brd_percent,
              m.ppi_kpa, m.dispersion_index_percent, m.cop_y_m, s[0], s[1], s[2], s[3], s[4],
              m.zenk.distance, m.mergl.distance, m.excluded_count);
        }
        return true;
      });
  for (const std::string& problem : input.problems) std::fprintf(stderr, "%s\n", problem.c_str());
  const nlohmann::ordered_json j = summary_json(summary, acc, input, mat_name);
  if (o.json) {
    std::printf("%s\n", nlohmann::ordered_json{{"summary", j}}.dump().c_str());
  } else if (o.csv) {
    std::fprintf(stderr, "summary: %s\n", j.dump().c_str());
  } else {
    std::printf("\nsummary\n%s\n", j.dump(2).c_str());
  }
  return summary.frames > 0 ? 0 : 1;
}

}  // namespace

std::pair<CLI::App*, Run> add_analyze_command(CLI::App& app) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* command = app.add_subcommand(
      "analyze",
      "replay a recording or CSV grids through the sensing pipeline: metrics per "
      "frame and a summary");
  command->add_option("files", options->files, "recording (.jsonl) or CSV files")
      ->required()
      ->check(CLI::ExistingFile);
  add_sensing_input_options(*command, options->input);
  auto* json = command->add_flag("--json", options->json,
                                 "JSON Lines: one object per frame, "
                                 "then {\"summary\": ...}");
  command->add_flag("--csv", options->csv, "CSV table per frame (summary on stderr)")
      ->excludes(json);
  command->add_flag("--summary-only", options->summary_only, "print only the summary");
  return {command, [options] { return run_analyze(*options); }};
}

}  // namespace lab
