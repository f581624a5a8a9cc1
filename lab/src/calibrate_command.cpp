// seat-lab calibrate RIG-RECORDING...: fit a calibration set (normalization gains at the
// recordings' known loads, Eq. 4-3/4-4, N_i = F / curve_i(G_i)) from recordings of the rig, and
// save it in the calibration-set file format (docs/sensing.md).
// Known load per recording: --loads F1,F2,... in file order, else "load_n=F" in the header's
// source field (seat-lab rig writes it).
// Given CSV grids of raw counts instead, it calibrates each cell of any grid mat
// (calibrate_grid.hpp).
//
//   seat-lab calibrate rig-0.5.jsonl rig-1.57.jsonl rig-5.jsonl --out cal.json [--json]
//   seat-lab calibrate grids/*.csv --loads-from-name '_([0-9.]+)pa' --out grid-cal.json
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibrate_grid.hpp"
#include "commands.hpp"
#include "maintenance/maintenance.hpp"
#include "recording/files.hpp"
#include "recording/recording.hpp"
#include "sensing_input.hpp"

namespace lab {

std::pair<CLI::App*, Run> add_calibrate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "calibrate", "fit a calibration set from rig recordings, or a grid mat's from CSV grids");
  struct Options {
    std::vector<std::string> files;
    std::vector<double> loads;
    std::string out, base, mat, id = "calibrated from rig recordings";
    std::string format = "auto";
    int skip = 0;
    bool json = false;
    GridCalibrateOptions grid;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("files", o->files, "rig recordings or CSV grids, one per known load")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--loads", o->loads,
                  "known load per file: N for recordings (default: header load_n=), "
                  "--unit for CSV grids")
      ->delimiter(',');
  cmd->add_option("--format", o->format, "auto | recording | csv")
      ->check(CLI::IsMember({"auto", "recording", "csv"}));
  add_grid_calibrate_options(*cmd, o->grid);
  cmd->add_option("--out", o->out, "calibration file to write");
  cmd->add_option("--base", o->base,
                  "calibration whose curves the gains belong to (default: thesis)");
  cmd->add_option("--mat", o->mat, "mat file (default: the thesis mat)");
  cmd->add_option("--id", o->id, "id of the new set");
  cmd->add_option("--skip-frames", o->skip, "frames to drop at the start of each recording");
  cmd->add_flag("--json", o->json, "print the maintenance record as JSON");
  return {
      cmd, [o]() {
        if (o->format == "csv" || (o->format == "auto" && !looks_like_recording(o->files[0]))) {
          return run_calibrate_grid(o->files, o->loads, o->grid, o->out, o->json);
        }
        const mat::MatSpec spec =
            o->mat.empty() ? mat::MatSpec::thesis() : mat::MatSpec::load(o->mat);
        const seat_agent::CalibrationSet base = o->base.empty()
                                                    ? seat_agent::CalibrationSet::from_mat(spec)
                                                    : seat_agent::load_calibration_file(o->base);
        if (!o->loads.empty() && o->loads.size() != o->files.size()) {
          throw std::runtime_error("--loads needs one value per file");
        }
        std::vector<seat_agent::LoadedFrames> recordings;
        for (std::size_t f = 0; f < o->files.size(); ++f) {
          seat_agent::RecordingReader in(o->files[f]);
          seat_agent::LoadedFrames rec;
          if (!o->loads.empty()) {
            rec.load_n = o->loads[f];
          } else {
            const std::string& src = in.header().source;
            const auto at = src.find("load_n=");
            if (at == std::string::npos) {
              throw std::runtime_error(o->files[f] +
                                       ": no load_n= in the header's source; use --loads");
            }
            rec.load_n = std::stod(src.substr(at + 7));
          }
          seat_agent::RecordedFrame frame;
          std::vector<double> g;
          int index = 0;
          while (in.next(frame)) {
            if (index++ < o->skip) continue;
            seat_agent::frame_conductance_us(frame.frame, base.sensor_count(), g);
            rec.conductance_us.push_back(g);
          }
          for (const auto& p : in.problems()) std::fprintf(stderr, "%s\n", p.c_str());
          recordings.push_back(std::move(rec));
        }
        seat_agent::MaintenanceRecord record;
        const seat_agent::CalibrationSet cal =
            seat_agent::fit_normalization(base, recordings, o->id, &record);
        cal.validate("calibrate", &spec);
        if (!o->out.empty()) seat_agent::save_calibration_file(o->out, cal);
        if (o->json) {
          std::cout << record.to_json_text() << "\n";
        } else {
          std::printf("%s\n", record.summary.c_str());
          std::printf("%4s %6s", "id", "curve");
          for (double lp : cal.load_points_n) std::printf("  N@%-6g", lp);
          std::printf("  pass\n");
          for (std::size_t i = 0; i < cal.sensor_count(); ++i) {
            std::printf("%4zu %6s", i + 1,
                        cal.curves[static_cast<std::size_t>(cal.curve_of_sensor[i])].name.c_str());
            for (std::size_t k = 0; k < cal.load_point_count(); ++k) {
              std::printf("  %8.4f", cal.gain(i, k));
            }
            std::printf("  %s\n", record.sensors[i].passed ? "ok" : record.sensors[i].note.c_str());
          }
        }
        if (!o->out.empty()) std::fprintf(stderr, "seat-lab calibrate: wrote %s\n", o->out.c_str());
        return record.passed ? 0 : 2;
      }};
}

}  // namespace lab
