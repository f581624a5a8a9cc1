// Dead, shorted and stuck sensors: detected with the documented thresholds, excluded from the
// map and the metrics, narrated as timelines with time passed in.
#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_pipeline.hpp"

using namespace seat_agent;

namespace {

constexpr std::size_t kN = 72;
// Sensor 60 sits at row 3, col 3 (inside A5) with 8 neighbours.
constexpr std::size_t kProbe = 59;

std::vector<float> loaded_frame(float conductance_us = 100.0f) {
  return std::vector<float>(kN, conductance_us);
}

}  // namespace

TEST(DeadSensor, OpenWhileNeighboursAreLoadedIsExcludedAfterTwoSeconds) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  std::vector<float> frame = loaded_frame();
  frame[kProbe] = 0.0f;
  // Frames every 100 ms; dead_min_ms = 2000: candidate from t = 0, dead from t = 2000.
  for (int k = 0; k < 20; ++k) {
    const PressureMap& map = pipeline.process_conductance(frame, 100.0 * k);
    ASSERT_FALSE(map.flags[kProbe] & kFlagDead) << "t " << 100 * k;
  }
  const PressureMap& map = pipeline.process_conductance(frame, 2000.0);
  EXPECT_TRUE(map.flags[kProbe] & kFlagDead);
  EXPECT_FALSE(map.valid(kProbe));
  EXPECT_TRUE(std::isnan(map.pressure_kpa[kProbe]));
  const Metrics m = compute_metrics(pipeline.spec(), pipeline.config().metrics, map);
  EXPECT_EQ(m.valid_count, 71);
  EXPECT_EQ(m.excluded_count, 1);
  // It reads again: back at once.
  frame[kProbe] = 100.0f;
  EXPECT_TRUE(pipeline.process_conductance(frame, 2100.0).valid(kProbe));
}

TEST(DeadSensor, AnEmptySeatReadingZeroEverywhereFlagsNothing) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  const std::vector<float> frame(kN, 0.0f);
  for (int k = 0; k <= 50; ++k) {
    ASSERT_EQ(pipeline.process_conductance(frame, 100.0 * k).excluded_count, 0);
  }
}

TEST(ShortedSensor, FullScaleReadingsAreExcludedInTheFrameTheyHappen) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  std::vector<float> frame = loaded_frame();
  frame[kProbe] = std::numeric_limits<float>::infinity();  // thesis frame: divider at 5 V
  const PressureMap& map = pipeline.process_conductance(frame, 0.0);
  EXPECT_TRUE(map.flags[kProbe] & kFlagShorted);
  EXPECT_EQ(map.excluded_count, 1);
  // v1 counts: 1023 is full scale.
  std::array<std::uint16_t, kN> adc{};
  adc.fill(500);
  adc[3] = 1023;
  EXPECT_TRUE(pipeline.process_adc(adc, 40.0).flags[3] & kFlagShorted);
}

TEST(StuckSensor, IdenticalReadingWhileNeighboursMoveIsExcludedAfterStuckMinFrames) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  // Neighbours alternate 100 / 200 uS (2.5 V / 3.33 V: 0.83 V per frame), the probe stays at
  // exactly 150 uS. Stuck when 100 identical readings are seen (frame index 99) and neighbour
  // activity >= 1 V (reached by frame 2).
  for (int k = 0; k < 100; ++k) {
    std::vector<float> frame = loaded_frame(k % 2 == 0 ? 100.0f : 200.0f);
    frame[kProbe] = 150.0f;
    const PressureMap& map = pipeline.process_conductance(frame, 40.0 * k);
    if (k < 99) {
      ASSERT_FALSE(map.flags[kProbe] & kFlagStuck) << "frame " << k;
    } else {
      EXPECT_TRUE(map.flags[kProbe] & kFlagStuck);
      EXPECT_FALSE(map.valid(kProbe));
    }
  }
  // A changed reading clears it.
  std::vector<float> frame = loaded_frame();
  frame[kProbe] = 151.0f;
  EXPECT_TRUE(pipeline.process_conductance(frame, 4000.0).valid(kProbe));
}

TEST(StuckSensor, AStillMatIsNotStuck) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  const std::vector<float> frame = loaded_frame();
  for (int k = 0; k < 300; ++k) {
    ASSERT_EQ(pipeline.process_conductance(frame, 40.0 * k).excluded_count, 0) << "frame " << k;
  }
}
