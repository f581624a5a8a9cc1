// The maintenance procedures as values: which one, and each one's options. The agent's
// configuration holds the options and its control requests name a kind; neither needs the
// procedures themselves (maintenance.hpp), whose fitting code is the costly part to compile.
//
//   seat_agent::ZeroCheckOptions zero{.settle_ms = 100, .measure_ms = 400};
//   std::string name = seat_agent::to_string(seat_agent::MaintenanceKind::kZeroCheck);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace seat_agent {

enum class MaintenanceKind : std::uint8_t {
  kPreconditioning,
  kNormalization,
  kRecalibration,
  kZeroCheck
};
// The cabin network's names (the IDL's MAINT_* without the prefix), used in records, logs and
// on every command line: "precondition", "normalize", "recalibrate", "zero_check".
const char* to_string(MaintenanceKind kind);

// PreconditioningProcedure's (maintenance.hpp, which says what each option does to it).
struct PreconditioningOptions {
  int cycles = 6;
  double low_n = 0.2;
  double high_n = 8.0;  // passengers load a sensor with <= ~5 N; F_max = 98.1 N
  double hold_ms = 2000;
  double settle_ms = 600;
  double stable_change_percent = 5.0;
  double min_response_us = 1.0;
};

// NormalizationProcedure's.
struct NormalizationOptions {
  enum class Reference : std::uint8_t { kKnownLoad, kMatMean };
  std::vector<double> load_points_n{0.5, 1.57, 5.0};
  Reference reference = Reference::kKnownLoad;
  double settle_ms = 1000;
  double measure_ms = 1000;
  double min_gain = 0.1, max_gain = 10.0;
  std::string id = "normalized";
};

// RecalibrationProcedure's.
struct RecalibrationOptions {
  std::vector<double> ramp_loads_n{0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0,  2.5,
                                   3.0, 4.0,  5.0, 6.0,  7.0, 8.0, 10.0, 12.5};
  std::vector<double> assign_loads_n{0.25, 0.5, 1.0, 2.0, 3.0, 5.0};
  double settle_ms = 600;
  double measure_ms = 600;
  bool fit_intercept = false;
  // A sensor keeps its current curve if that curve's D is within this of the best (some Table 4-4
  // curves have nearly the same shape, e.g. F1 / F7 / F6 below ~5 N: D differs by < 1 %).
  double keep_margin_percent = 1.0;
  double max_fit_error_percent = 15.0;
  // A ramp point counts only if the conductance rose at least this fraction over the previous
  // point (beyond the curve's end the polymer barely responds).
  double min_rise_fraction = 0.01;
  std::string id = "recalibrated";
};

// ZeroCheckProcedure's.
struct ZeroCheckOptions {
  double settle_ms = 500;
  double measure_ms = 2000;
  double threshold_us = 1.0;
};

}  // namespace seat_agent
