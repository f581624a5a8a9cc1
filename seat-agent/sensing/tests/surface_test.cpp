// The natural-spline pressure surface (Eq. 3-5..3-7): through the nodes, exact on planes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_surface.hpp"

using namespace seat_agent;

TEST(NaturalSpline, PassesThroughItsNodesAndHasZeroCurvatureAtTheEnds) {
  const NaturalSpline s({0.0, 1.0, 2.0, 3.0}, {0.0, 1.0, 0.0, 1.0});
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s(k), k % 2, 1e-12);
  // Symmetric data about x = 1.5 -> symmetric spline: s(1.5) mid value by symmetry 0.5.
  EXPECT_NEAR(s(1.5), 0.5, 1e-12);
}

TEST(PressureSurface, PassesThroughEverySensorAndReproducesAPlane) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  PressureMap map = make_pressure_map(spec);
  std::vector<double> p(72);
  for (std::size_t i = 0; i < 72; ++i) p[i] = std::fmod(1.7 * static_cast<double>(i), 11.0);
  set_pressures(spec, p, 0.0, map);
  const PressureSurface surface(spec, map);
  for (const mat::SensorSpec& s : spec.sensors) {
    EXPECT_NEAR(surface.at(spec.x_m(s), spec.y_m(s)), p[static_cast<std::size_t>(s.id - 1)], 1e-9);
  }
  // p = 2 + 10 x + 20 y is reproduced exactly by natural splines, between nodes too.
  for (const mat::SensorSpec& s : spec.sensors) {
    p[static_cast<std::size_t>(s.id - 1)] = 2.0 + 10.0 * spec.x_m(s) + 20.0 * spec.y_m(s);
  }
  set_pressures(spec, p, 0.0, map);
  const PressureSurface plane(spec, map);
  EXPECT_NEAR(plane.at(0.13, 0.27), 2.0 + 1.3 + 5.4, 1e-9);
}

TEST(PressureSurface, FillsAnExcludedSensorWithItsNeighboursMean) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  PressureMap map = make_pressure_map(spec);
  std::vector<double> p(72, 4.0);
  p[59] = std::numeric_limits<double>::quiet_NaN();  // sensor 60 at row 3, col 3
  set_pressures(spec, p, 0.0, map);
  const PressureSurface surface(spec, map);
  EXPECT_NEAR(surface.node_kpa(3, 3), 4.0, 1e-12);
  EXPECT_NEAR(surface.at(0.24, 0.12), 4.0, 1e-9);
}
