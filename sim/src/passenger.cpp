#include "sim/passenger.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Anthropometric anchors at the 5th, 50th and 95th percentile, interpolated linearly in the
// normal z-score between them (and extrapolated beyond).
struct Anchor {
  double p05, p50, p95;
};

// Thesis Table A-0-5 (American male [45]), whole body = trunk + 2 x each limb segment:
// 5th 68.60 kg, 50th 86.19 kg (head 4440 g: the OCR's "440" repaired so the printed total 62320 g
// holds), 95th 101.83 kg (Table A-0-6's total). Shares follow from the same table.
constexpr Anchor kMaleMassKg{68.60, 86.19, 101.83};
constexpr Anchor kMaleShareUpper{28.810 / 68.60, 36.650 / 86.19, 42.580 / 101.83};
constexpr Anchor kMaleShareLumbar{14.730 / 68.60, 18.760 / 86.19, 22.770 / 101.83};
constexpr Anchor kMaleShareThigh{16.740 / 68.60, 20.680 / 86.19, 24.600 / 101.83};
// Not in the thesis: civil anthropometry (ANSUR II order of magnitude), docs/simulator.md.
constexpr Anchor kMaleStatureM{1.647, 1.756, 1.867};
constexpr Anchor kFemaleMassKg{49.6, 62.0, 79.0};
constexpr Anchor kFemaleStatureM{1.520, 1.625, 1.730};
// Thesis Table 3-4 as repaired by Table A-0-6 (upper back 41.81 %, so the shares sum to 1).
constexpr double kTableShareUpper = 0.4181, kTableShareLumbar = 0.2236, kTableShareThigh = 0.2416;
// Thesis Table 3-3 link lengths, taken as the 95th-percentile male's (the thesis's Table 3-4
// source) and scaled by stature.
constexpr double kTableLumbarLinkM = 0.297, kTableUpperBackLinkM = 0.394;
constexpr double kTableStatureM = 1.867;
// Lumbar hollow depth (invented within the 1.5..4 cm range of seated lordosis): deeper in women,
// a little shallower in larger men.
constexpr Anchor kMaleLumbarDepthM{0.028, 0.025, 0.022};
constexpr Anchor kFemaleLumbarDepthM{0.034, 0.032, 0.030};

constexpr double kZ95 = 1.6448536269514722;
constexpr double kGrooveWidthM = 0.025;
// Drop of the thoracic curve 3 % of stature either side of its apex.
constexpr double kKyphosisDropM = 0.013;

double z_score(double percentile) {
  // Inverse of the normal CDF by bisection (construction only, 80 halvings).
  const double target = percentile / 100.0;
  double lo = -6.0;
  double hi = 6.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double cdf = 0.5 * std::erfc(-mid / std::numbers::sqrt2);
    (cdf < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double at(const Anchor& a, double z) {
  if (z < 0) return a.p50 + (a.p50 - a.p05) * z / kZ95;
  return a.p50 + (a.p95 - a.p50) * z / kZ95;
}

// Natural cubic spline through (x, y) (thesis §3.1 models contours with natural splines).
double natural_spline(const std::vector<double>& x, const std::vector<double>& y, double t) {
  const std::size_t n = x.size();
  if (t <= x.front()) {
    const double slope = (y[1] - y[0]) / (x[1] - x[0]);
    return y[0] + slope * (t - x[0]);
  }
  if (t >= x.back()) {
    const double slope = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
    return y[n - 1] + slope * (t - x[n - 1]);
  }
  // Second derivatives m (m_0 = m_{n-1} = 0) by the tridiagonal (Thomas) algorithm.
  std::vector<double> m(n, 0.0), c(n, 0.0), d(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = x[i] - x[i - 1];
    const double h1 = x[i + 1] - x[i];
    const double a = h0;
    const double b = 2.0 * (h0 + h1);
    const double cc = h1;
    const double rhs = 6.0 * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    const double denom = b - a * c[i - 1];
    c[i] = cc / denom;
    d[i] = (rhs - a * d[i - 1]) / denom;
  }
  for (std::size_t i = n - 2; i >= 1; --i) {
    m[i] = d[i] - c[i] * m[i + 1];
    if (i == 1) break;
  }
  std::size_t k = 0;
  while (k + 2 < n && t > x[k + 1]) ++k;
  const double h = x[k + 1] - x[k];
  const double a = (x[k + 1] - t) / h;
  const double b = (t - x[k]) / h;
  return a * y[k] + b * y[k + 1] +
         ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * h * h / 6.0;
}

}  // namespace

std::string_view to_string(Posture posture) {
  return posture == Posture::kUpright ? "upright" : "slouched";
}

double posture_lean_deg(Posture posture) { return posture == Posture::kUpright ? 10.0 : 18.0; }

Passenger Passenger::make(Sex sex, double percentile) {
  if (!(percentile >= 1.0 && percentile <= 99.0)) {
    throw std::invalid_argument("passenger percentile must be in 1..99, got " +
                                std::to_string(percentile));
  }
  const double z = z_score(percentile);
  Passenger p;
  p.sex = sex;
  p.percentile = percentile;
  const bool male = sex == Sex::kMale;
  p.mass_kg = at(male ? kMaleMassKg : kFemaleMassKg, z);
  p.stature_m = at(male ? kMaleStatureM : kFemaleStatureM, z);
  p.share_upper_back = male ? at(kMaleShareUpper, z) : kTableShareUpper;
  p.share_lumbar = male ? at(kMaleShareLumbar, z) : kTableShareLumbar;
  p.share_thigh = male ? at(kMaleShareThigh, z) : kTableShareThigh;
  p.share_leg = 1.0 - p.share_upper_back - p.share_lumbar - p.share_thigh;
  const double scale = p.stature_m / kTableStatureM;
  p.lumbar_link_m = kTableLumbarLinkM * scale;
  p.upper_back_link_m = kTableUpperBackLinkM * scale;
  p.hip_height_m = 0.05 * p.stature_m;
  p.lumbar_depth_m = at(male ? kMaleLumbarDepthM : kFemaleLumbarDepthM, z);
  p.lumbar_height_m = (male ? 0.125 : 0.118) * p.stature_m;
  p.kyphosis_height_m = 0.27 * p.stature_m;
  p.back_half_width_m = (male ? 0.100 : 0.095) * p.stature_m;
  // Heavier people have flatter, wider backs.
  p.cross_radius_m = 0.13 + 0.001 * (p.mass_kg - 50.0);
  p.spine_groove_m = 0.010;
  char name[16];
  std::snprintf(name, sizeof name, "%c%02d", male ? 'm' : 'f',
                static_cast<int>(std::lround(percentile)));
  p.name = name;
  return p;
}

Passenger Passenger::preset(std::string_view name) {
  if (name.size() >= 2 && (name[0] == 'm' || name[0] == 'f')) {
    const std::string digits(name.substr(1));
    if (digits.find_first_not_of("0123456789") == std::string::npos && digits.size() <= 2) {
      return make(name[0] == 'm' ? Sex::kMale : Sex::kFemale, std::stod(digits));
    }
  }
  throw std::invalid_argument("unknown passenger '" + std::string(name) +
                              "' (expected f or m and a percentile 1..99, e.g. f05, m50, m95)");
}

double Passenger::back_protrusion_m(double across_m, double above_seat_m, Posture posture) const {
  if (std::abs(across_m) > back_half_width_m) return -1.0;
  const double h = stature_m;
  const bool slouched = posture == Posture::kSlouched;
  // A slouch rotates the pelvis back: the hollow flattens, the sacrum stands out lower down and the
  // thoracic curve rounds.
  const double depth = slouched ? 0.4 * lumbar_depth_m : lumbar_depth_m;
  const double sacrum_y = (slouched ? 0.055 : 0.07) * h;
  const double sacrum_z = slouched ? 0.004 : 0.0;
  const double apex_z = slouched ? 0.004 : 0.002;
  const std::vector<double> y{0.0,
                              sacrum_y,
                              lumbar_height_m,
                              0.5 * (lumbar_height_m + kyphosis_height_m),
                              kyphosis_height_m - 0.03 * h,
                              kyphosis_height_m,
                              kyphosis_height_m + 0.03 * h,
                              kyphosis_height_m + 0.12 * h};
  const std::vector<double> z{-0.020,
                              sacrum_z,
                              -depth,
                              -0.5 * depth,
                              apex_z - kKyphosisDropM,
                              apex_z,
                              apex_z - kKyphosisDropM,
                              -0.05};
  const double along = natural_spline(y, z, above_seat_m);
  // Across: a convex back with the spine in a groove between the paraspinal muscles, so the
  // contact lines run a few centimetres either side of the spine.
  const double groove =
      spine_groove_m * std::exp(-across_m * across_m / (kGrooveWidthM * kGrooveWidthM));
  return along - across_m * across_m / (2.0 * cross_radius_m) - groove;
}

BackrestLoad backrest_load(const Passenger& p, double recline_deg, Posture posture) {
  BackrestLoad load;
  const double backrest_deg = recline_deg - 90.0;  // from vertical
  const double lean_deg = posture_lean_deg(posture);
  load.pelvis_angle_deg = 17.0 / 18.0 * backrest_deg;  // Eq. 3-35, read from upright
  load.trunk_angle_deg = backrest_deg + lean_deg;
  load.pan_angle_deg = -0.61 * recline_deg + 57.1;  // Eq. 3-36
  const double upper_angle = load.trunk_angle_deg * kDegToRad;
  const double lumbar_angle = (load.pelvis_angle_deg + lean_deg) * kDegToRad;
  const double w = p.weight_n();
  // No shear on the backrest: it carries the weight components normal to it; the hip joint carries
  // the components along the trunk.
  const double lumbar_normal = std::max(0.0, p.share_lumbar * w * std::sin(lumbar_angle));
  const double upper_normal = std::max(0.0, p.share_upper_back * w * std::sin(upper_angle));
  load.normal_n = lumbar_normal + upper_normal;
  load.moment_about_hip_nm =
      lumbar_normal * p.lumbar_cg_fraction * p.lumbar_link_m +
      upper_normal * (p.lumbar_link_m + p.upper_back_cg_fraction * p.upper_back_link_m);
  load.centre_of_pressure_above_seat_m =
      p.hip_height_m + (load.normal_n > 0 ? load.moment_about_hip_nm / load.normal_n : 0.0);
  return load;
}

}  // namespace sim
