// Maintenance procedures of the pressure mat (docs/sensing.md "Maintenance
// procedures"), as seat-side routines the hub triggers: preconditioning, r-point normalization
// (Eq. 4-3/4-4), recalibration of the reference sensors with curve re-assignment (Eq. 4-10) and an
// empty-seat zero check. Pure: no I/O, no clock of its own. Each procedure is a small state
// machine fed with board frames and the caller's monotonic time; it says which load the rig (or
// the empty seat) must apply now, and ends with a MaintenanceRecord value. The kinds and each
// procedure's options are in maintenance_options.hpp.
//
//   seat_agent::NormalizationProcedure proc(seat_agent::CalibrationSet::from_mat(spec), {});
//   while (!proc.done()) {
//     rig.apply(proc.request());                 // uniform load, one sensor, or nothing
//     proc.feed(rig.next_frame(), rig.time_ms());
//   }
//   const seat_agent::MaintenanceRecord& rec = proc.record();    // what, when, results, pass
//   seat_agent::CalibrationSet fitted = proc.calibration();      // the new gains
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "maintenance/maintenance_options.hpp"
#include "mat/mat_spec.hpp"
#include "sensing/calibration_set.hpp"

namespace seat_agent {

// What must press on the mat during the current phase.
struct RigRequest {
  enum class Mode : std::uint8_t {
    kNone,     // nothing on the seat (zero check, releases)
    kUniform,  // load_n on every sensor (the rig's plate / bladder)
    kSensor,   // load_n on sensor_id only (the linear actuator with the tissue analogue)
  };
  Mode mode = Mode::kNone;
  int sensor_id = 0;
  double load_n = 0;
  bool operator==(const RigRequest&) const = default;
};

struct SensorResult {
  int id = 0;
  bool passed = true;
  std::vector<double> values;  // meaning per kind, named in MaintenanceRecord::value_names
  std::string note;            // why it failed, or empty
};

// What a procedure found, on the seat. On the cabin network it travels as cabin::MaintenanceRecord
// (the IDL's message, bounded text) and the hub stores it as storage::StoredRecord.
struct MaintenanceRecord {
  MaintenanceKind kind = MaintenanceKind::kZeroCheck;
  double started_ms = 0;    // first frame fed
  double finished_ms = 0;   // last frame fed
  std::string inputs_json;  // the options, as a JSON object
  std::vector<std::string> value_names;
  std::vector<SensorResult> sensors;  // in sensor-ID order
  bool passed = false;
  std::string summary;       // one line for logs and the hub
  std::string details_json;  // kind-specific (fitted curves, gains, per-cycle data)
  double duration_ms() const { return finished_ms - started_ms; }
  // The whole record as one JSON object (kind, started_ms, finished_ms, duration_ms, inputs,
  // sensors [{id, passed, values {name: value}, note}], passed, summary, details).
  std::string to_json_text() const;
  // The same, at most max_bytes long and always valid JSON (the hub's details_json is bounded):
  // numbers rounded to 4 digits, then details dropped, then the passed sensors' values, then
  // everything per sensor but the failed ones' notes, then all but kind, times, pass and summary.
  // "truncated" says what went. "{}" if even that does not fit.
  std::string to_json_text_within(std::size_t max_bytes) const;
};

// Shared machinery: a list of phases, each a rig request held for settle_ms (frames ignored) then
// measure_ms (frames averaged per sensor, conductance in uS). Frames carrying fsr_adc use it.
class MaintenanceProcedure {
 public:
  virtual ~MaintenanceProcedure() = default;
  // The load to apply now (valid until done()).
  RigRequest request() const;
  // One board frame at t_ms (monotonic). Frames after done() are ignored.
  void feed(const firmware_bridge::BoardFrame& frame, double t_ms);
  bool done() const { return done_; }
  // Valid once done().
  const MaintenanceRecord& record() const { return record_; }
  // Total planned time (settle + measure over all phases), for the hub's progress display.
  double planned_ms() const;

 protected:
  struct Phase {
    RigRequest request;
    double settle_ms = 0;
    double measure_ms = 0;
  };
  struct PhaseData {
    std::vector<double> mean_us;  // per sensor
    int frames = 0;
  };
  MaintenanceProcedure(MaintenanceKind kind, std::size_t sensor_count);
  void add_phase(const Phase& phase) { phases_.push_back(phase); }
  // Called once with every phase's averages; fills record_ (sensors, passed, summary, details).
  virtual void finish(const std::vector<PhaseData>& data) = 0;
  MaintenanceRecord record_;
  std::size_t sensor_count_;

 private:
  std::vector<Phase> phases_;
  std::vector<PhaseData> data_;
  std::vector<double> sum_us_;
  std::vector<double> scratch_;
  std::size_t phase_ = 0;
  double phase_start_ms_ = -1;
  bool started_ = false;
  bool done_ = false;
};

// Load cycles between low_n and high_n (above the operational load, below F_max) on every
// sensor. The response (conductance) at high_n is taken each cycle; a sensor passes if the last
// cycle-to-cycle change is at most stable_change_percent and it responds at all.
// values: [response cycle 1..N (uS)..., last change %].
class PreconditioningProcedure : public MaintenanceProcedure {
 public:
  PreconditioningProcedure(std::size_t sensor_count, PreconditioningOptions options);

 private:
  void finish(const std::vector<PhaseData>& data) override;
  PreconditioningOptions options_;
};

// r-point normalization under a uniform reference load (Eq. 4-3/4-4, Table A-0-1 convention:
// corrected force = N_i(F) curve_i(G)). At each load point F_k the raw curve force f_ik of every
// sensor is averaged; N_ik = f_ref,k / f_ik with f_ref,k = F_k (reference kKnownLoad: the rig's
// load cell) or the mat's mean f_mean,k (kMatMean, the thesis's literal f_mean: only relative).
// A sensor fails if it is saturated, does not respond or its gain is outside [min_gain, max_gain].
// values: [gain at each load point..., deviation D_i % at each load point...] where
// D_ik = (f_ik - f_mean,k) / f_mean,k x 100.
class NormalizationProcedure : public MaintenanceProcedure {
 public:
  // base: the curves and assignment the gains belong to.
  NormalizationProcedure(CalibrationSet base, NormalizationOptions options);
  // Valid once done() and record().passed (otherwise the base, unchanged).
  const CalibrationSet& calibration() const { return result_; }

 private:
  void finish(const std::vector<PhaseData>& data) override;
  CalibrationSet base_;
  CalibrationSet result_;
  NormalizationOptions options_;
};

// Recalibration: (1) the linear actuator with the tissue analogue presses each curve's reference
// sensor at ramp_loads_n; F = a + bG + cG^2 + dG^3 is fitted by least squares (a = 0 as in
// Table 4-4 unless fit_intercept); points where the sensor no longer responds (saturation) are
// dropped. (2) uniform loads at assign_loads_n (plus the base's load points): each sensor gets the
// curve j minimising its deviation after normalization (Eq. 4-10): D_ij = max_k |q_k / q_mean - 1|
// with q_k = F_k / curve_j(G_ik), i.e. how far a constant gain misses, over the loads where the
// sensor is inside every curve's valid range. (3) gains at the base's load
// points for the assigned curves (as the normalization would give).
// Sensor values: [assigned curve index, D % of the assigned curve, previous curve index]; the
// reference sensors add [fit RMS error N, fit max error %]. A reference fit with fewer than 5
// points or a max relative error over max_fit_error_percent fails.
class RecalibrationProcedure : public MaintenanceProcedure {
 public:
  // reference_sensor_ids[j]: the sensor curve j of base is measured on (MatSpec curves'
  // reference_sensor_id; see reference_sensors()).
  RecalibrationProcedure(CalibrationSet base, std::vector<int> reference_sensor_ids,
                         RecalibrationOptions options);
  static std::vector<int> reference_sensors(const mat::MatSpec& spec);
  const CalibrationSet& calibration() const { return result_; }

 private:
  void finish(const std::vector<PhaseData>& data) override;
  CalibrationSet base_;
  CalibrationSet result_;
  std::vector<int> reference_ids_;
  RecalibrationOptions options_;
  std::vector<double> uniform_loads_;
};

// Empty seat: every sensor's mean conductance must stay below threshold_us (default 1 uS, about
// 10 ADC counts, ~0.03 N on the steepest curve); offenders are named. values: [mean uS, max uS].
class ZeroCheckProcedure : public MaintenanceProcedure {
 public:
  ZeroCheckProcedure(std::size_t sensor_count, ZeroCheckOptions options);

 private:
  void finish(const std::vector<PhaseData>& data) override;
  ZeroCheckOptions options_;
};

// Least-squares cubic F = a + bG + cG^2 + dG^3 (a = 0 unless fit_intercept) through (G, F)
// points; throws CalibrationError with fewer than 4 (3 without intercept) points.
CurveCalibration fit_cubic_curve(const std::vector<double>& conductance_us,
                                 const std::vector<double>& force_n, bool fit_intercept,
                                 const std::string& name, double max_force_n = 98.1);

// A calibration fitted from frames at known loads (seat-lab calibrate): per sensor, the mean
// conductance at each known uniform load. Gains at the given load points by the kKnownLoad rule.
struct LoadedFrames {
  double load_n = 0;                                // known load on every sensor
  std::vector<std::vector<double>> conductance_us;  // frames x sensors
};
CalibrationSet fit_normalization(const CalibrationSet& base,
                                 const std::vector<LoadedFrames>& recordings, const std::string& id,
                                 MaintenanceRecord* record = nullptr);

// The conductance a frame reports for each sensor (fsr_adc when present), uS; +inf -> NaN.
void frame_conductance_us(const firmware_bridge::BoardFrame& frame, std::size_t sensor_count,
                          std::vector<double>& out);

}  // namespace seat_agent
