// The pipeline's tunable numbers, each with its unit, default and where the default comes from
// (docs/sensing.md). Per-mat values that mat::MatSpec does not carry live here.
//
//   seat_agent::SensingConfig config;            // thesis defaults
//   config.creep.enabled = false;                // the accuracy benchmark compares off vs on
//   config.faults.stuck_min_frames = 200;
//   config.validate("my config");                // throws std::invalid_argument
#pragma once

#include <array>
#include <string>

namespace seat_agent {

// Thesis Eq. 3-40/3-41: a sensor-voltage change slower than threshold is creep; the previous
// value is kept. The rate is measured over window_ms (0: frame to frame, as literally written)
// because a 10-bit ADC step (4.9 mV) in one 112 Hz frame already reads 0.55 V/s.
struct CreepGateConfig {
  bool enabled = true;
  double threshold_v_per_s = 0.2;  // Eq. 3-40
  double window_ms = 250.0;        // project choice (docs/sensing.md)
  double max_gap_ms = 1000.0;      // a longer gap between frames restarts the gate
  // Creep is a small drift under a steady load (Table A-0-2: FSR time drift 4 %). A slow change
  // that takes the reading further than this from the held value is a real load change (a slow
  // lumbar inflation, a passenger settling) and is let through; 0 turns the bound off (the
  // thesis's literal gate, which would freeze the map during a slow inflation).
  double max_held_drift_fraction = 0.04;
  double held_drift_floor_v = 0.05;  // about 10 ADC counts: the bound never gets finer than this
};

// Table 4-4 cubics are only valid up to their first maximum: beyond it the conductance is clamped
// and the sensor flagged saturated. Independently, a force beyond the FSR's saturation pressure
// (Table 4-1: > 0.689 MPa) is flagged.
struct SaturationConfig {
  double saturation_pressure_kpa = 689.0;
};

// Thesis Eq. 3-49: H_h = b0 + b1 V + ... + b4 V^4 (N, V in volts), added to the curve force.
// The thesis prints no coefficients (they are [32]'s, for another circuit), so the default is
// off and all zeros; set them from a hysteresis test of this mat.
struct HysteresisConfig {
  bool enabled = false;
  std::array<double, 5> b_n{};  // N per V^k
};

// Sensor faults (docs/sensing.md "Faults"). Excluded sensors do not enter the metrics.
struct FaultConfig {
  // Shorted: a full-scale divider reading (+inf uS, ADC 1023) or a conductance at or above this,
  // in every frame it happens (a full-scale reading is no measurement).
  double shorted_conductance_us = 50'000.0;  // R_fsr <= 20 Ohm; ADC 1022 reads ~1e5 uS
  // Dead (open): conductance at or below open_conductance_us while at least
  // dead_min_loaded_neighbours of its 8 neighbours read at least loaded_conductance_us, for
  // dead_min_ms. Stays excluded until it reads above open again.
  double open_conductance_us = 0.05;  // below one ADC count (0.098 uS)
  double loaded_conductance_us = 10.0;
  int dead_min_loaded_neighbours = 2;
  double dead_min_ms = 2000.0;
  // Stuck: the identical non-zero raw reading for stuck_min_frames frames while its neighbours
  // moved: the sum over those frames of the largest neighbour voltage change is at least
  // stuck_min_neighbour_activity_v.
  int stuck_min_frames = 100;
  double stuck_min_neighbour_activity_v = 1.0;
};

struct MetricsConfig {
  // An element is active (Eq. 3-23) at or above this pressure: the FSR 402 force range starts at
  // 0.1 N (Table 4-1), 0.1 N / 1.69e-4 m^2 = 0.592 kPa.
  double active_threshold_kpa = 0.592;
  // Peak pressure index window: the peak element and its neighbours within this many places.
  int ppi_radius = 1;
};

struct SensingConfig {
  CreepGateConfig creep;
  SaturationConfig saturation;
  HysteresisConfig hysteresis;
  FaultConfig faults;
  MetricsConfig metrics;
  // Throws std::invalid_argument naming origin and the field.
  void validate(const std::string& origin) const;
};

}  // namespace seat_agent
