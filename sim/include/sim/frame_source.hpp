// Where a simulated board's readings come from. PatternSource streams a fixed or file-given
// pattern of conductances; its air-springs follow the valves and compressor with a first-order
// stand-in so commands have a visible effect. (The seat physics model replaces it.)
//
//   auto source = sim::PatternSource::fixed();
//   auto source = sim::PatternSource::from_file("pattern.csv");  // throws with FILE:LINE
//   RawSample s = source->sample(now_ms, board.actuators());
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/board_firmware.hpp"

namespace sim {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual RawSample sample(std::uint32_t now_ms, const ActuatorState& actuators) = 0;
};

// One line of a pattern: 72 conductances (uS, sensor ID order), cabin pressure, supply.
struct PatternRow {
  std::array<double, firmware_bridge::kFsrCount> conductance_us{};
  double cabin_kpa = 101.325;
  double supply_volts = 20.0;
};

class PatternSource final : public FrameSource {
 public:
  // A centred back imprint, the same every frame but for a slow +-3 % breathing.
  static std::unique_ptr<PatternSource> fixed();
  // CSV: one row per frame, cycled; '#' starts a comment. Each row: 72 conductances in uS,
  // optionally followed by cabin pressure (kPa absolute) and supply voltage (V).
  // Throws std::runtime_error("FILE:LINE: ...") on a malformed file.
  static std::unique_ptr<PatternSource> from_file(const std::string& path);

  explicit PatternSource(std::vector<PatternRow> rows, bool breathing);
  RawSample sample(std::uint32_t now_ms, const ActuatorState& actuators) override;

  double air_spring_gauge_kpa(int index) const { return gauge_kpa_[index]; }

 private:
  std::vector<PatternRow> rows_;
  bool breathing_;
  std::size_t next_row_ = 0;
  std::array<double, 2> gauge_kpa_{};
  std::uint32_t last_ms_ = 0;
  bool started_ = false;
};

}  // namespace sim
