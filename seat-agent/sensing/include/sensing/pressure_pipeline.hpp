// Raw board frame -> calibrated pressure map (thesis §3.2, §4.2), the seat agent's eyes:
//   divider (conductance and sensor voltage) -> fault detection (dead, shorted, stuck)
//   -> creep gate (Eq. 3-40, on the voltage) -> curve clamp + saturation flag (Table 4-4)
//   -> hysteresis term (Eq. 3-49, off by default) -> normalization gain N_i(F) (Eq. 4-3,
//   PCHIP in load) -> pressure = F / A_a (Eq. 3-12).
// Pure and allocation-free per frame: everything is sized in the constructor, errors are flags.
// Timestamps are double milliseconds on the caller's monotonic clock.
//
//   seat_agent::PressurePipeline pipeline(mat::MatSpec::thesis());   // thesis calibration
//   const seat_agent::PressureMap& map = pipeline.process(board_frame, t_ms);
//   seat_agent::Metrics m = seat_agent::compute_metrics(pipeline.spec(), config.metrics, map);
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "mat/mat_spec.hpp"
#include "sensing/calibration_set.hpp"
#include "sensing/pressure_map.hpp"
#include "sensing/sensing_config.hpp"

namespace seat_agent {

// Sensor voltage V_e (Eq. 3-44) of the thesis divider for a conductance: 5 V R_M G / (R_M G + 1).
double divider_volts_from_conductance_us(double conductance_us);
// V from a 10-bit reading: adc * 5 V / 1023.
double divider_volts_from_adc(std::uint16_t adc);

class PressurePipeline {
 public:
  // Throws CalibrationError / std::invalid_argument if calibration or config do not fit the mat.
  explicit PressurePipeline(mat::MatSpec spec, SensingConfig config = {});
  PressurePipeline(mat::MatSpec spec, CalibrationSet calibration, SensingConfig config);

  // Uses fsr_adc when present (v1), else conductance_us (thesis). The mat must have at most 72
  // sensors (BoardFrame size); sensor i reads index i.
  const PressureMap& process(const firmware_bridge::BoardFrame& frame, double t_ms);
  // Plain arrays, one value per sensor in ID order.
  const PressureMap& process_conductance(std::span<const float> conductance_us, double t_ms);
  const PressureMap& process_adc(std::span<const std::uint16_t> fsr_adc, double t_ms);

  // Forget all history (creep gate, fault timers), e.g. after a reconnect.
  void reset();

  const mat::MatSpec& spec() const { return spec_; }
  const CalibrationSet& calibration() const { return calibration_; }
  const SensingConfig& config() const { return config_; }
  const PressureMap& map() const { return map_; }

 private:
  struct SensorState {
    double accepted_conductance_us = 0;  // what the creep gate last let through
    double prev_volts = 0;
    double raw_bits_prev = -1;  // previous raw reading (count or uS) for the stuck test
    int same_frames = 0;
    double neighbour_activity_v = 0;
    double dead_since_ms = -1;  // < 0: not a dead candidate
  };
  const PressureMap& run(double t_ms);
  // Starts the frame at t_ms; a time reset (time went back, or a gap) drops the history. Returns
  // whether the previous frame still counts.
  bool begin_frame(double t_ms);
  void update_faults(std::size_t i, double t_ms, bool have_prev);
  // The creep gate's reference: a ring slot, kRingCapacity when there is none.
  std::size_t creep_reference(double t_ms) const;
  // Keeps this frame's readings for the next one (stuck test, creep ring).
  void end_frame(double t_ms);

  mat::MatSpec spec_;
  CalibrationSet calibration_;
  SensingConfig config_;
  PressureMap map_;
  std::size_t n_ = 0;
  std::size_t r_ = 0;
  std::vector<double> slopes_;  // [sensor][load point] PCHIP slopes of the gains
  std::vector<std::array<int, 8>> neighbours_;
  std::vector<int> neighbour_count_;
  std::vector<SensorState> state_;
  // This frame's inputs.
  std::vector<double> conductance_us_, volts_, raw_;
  std::vector<std::uint8_t> input_bad_;
  // Creep-gate history ring: ring_t_ms_[k], ring_v_[k * n + i]; capacity fixed.
  static constexpr std::size_t kRingCapacity = 64;
  std::vector<double> ring_t_ms_, ring_v_;
  std::size_t ring_head_ = 0, ring_size_ = 0;
  double last_t_ms_ = 0;
  bool have_last_ = false;
};

}  // namespace seat_agent
