#include "sim/seat_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "firmware_bridge/electrical.hpp"

namespace sim {
namespace fb = firmware_bridge;
namespace {

constexpr int kCellsPerPitchAlong = 3;  // odd, so each sensor sits at a cell centre
constexpr int kCellsPerPitchAcross = 5;
constexpr double kOffBody = -0.5;  // protrusion marking a cell the back does not reach
constexpr double kMaxTabulatedStrain = 0.35;
constexpr std::size_t kStressTablePoints = 4096;
constexpr double kMomentArmRefM = 0.3;  // scales the moment residual to newtons
constexpr int kMaxIterations = 60;
constexpr double kMaxStepPenetrationM = 0.004;
constexpr double kMaxStepRotationRad = 0.015;
constexpr double kFirstTouchM = 0.003;
constexpr double kHoldStepKpa = 0.1;
constexpr int kMaxSpringIterations = 30;
constexpr double kSpringToleranceN = 0.01;
constexpr double kMinSpringStiffnessNPerM = 500.0;
constexpr double kMaxReclineDeg = 125.0;
constexpr double kMinReclineDeg = 90.0;

}  // namespace

struct SeatModel::Sums {
  double force = 0, force_lever = 0;
  std::array<double, 2> force_shape{};
  double k = 0, k_lever = 0, k_lever2 = 0;
  std::array<double, 2> k_shape{}, k_lever_shape{};
  std::array<std::array<double, 2>, 2> k_shape2{};
  int touching = 0;
};

SeatModel::SeatModel(SeatConfig config, std::uint64_t seed)
    : config_(std::move(config)),
      rng_(seed),
      fsrs_(config_.mat, config_.fsr, seed ^ 0x9E3779B97F4A7C15ull),
      air_(config_.pneumatics, config_.cabin_kpa),
      cabin_(config_.cabin_kpa),
      passenger_(config_.passenger),
      posture_(config_.posture),
      recline_deg_(config_.recline_deg),
      recline_target_deg_(config_.recline_deg),
      across_shift_m_(config_.across_shift_m),
      supply_volts_(config_.supply_volts),
      cabin_kpa_(config_.cabin_kpa) {
  const auto& m = config_.mat;
  if (m.rows <= 0 || m.cols <= 0 || m.sensor_count() != fb::kFsrCount) {
    throw std::invalid_argument("seat model: the mat must have 72 sensors on a grid, got " +
                                std::to_string(m.sensor_count()));
  }
  if (!(config_.recline_deg >= kMinReclineDeg && config_.recline_deg <= kMaxReclineDeg)) {
    throw std::invalid_argument("seat model: recline must be within 90..125 deg, got " +
                                std::to_string(config_.recline_deg));
  }
  if (!(config_.foam_thickness_m > 0) || config_.foam.terms.empty()) {
    throw std::invalid_argument("seat model: foam needs Ogden terms and a thickness > 0");
  }
  if (!(config_.cabin_kpa > 10.0 && config_.cabin_kpa < 120.0)) {
    throw std::invalid_argument("seat model: cabin pressure must be within 10..120 kPa");
  }
  // Tabulate the foam law once.
  table_step_ = kMaxTabulatedStrain / static_cast<double>(kStressTablePoints - 1);
  stress_table_kpa_.resize(kStressTablePoints);
  stiffness_table_kpa_.resize(kStressTablePoints);
  for (std::size_t i = 0; i < kStressTablePoints; ++i) {
    const double e = table_step_ * static_cast<double>(i);
    stress_table_kpa_[i] = std::max(0.0, config_.foam.stress_kpa(e));
    stiffness_table_kpa_[i] = std::max(0.0, config_.foam.stiffness_kpa(e));
  }
  build_cells();
  rebuild_body();
  load_fraction_ = passenger_ ? 1.0 : 0.0;
  q_ = {0.0, 0.0, 0.0, 0.0};
  solve_contact();
  hold_gauge_kpa_steps(config_.initial_gauge_kpa);
  std::array<double, fb::kFsrCount> forces{};
  for (std::size_t i = 0; i < fb::kFsrCount; ++i) {
    forces[i] = cell_pressure_kpa_[static_cast<std::size_t>(sensor_cell_[i])] * 1000.0 *
                config_.mat.active_area_m2;
  }
  fsrs_.step(0.0, forces);
  fill_truth(last_actuators_);
}

void SeatModel::foam_law(double strain, double& stress_kpa, double& stiffness_kpa) const {
  const std::size_t last = kStressTablePoints - 1;
  const double x = strain / table_step_;
  if (x >= static_cast<double>(last)) {
    stiffness_kpa = stiffness_table_kpa_[last];
    stress_kpa = stress_table_kpa_[last] + stiffness_kpa * (strain - kMaxTabulatedStrain);
    return;
  }
  const auto lo = static_cast<std::size_t>(x);
  const double f = x - static_cast<double>(lo);
  stress_kpa = stress_table_kpa_[lo] + f * (stress_table_kpa_[lo + 1] - stress_table_kpa_[lo]);
  stiffness_kpa =
      stiffness_table_kpa_[lo] + f * (stiffness_table_kpa_[lo + 1] - stiffness_table_kpa_[lo]);
}

void SeatModel::build_cells() {
  const auto& m = config_.mat;
  const double h_along = m.pitch_along_m / kCellsPerPitchAlong;
  const double h_across = m.pitch_across_m / kCellsPerPitchAcross;
  cell_area_m2_ = h_along * h_across;
  // Along: from just above the seat to the backrest's top, on a grid through the sensor rows.
  const int j_min = -static_cast<int>(std::floor(config_.mat_bottom_above_seat_m / h_along - 0.5));
  const int j_max = static_cast<int>(
      std::floor((config_.backrest_top_above_seat_m - config_.mat_bottom_above_seat_m) / h_along));
  // Across: the mat's width plus half a pitch each side.
  const int half = kCellsPerPitchAcross / 2;
  const int i_min = -half;
  const int i_max = (m.cols - 1) * kCellsPerPitchAcross + half;
  cells_.clear();
  const int row_count = i_max - i_min + 1;
  for (int j = j_min; j <= j_max; ++j) {
    for (int i = i_min; i <= i_max; ++i) {
      Cell c{};
      c.above_seat_m = config_.mat_bottom_above_seat_m + j * h_along;
      const int row = static_cast<int>(std::lround(static_cast<double>(j) / kCellsPerPitchAlong));
      const int col = static_cast<int>(std::lround(static_cast<double>(i) / kCellsPerPitchAcross));
      const bool on_mat = j >= -1 && j <= (m.rows - 1) * kCellsPerPitchAlong + 1 && row >= 0 &&
                          row < m.rows && col >= 0 && col < m.cols;
      c.element = on_mat ? row * m.cols + col : -1;
      cells_.push_back(c);
    }
  }
  cell_pressure_kpa_.assign(cells_.size(), 0.0);
  for (const auto& s : m.sensors) {
    const int j = s.row * kCellsPerPitchAlong;
    const int i = s.col * kCellsPerPitchAcross;
    sensor_cell_[static_cast<std::size_t>(s.id - 1)] = (j - j_min) * row_count + (i - i_min);
  }
  // Air-spring dome shapes (half-ellipsoids, thesis §5.1.1), centred across the mat.
  const double centre_across = 0.5 * (m.cols - 1) * m.pitch_across_m;
  const auto& p = config_.pneumatics;
  for (std::size_t n = 0; n < cells_.size(); ++n) {
    const int i = static_cast<int>(n % static_cast<std::size_t>(row_count)) + i_min;
    const double x = i * h_across;
    for (int k = 0; k < 2; ++k) {
      const double u =
          (cells_[n].above_seat_m - config_.air_spring_above_seat_m[k]) / p.semi_axis_along_m;
      const double v = (x - centre_across) / p.semi_axis_across_m;
      cells_[n].shape[k] = std::sqrt(std::max(0.0, 1.0 - u * u - v * v));
    }
  }
}

void SeatModel::rebuild_body() {
  const auto& m = config_.mat;
  const double h_across = m.pitch_across_m / kCellsPerPitchAcross;
  const int half = kCellsPerPitchAcross / 2;
  const int row_count = (m.cols - 1) * kCellsPerPitchAcross + 2 * half + 1;
  const double spine_x = 0.5 * (m.cols - 1) * m.pitch_across_m + across_shift_m_;
  for (std::size_t n = 0; n < cells_.size(); ++n) {
    Cell& c = cells_[n];
    if (!passenger_) {
      c.protrusion_m = kOffBody - 1.0;
      c.lever_m = 0;
      continue;
    }
    const int i = static_cast<int>(n % static_cast<std::size_t>(row_count)) - half;
    const double x = i * h_across - spine_x;
    c.protrusion_m = passenger_->back_protrusion_m(x, c.above_seat_m, posture_);
    if (c.protrusion_m < kOffBody) c.protrusion_m = kOffBody - 1.0;
    c.lever_m = c.above_seat_m - passenger_->hip_height_m;
  }
}

void SeatModel::evaluate(const std::array<double, 4>& q, double normal_n, double moment_nm, Sums& s,
                         std::array<double, 4>& r) const {
  s = Sums{};
  const double h0 = config_.foam_thickness_m;
  for (const Cell& c : cells_) {
    if (c.protrusion_m <= kOffBody && c.shape[0] == 0 && c.shape[1] == 0) continue;
    const double body = c.protrusion_m > kOffBody ? c.protrusion_m + q[0] + q[1] * c.lever_m : -1.0;
    const double w = body + q[2] * c.shape[0] + q[3] * c.shape[1];
    if (w <= 0) continue;
    double stress = 0;
    double stiff = 0;
    foam_law(w / h0, stress, stiff);
    const double force = stress * 1000.0 * cell_area_m2_;
    const double k = stiff * 1000.0 * cell_area_m2_ / h0;  // N per m of compression
    ++s.touching;
    s.force += force;
    s.force_lever += force * c.lever_m;
    s.k += k;
    s.k_lever += k * c.lever_m;
    s.k_lever2 += k * c.lever_m * c.lever_m;
    for (int a = 0; a < 2; ++a) {
      if (c.shape[a] == 0) continue;
      s.force_shape[a] += force * c.shape[a];
      s.k_shape[a] += k * c.shape[a];
      s.k_lever_shape[a] += k * c.lever_m * c.shape[a];
      for (int b = 0; b < 2; ++b) s.k_shape2[a][b] += k * c.shape[a] * c.shape[b];
    }
  }
  r[0] = s.force - normal_n;
  r[1] = (s.force_lever - moment_nm) / kMomentArmRefM;
  const double area = air_.dvolume_dheight_m2();
  for (int k = 0; k < 2; ++k) {
    const double height = q[2 + k];
    const double gauge_kpa = std::isnan(hold_gauge_kpa_[k])
                                 ? air_.absolute_pa_at(k, height) / 1000.0 - cabin_kpa_
                                 : hold_gauge_kpa_[k];
    r[2 + k] = (gauge_kpa - air_.membrane_kpa_at(height)) * 1000.0 * area - s.force_shape[k];
  }
}

// Bag k's residual derivative d r / d c_k at the state the sums were taken at.
double SeatModel::spring_slope(int k, double height_m, const Sums& s) const {
  const double area = air_.dvolume_dheight_m2();
  const double dgauge =
      std::isnan(hold_gauge_kpa_[static_cast<std::size_t>(k)])
          ? -air_.absolute_pa_at(k, height_m) / 1000.0 * area / air_.volume_at_m3(height_m)
          : 0.0;
  const double slope = (dgauge - air_.membrane_dkpa_dheight(height_m)) * 1000.0 * area -
                       s.k_shape2[static_cast<std::size_t>(k)][static_cast<std::size_t>(k)];
  return std::min(slope, -kMinSpringStiffnessNPerM);
}

// Each membrane height for the torso where it is: the residual falls monotonically with the
// height (more gas volume, tauter membrane, more body load), so a safeguarded Newton on
// [0, c_max] always finds it. Two Gauss-Seidel sweeps settle the overlap between the two.
int SeatModel::solve_springs(std::array<double, 4>& q, double normal_n, double moment_nm, Sums& s,
                             std::array<double, 4>& r) const {
  const double c_max = 0.995 * config_.pneumatics.max_height_m;
  int evaluations = 0;
  evaluate(q, normal_n, moment_nm, s, r);
  ++evaluations;
  for (int sweep = 0; sweep < 3; ++sweep) {
    bool moved = false;
    for (int k = 0; k < 2; ++k) {
      double lo = 0.0;
      double hi = c_max;
      for (int it = 0; it < kMaxSpringIterations; ++it) {
        const double res = r[2 + k];
        const double c = q[2 + k];
        if (std::abs(res) < kSpringToleranceN) break;
        if (res > 0)
          lo = c;
        else
          hi = c;
        if ((c <= 0 && res < 0) || (c >= c_max && res > 0)) break;  // pinned at a bound
        double next = c - res / spring_slope(k, c, s);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - c) < 1e-9) break;
        q[2 + k] = next;
        moved = true;
        evaluate(q, normal_n, moment_nm, s, r);
        ++evaluations;
      }
    }
    if (!moved) break;
  }
  return evaluations;
}

namespace {

// The torso's residuals (force, moment / kMomentArmRefM), N: what its Newton drives to zero.
double torso_residual_n(const std::array<double, 4>& r) {
  return std::max(std::abs(r[0]), std::abs(r[1]));
}

// Empty seat: done once each membrane is at equilibrium or pinned at a bound.
bool membranes_settled(const std::array<double, 4>& q, const std::array<double, 4>& r,
                       double tolerance, double c_max) {
  bool settled = std::abs(r[2]) < tolerance || q[2] <= 0 || q[2] >= c_max;
  settled = settled && (std::abs(r[3]) < tolerance || q[3] <= 0 || q[3] >= c_max);
  return settled;
}

}  // namespace

void SeatModel::solve_contact() {
  const bool seated = passenger_.has_value() && load_fraction_ > 0;
  BackrestLoad load;
  if (passenger_) load = backrest_load(*passenger_, recline_deg_, posture_);
  const double normal = seated ? load.normal_n * load_fraction_ : 0.0;
  const double moment = seated ? load.moment_about_hip_nm * load_fraction_ : 0.0;
  std::array<double, 4> q = q_;
  if (!seated) {
    q[0] = -1.0;  // the torso is away: nothing of it reaches the foam
    q[1] = 0.0;
  }
  int iterations = 0;
  const bool converged = solve_torso(q, seated, normal, moment, iterations);
  q_ = q;
  if (!seated) {
    q_[0] = 0.0;
    q_[1] = 0.0;
  }
  air_.set_height_m(0, q[2]);
  air_.set_height_m(1, q[3]);
  truth_.solver_iterations = iterations;
  truth_.solver_converged = converged;
  set_cell_pressures(q, seated);
}

bool SeatModel::solve_torso(std::array<double, 4>& q, bool seated, double normal_n,
                            double moment_nm, int& iterations) const {
  const double c_max = 0.995 * config_.pneumatics.max_height_m;
  const double tolerance = 1e-3 * std::max(normal_n, 10.0) + 0.005;
  Sums s;
  std::array<double, 4> r{};
  for (iterations = 0; iterations < kMaxIterations; ++iterations) {
    solve_springs(q, normal_n, moment_nm, s, r);
    if (!seated) return membranes_settled(q, r, tolerance, c_max);
    if (s.touching == 0) {
      place_first_touch(q);
      continue;
    }
    if (torso_residual_n(r) < tolerance) return true;
    if (!torso_newton_step(q, s, r, normal_n, moment_nm)) return false;
  }
  return false;
}

void SeatModel::place_first_touch(std::array<double, 4>& q) const {
  double reach = -1e9;
  for (const Cell& c : cells_) {
    if (c.protrusion_m <= kOffBody) continue;
    reach =
        std::max(reach, c.protrusion_m + q[1] * c.lever_m + q[2] * c.shape[0] + q[3] * c.shape[1]);
  }
  q[0] = -reach + kFirstTouchM;
}

bool SeatModel::torso_newton_step(std::array<double, 4>& q, const Sums& s,
                                  const std::array<double, 4>& r, double normal_n,
                                  double moment_nm) const {
  const double c_max = 0.995 * config_.pneumatics.max_height_m;
  // Torso Newton on the reduced problem (membranes at equilibrium): the Schur complement
  // J_tt - J_tb J_bb^-1 J_bt, with pinned membranes left out.
  Eigen::Matrix2d jtt;
  jtt << s.k, s.k_lever, s.k_lever / kMomentArmRefM, s.k_lever2 / kMomentArmRefM;
  Eigen::Matrix2d jtb;
  jtb << s.k_shape[0], s.k_shape[1], s.k_lever_shape[0] / kMomentArmRefM,
      s.k_lever_shape[1] / kMomentArmRefM;
  Eigen::Matrix2d jbt;
  jbt << -s.k_shape[0], -s.k_lever_shape[0], -s.k_shape[1], -s.k_lever_shape[1];
  Eigen::Matrix2d jbb;
  jbb << spring_slope(0, q[2], s), -s.k_shape2[0][1], -s.k_shape2[1][0], spring_slope(1, q[3], s);
  for (int k = 0; k < 2; ++k) {
    const bool pinned = (q[2 + k] <= 0 && r[2 + k] <= 0) || (q[2 + k] >= c_max && r[2 + k] >= 0);
    if (pinned) {
      jtb.col(k).setZero();
      jbt.row(k).setZero();
      jbb.row(k).setZero();
      jbb.col(k).setZero();
      jbb(k, k) = 1.0;
    }
  }
  const Eigen::Matrix2d reduced = jtt - jtb * jbb.inverse() * jbt;
  const Eigen::Vector2d delta = reduced.fullPivLu().solve(Eigen::Vector2d(-r[0], -r[1]));
  if (!delta.allFinite()) return false;
  const std::array<double, 2> step{
      std::clamp(delta[0], -kMaxStepPenetrationM, kMaxStepPenetrationM),
      std::clamp(delta[1], -kMaxStepRotationRad, kMaxStepRotationRad)};
  q = damped_torso_step(q, step, normal_n, moment_nm, torso_residual_n(r));
  return true;
}

std::array<double, 4> SeatModel::damped_torso_step(const std::array<double, 4>& q,
                                                   const std::array<double, 2>& step,
                                                   double normal_n, double moment_nm,
                                                   double residual_n) const {
  double scale = 1.0;
  std::array<double, 4> trial = q;
  Sums trial_sums;
  std::array<double, 4> trial_r{};
  for (int attempt = 0; attempt < 8; ++attempt) {
    trial = q;
    trial[0] += scale * step[0];
    trial[1] += scale * step[1];
    solve_springs(trial, normal_n, moment_nm, trial_sums, trial_r);
    if (trial_sums.touching > 0 && torso_residual_n(trial_r) < residual_n) break;
    scale *= 0.5;
  }
  return trial;
}

// Cell pressures for the truth and the sensors.
void SeatModel::set_cell_pressures(const std::array<double, 4>& q, bool seated) {
  const double h0 = config_.foam_thickness_m;
  for (std::size_t n = 0; n < cells_.size(); ++n) {
    const Cell& c = cells_[n];
    const double body =
        (seated && c.protrusion_m > kOffBody) ? c.protrusion_m + q[0] + q[1] * c.lever_m : -1.0;
    const double w = body + q[2] * c.shape[0] + q[3] * c.shape[1];
    double stress = 0;
    double stiff = 0;
    if (w > 0) foam_law(w / h0, stress, stiff);
    cell_pressure_kpa_[n] = stress;
  }
}

void SeatModel::schedule(const SeatScenario& scenario) {
  pending_.insert(pending_.end(), scenario.events.begin(), scenario.events.end());
  std::stable_sort(
      pending_.begin() + static_cast<std::ptrdiff_t>(next_event_), pending_.end(),
      [](const SeatScenarioEvent& a, const SeatScenarioEvent& b) { return a.t_s < b.t_s; });
}

void SeatModel::apply(const SeatScenarioEvent& e) {
  const std::string& name = e.name;
  if (name == "sit_down") {
    Passenger p = passenger_ ? *passenger_ : Passenger::preset("m50");
    if (e.params.contains("passenger")) {
      try {
        p = Passenger::preset(e.text("passenger", "m50"));
      } catch (const std::exception&) {
        return;  // validated at parse time; a hand-made event with a bad name is ignored
      }
    }
    if (e.params.contains("recline_deg")) set_recline_deg(e.number("recline_deg", recline_deg_));
    sit_down(p,
             e.text("posture", "upright") == "slouched" ? Posture::kSlouched : Posture::kUpright);
  } else if (name == "leave") {
    leave();
  } else if (name == "shift") {
    set_across_shift_m(e.number("across_m", 0.0));
  } else if (name == "recline") {
    set_recline_deg(e.number("deg", recline_deg_), e.number("rate_deg_s", 0.0));
  } else if (name == "posture") {
    set_posture(e.text("posture", "upright") == "slouched" ? Posture::kSlouched
                                                           : Posture::kUpright);
  } else if (name == "flight") {
    FlightProfile f;
    f.ground_s = e.number("ground_s", f.ground_s);
    f.cruise_kpa = e.number("cruise_kpa", f.cruise_kpa);
    f.climb_fpm = std::max(1.0, e.number("climb_fpm", f.climb_fpm));
    f.cruise_s = e.number("cruise_s", f.cruise_s);
    f.descent_fpm = std::max(1.0, e.number("descent_fpm", f.descent_fpm));
    f.ground_kpa = cabin_.kpa_at(time_s_);
    cabin_.start_flight(f, time_s_);
  } else if (name == "cabin_kpa") {
    cabin_.set_constant(std::clamp(e.number("kpa", kSeaLevelKpa), 10.0, 120.0), time_s_);
  } else if (name == "rapid_decompression") {
    cabin_.rapid_decompression(e.number("final_kpa", 18.8), e.number("tau_s", 3.0), time_s_);
  } else if (name == "supply_volts") {
    set_supply_volts(e.number("volts", config_.supply_volts));
  } else if (name == "air_spring_leak") {
    const int spring = static_cast<int>(e.number("spring", 1));
    if (spring == 1 || spring == 2)
      air_.set_leak_time_constant_s(spring - 1, e.number("tau_s", 30.0));
  } else if (name == "sensor_dead" || name == "sensor_short" || name == "sensor_drift" ||
             name == "sensor_heal") {
    const int id = static_cast<int>(e.number("id", 0));
    if (id < 1 || id > static_cast<int>(fb::kFsrCount)) return;
    if (name == "sensor_dead") fsrs_.set_fault(id, FsrFault::kDead);
    if (name == "sensor_short") fsrs_.set_fault(id, FsrFault::kShorted);
    if (name == "sensor_drift") {
      fsrs_.set_fault(id, FsrFault::kDrifting, e.number("percent_per_min", 5.0) / 100.0);
    }
    if (name == "sensor_heal") fsrs_.set_fault(id, FsrFault::kNone);
  } else if (name == "cabin_sensor_drift") {
    set_cabin_sensor_drift(e.number("kpa_per_min", 0.5));
  }
}

void SeatModel::sit_down(const Passenger& passenger, Posture posture) {
  passenger_ = passenger;
  posture_ = posture;
  leaving_ = false;
  load_fraction_ = 0.0;
  q_[0] = 0.0;
  q_[1] = 0.0;
  rebuild_body();
}

void SeatModel::leave() {
  if (passenger_) leaving_ = true;
}

void SeatModel::set_recline_deg(double deg, double rate_deg_s) {
  recline_target_deg_ = std::clamp(deg, kMinReclineDeg, kMaxReclineDeg);
  recline_rate_deg_s_ = std::max(0.0, rate_deg_s);
  if (recline_rate_deg_s_ == 0) recline_deg_ = recline_target_deg_;
}

void SeatModel::set_posture(Posture posture) {
  posture_ = posture;
  rebuild_body();
}

void SeatModel::set_across_shift_m(double shift_m) {
  across_shift_m_ = std::clamp(shift_m, -0.15, 0.15);
  rebuild_body();
}

void SeatModel::set_air_spring_gauge_kpa(int spring_index, double gauge_kpa) {
  if (spring_index < 0 || spring_index > 1) return;
  // Solve with that air-spring's pressure held, then give it the gas that pressure takes at the
  // height found (an air-spring's pressure and height settle together).
  std::array<double, 2> target{truth_.air_springs[0].gauge_kpa, truth_.air_springs[1].gauge_kpa};
  target[static_cast<std::size_t>(spring_index)] = gauge_kpa;
  hold_gauge_kpa_steps(target);
  fill_truth(last_actuators_);
}

void SeatModel::hold_gauge_kpa_steps(const std::array<double, 2>& target_kpa) {
  // Continuation in small pressure steps from where the air-springs are: each solve starts next
  // to its answer, as it does when the pressure changes during a run.
  std::array<double, 2> from{air_.gauge_kpa(0, cabin_kpa_), air_.gauge_kpa(1, cabin_kpa_)};
  const double span =
      std::max(std::abs(target_kpa[0] - from[0]), std::abs(target_kpa[1] - from[1]));
  const int steps = std::max(1, static_cast<int>(std::ceil(span / kHoldStepKpa)));
  for (int i = 1; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    for (std::size_t k = 0; k < 2; ++k)
      hold_gauge_kpa_[k] = from[k] + f * (target_kpa[k] - from[k]);
    solve_contact();
  }
  release_gauge_hold();
}

void SeatModel::release_gauge_hold() {
  for (int k = 0; k < 2; ++k) {
    if (std::isnan(hold_gauge_kpa_[k])) continue;
    air_.set_gauge_kpa(k, hold_gauge_kpa_[k], cabin_kpa_);
    hold_gauge_kpa_[k] = std::nan("");
  }
}

void SeatModel::apply_due_events(double until_s) {
  while (next_event_ < pending_.size() && pending_[next_event_].t_s <= until_s) {
    apply(pending_[next_event_]);
    ++next_event_;
  }
}

void SeatModel::step(double dt_s, const ActuatorState& actuators) {
  if (!(dt_s > 0)) return;
  apply_due_events(time_s_ + 0.5 * dt_s);
  if (recline_deg_ != recline_target_deg_) {
    const double room = recline_target_deg_ - recline_deg_;
    const double move = recline_rate_deg_s_ * dt_s;
    recline_deg_ =
        std::abs(room) <= move ? recline_target_deg_ : recline_deg_ + std::copysign(move, room);
  }
  if (passenger_) {
    if (leaving_) {
      load_fraction_ -= dt_s / config_.leave_s;
      if (load_fraction_ <= 0) {
        load_fraction_ = 0;
        passenger_.reset();
        leaving_ = false;
        rebuild_body();
      }
    } else if (load_fraction_ < 1.0) {
      load_fraction_ = std::min(1.0, load_fraction_ + dt_s / config_.sit_down_s);
    }
  }
  time_s_ += dt_s;
  cabin_kpa_ = cabin_.kpa_at(time_s_);
  air_.step(dt_s, actuators.valves, actuators.compressor_volts, cabin_kpa_);
  solve_contact();
  const double rig_step_n = rig_ramp_n_per_s_ * dt_s;
  std::array<double, fb::kFsrCount> forces{};
  for (std::size_t i = 0; i < fb::kFsrCount; ++i) {
    const double d = rig_target_n_[i] - rig_force_n_[i];
    rig_force_n_[i] = std::abs(d) <= rig_step_n ? rig_target_n_[i]
                                                : rig_force_n_[i] + std::copysign(rig_step_n, d);
    forces[i] = cell_pressure_kpa_[static_cast<std::size_t>(sensor_cell_[i])] * 1000.0 *
                    config_.mat.active_area_m2 +
                rig_force_n_[i];
  }
  fsrs_.step(dt_s, forces);
  cabin_sensor_offset_kpa_ += cabin_sensor_drift_kpa_per_min_ * dt_s / 60.0;
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (double& n : pressure_noise_kpa_) n = config_.pressure_sensor_noise_kpa * gauss(rng_);
  supply_noise_ = config_.supply_noise_volts * gauss(rng_);
  last_actuators_ = actuators;
  fill_truth(actuators);
}

void SeatModel::set_rig_target_n(const std::array<double, 72>& target_n, double ramp_n_per_s) {
  for (std::size_t i = 0; i < target_n.size(); ++i) rig_target_n_[i] = std::max(0.0, target_n[i]);
  rig_ramp_n_per_s_ = std::max(1e-3, ramp_n_per_s);
}

RawSample SeatModel::sample() const {
  RawSample raw;
  constexpr double kCountsPerVolt = fb::kAdcFullScale / fb::kAdcReferenceVolts;
  for (int id = 1; id <= static_cast<int>(fb::kFsrCount); ++id) {
    const double g = fsrs_.conductance_us(id);
    int counts = fb::adc_from_conductance_us(g);
    if (g > 0 && std::isfinite(g)) {
      counts += static_cast<int>(std::lround(fsrs_.adc_noise_volts(id) * kCountsPerVolt));
      counts = std::clamp(counts, 0, static_cast<int>(fb::kAdcFullScale));
    }
    raw.fsr_adc[static_cast<std::size_t>(id - 1)] = static_cast<std::uint16_t>(counts);
  }
  const auto& t = truth_;
  const std::array<double, 4> absolute{t.cabin_kpa + cabin_sensor_offset_kpa_,
                                       t.air_springs[0].absolute_kpa, t.air_springs[1].absolute_kpa,
                                       t.cabin_kpa + t.inlet_gauge_kpa};
  for (std::size_t k = 0; k < absolute.size(); ++k) {
    raw.pressure_adc[k] = fb::adc_from_pressure_kpa(absolute[k] + pressure_noise_kpa_[k]);
  }
  raw.supply_adc = fb::adc_from_supply_volts(supply_volts_ + supply_noise_);
  return raw;
}

void SeatModel::fill_truth(const ActuatorState& actuators) {
  GroundTruth& t = truth_;
  const auto& m = config_.mat;
  t.time_s = time_s_;
  t.seated = passenger_.has_value() && load_fraction_ > 0;
  t.load_fraction = passenger_ ? load_fraction_ : 0.0;
  t.recline_deg = recline_deg_;
  t.pan_angle_deg = -0.61 * recline_deg_ + 57.1;
  t.backrest_load_n =
      passenger_ ? backrest_load(*passenger_, recline_deg_, posture_).normal_n * load_fraction_
                 : 0.0;
  t.contact_load_n = 0;
  t.mat_load_n = 0;
  std::array<double, mat::kRegionCount> region{};
  for (std::size_t n = 0; n < cells_.size(); ++n) {
    const double f = cell_pressure_kpa_[n] * 1000.0 * cell_area_m2_;
    t.contact_load_n += f;
    const int e = cells_[n].element;
    if (e < 0) continue;
    t.mat_load_n += f;
    const int id = m.sensor_id_at(e / m.cols, e % m.cols);
    if (id > 0) region[static_cast<std::size_t>(m.sensor(id).region)] += f;
  }
  for (std::size_t r = 0; r < region.size(); ++r) {
    t.region_share[r] = t.mat_load_n > 0 ? region[r] / t.mat_load_n : 0.0;
  }
  for (const auto& s : m.sensors) {
    const std::size_t i = static_cast<std::size_t>(s.id - 1);
    const double p = cell_pressure_kpa_[static_cast<std::size_t>(sensor_cell_[i])];
    t.pressure_kpa[i] = p;
    t.force_n[i] = p * 1000.0 * m.active_area_m2 + rig_force_n_[i];
    t.rig_force_n[i] = rig_force_n_[i];
    t.pressure_grid_kpa[static_cast<std::size_t>(s.row)][static_cast<std::size_t>(s.col)] = p;
  }
  t.metrics = pressure_metrics(t.pressure_kpa, m.element_area_m2());
  for (int k = 0; k < 2; ++k) {
    AirSpringTruth& a = t.air_springs[static_cast<std::size_t>(k)];
    a.height_m = air_.height_m(k);
    a.volume_m3 = air_.volume_m3(k);
    a.absolute_kpa = air_.absolute_pa_at(k, a.height_m) / 1000.0;
    a.gauge_kpa = a.absolute_kpa - cabin_kpa_;
    double load = 0;
    for (std::size_t n = 0; n < cells_.size(); ++n) {
      load += cell_pressure_kpa_[n] * 1000.0 * cell_area_m2_ *
              cells_[n].shape[static_cast<std::size_t>(k)];
    }
    a.load_n = load;
  }
  t.inlet_gauge_kpa = air_.inlet_gauge_kpa(cabin_kpa_);
  t.valves = actuators.valves;
  t.compressor_volts = actuators.compressor_volts;
  t.compressor_flow_l_per_min = air_.compressor_flow_mol_s() * kGasConstant *
                                config_.pneumatics.temperature_k / (cabin_kpa_ * 1000.0) * 1000.0 *
                                60.0;
  t.cabin_kpa = cabin_kpa_;
  t.supply_volts = supply_volts_;
}

}  // namespace sim
