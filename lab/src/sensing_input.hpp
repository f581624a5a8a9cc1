// Input side of seat-lab analyze / render: a recording (JSON Lines, replayed through the
// pressure pipeline) or CSV grids from other mats (straight to pressure), with the CLI options
// that describe them. Frames are streamed to a callback, so long recordings need no memory.
//
//   lab::SensingInputOptions in;
//   lab::add_sensing_input_options(*command, in);
//   lab::for_each_map(files, in, [&](const mat::MatSpec& spec, const seat_agent::PressureMap& m,
//                                    const seat_agent::SensingConfig& c) { ...; return true; });
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/grid_calibration.hpp"
#include "sensing/pressure_map.hpp"
#include "sensing/sensing_config.hpp"

namespace lab {

struct SensingInputOptions {
  std::string mat_path;          // --mat: mat JSON; default thesis (recordings) or a generated grid
  std::string calibration_path;  // --calibration: calibration set (recordings) or grid calibration
                                 // (CSV grids of raw counts)
  bool no_creep = false;
  std::string format = "auto";  // auto | recording | csv
  std::string layout = "line";  // CSV: line | matrix
  std::string columns;          // CSV line layout: "A:B", 1-based inclusive
  int rows = 0, cols = 0;
  std::string units = "counts";
  double scale = 1.0;
  double pitch_m = 0.01;  // generated grid mat pitch (both directions) unless --pitch-*
  double pitch_along_m = 0, pitch_across_m = 0;
  double period_ms = 100.0;
  bool bottom_first = false;
};

void add_sensing_input_options(CLI::App& command, SensingInputOptions& options);

// True when the file's first non-blank character is '{' (a recording, not CSV).
bool looks_like_recording(const std::string& path);

struct InputSummary {
  std::string kind;  // "recording" or "csv"
  std::size_t frames = 0;
  std::vector<std::string> problems;  // "FILE:LINE: what", skipped
};

// A CSV frame read through a grid calibration: loads and flags per cell in the files' order
// (row 0 = the first line), in the calibration's unit.
struct GridReading {
  const seat_agent::GridCalibration* calibration = nullptr;
  const seat_agent::CalibratedGrid* grid = nullptr;
};

// Calls on_map for every frame in order until it returns false; reading is null unless the frame
// went through a grid calibration. Throws on unusable input.
using MapCallback =
    std::function<bool(const mat::MatSpec&, const seat_agent::PressureMap&,
                       const seat_agent::SensingConfig&, const GridReading* reading)>;
InputSummary for_each_map(const std::vector<std::string>& files, const SensingInputOptions& options,
                          const MapCallback& on_map);

}  // namespace lab
