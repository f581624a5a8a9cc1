// The per-frame path (raw frame -> map -> metrics) allocates nothing: everything is sized in the
// constructor. Counted with a replaced global operator new in this test binary only.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_pipeline.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST(PerFramePath, ProcessingFramesAndComputingMetricsDoesNotAllocate) {
  seat_agent::PressurePipeline pipeline(mat::MatSpec::thesis());
  firmware_bridge::BoardFrame thesis;
  firmware_bridge::BoardFrame v1;
  std::array<std::uint16_t, 72> adc{};
  v1.fsr_adc = adc;
  const long before = g_allocations.load();
  ASSERT_GT(before, 0);  // the counter works: constructing the pipeline allocated
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < 72; ++i) {
      thesis.conductance_us[i] = static_cast<float>(50 + (k * 7 + i * 13) % 300);
      (*v1.fsr_adc)[i] = static_cast<std::uint16_t>((k * 5 + i * 11) % 1024);
    }
    const auto& a = pipeline.process(k % 2 ? thesis : v1, 40.0 * k);
    const seat_agent::Metrics m =
        seat_agent::compute_metrics(pipeline.spec(), pipeline.config().metrics, a);
    ASSERT_GE(m.valid_count, 0);
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
}
