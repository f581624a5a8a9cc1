// A FrameSource backed by the seat physics: each sample() steps the SeatModel from the last call
// to now_ms with the actuators the boards are driving, then reads the sensors. It is what
// seat-board-sim streams by default.
//
//   sim::SeatSource source(sim::SeatConfig{}, /*seed=*/1);
//   source.model().schedule(sim::SeatScenario::load("seat.scn"));
//   sim::RawSample s = source.sample(now_ms, board.actuators());
#pragma once

#include <cstdint>

#include "sim/frame_source.hpp"
#include "sim/seat_model.hpp"

namespace sim {

class SeatSource final : public FrameSource {
 public:
  SeatSource(SeatConfig config, std::uint64_t seed);
  RawSample sample(std::uint32_t now_ms, const ActuatorState& actuators) override;
  SeatModel& model() { return model_; }

  // Long gaps are split into steps of at most this (the pneumatics and the sensors' dynamics).
  static constexpr double kMaxStepS = 0.05;

 private:
  SeatModel model_;
  std::uint32_t last_ms_ = 0;
  bool started_ = false;
};

}  // namespace sim
