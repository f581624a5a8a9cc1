#include "maintenance/maintenance.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <span>
#include <sstream>

#include "firmware_bridge/electrical.hpp"

namespace seat_agent {
namespace {

using nlohmann::json;

double curve_force(const CurveCalibration& c, double g_us, bool* saturated = nullptr) {
  const bool sat = g_us >= c.valid_max_conductance_us;
  if (saturated) *saturated = sat;
  return c.force_n(std::min(g_us, c.valid_max_conductance_us));
}

json curve_json(const CurveCalibration& c) {
  return {{"name", c.name}, {"a", c.a}, {"b", c.b},
          {"c", c.c},       {"d", c.d}, {"valid_max_conductance_us", c.valid_max_conductance_us}};
}

std::string fmt(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace

std::string MaintenanceRecord::to_json_text() const {
  json j;
  j["kind"] = to_string(kind);
  j["started_ms"] = started_ms;
  j["finished_ms"] = finished_ms;
  j["duration_ms"] = duration_ms();
  j["inputs"] = inputs_json.empty() ? json::object() : json::parse(inputs_json);
  json sensors_j = json::array();
  for (const SensorResult& s : sensors) {
    json values = json::object();
    for (std::size_t k = 0; k < s.values.size(); ++k) {
      const std::string name = k < value_names.size() ? value_names[k] : "v" + std::to_string(k);
      values[name] = std::isfinite(s.values[k]) ? json(s.values[k]) : json(nullptr);
    }
    json one = {{"id", s.id}, {"passed", s.passed}, {"values", values}};
    if (!s.note.empty()) one["note"] = s.note;
    sensors_j.push_back(one);
  }
  j["sensors"] = sensors_j;
  j["passed"] = passed;
  j["summary"] = summary;
  j["details"] = details_json.empty() ? json::object() : json::parse(details_json);
  return j.dump();
}

namespace {
void round_numbers(json& j) {
  if (j.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4g", j.get<double>());
    j = std::strtod(text, nullptr);
  } else if (j.is_structured()) {
    for (json& child : j) round_numbers(child);
  }
}
}  // namespace

std::string MaintenanceRecord::to_json_text_within(std::size_t max_bytes) const {
  json j = json::parse(to_json_text());
  const auto fits = [&](const json& x) { return x.dump().size() <= max_bytes; };
  if (fits(j)) return j.dump();
  round_numbers(j);
  j["truncated"] = "numbers rounded to 4 digits";
  if (fits(j)) return j.dump();
  j.erase("details");
  j["truncated"] = "numbers rounded to 4 digits; details dropped";
  if (fits(j)) return j.dump();
  for (json& s : j["sensors"]) {
    if (s.value("passed", false)) s.erase("values");
  }
  j["truncated"] = "numbers rounded to 4 digits; details and the passed sensors' values dropped";
  if (fits(j)) return j.dump();
  json failed = json::array();
  for (const json& s : j["sensors"]) {
    if (!s.value("passed", false))
      failed.push_back({{"id", s["id"]}, {"note", s.value("note", "")}});
  }
  j["sensors"] = failed;
  j["truncated"] = "details and per-sensor values dropped; sensors lists only the failed ones";
  if (fits(j)) return j.dump();
  json minimal = {{"kind", j["kind"]},
                  {"started_ms", j["started_ms"]},
                  {"finished_ms", j["finished_ms"]},
                  {"duration_ms", j["duration_ms"]},
                  {"passed", passed},
                  {"summary", summary},
                  {"truncated", "all but the summary dropped"}};
  return fits(minimal) ? minimal.dump() : std::string("{}");
}

void frame_conductance_us(const firmware_bridge::BoardFrame& frame, std::size_t sensor_count,
                          std::vector<double>& out) {
  out.resize(sensor_count);
  for (std::size_t i = 0; i < sensor_count; ++i) {
    double g = frame.fsr_adc ? firmware_bridge::conductance_us_from_adc((*frame.fsr_adc)[i])
                             : static_cast<double>(frame.conductance_us[i]);
    if (!std::isfinite(g) || g < 0) g = std::numeric_limits<double>::quiet_NaN();
    out[i] = g;
  }
}

// ---- shared phase machinery ----

MaintenanceProcedure::MaintenanceProcedure(MaintenanceKind kind, std::size_t sensor_count)
    : sensor_count_(sensor_count) {
  record_.kind = kind;
  sum_us_.assign(sensor_count, 0.0);
}

RigRequest MaintenanceProcedure::request() const {
  if (done_ || phase_ >= phases_.size()) return {};
  return phases_[phase_].request;
}

double MaintenanceProcedure::planned_ms() const {
  double total = 0;
  for (const Phase& p : phases_) total += p.settle_ms + p.measure_ms;
  return total;
}

void MaintenanceProcedure::feed(const firmware_bridge::BoardFrame& frame, double t_ms) {
  if (done_) return;
  if (!started_) {
    started_ = true;
    record_.started_ms = t_ms;
  }
  record_.finished_ms = t_ms;
  if (phase_ >= phases_.size()) {
    done_ = true;
    finish(data_);
    return;
  }
  if (phase_start_ms_ < 0) {
    phase_start_ms_ = t_ms;
    std::fill(sum_us_.begin(), sum_us_.end(), 0.0);
    data_.push_back({std::vector<double>(sensor_count_, 0.0), 0});
  }
  const Phase& phase = phases_[phase_];
  const double elapsed = t_ms - phase_start_ms_;
  if (elapsed >= phase.settle_ms) {
    frame_conductance_us(frame, sensor_count_, scratch_);
    for (std::size_t i = 0; i < sensor_count_; ++i)
      sum_us_[i] += scratch_[i];  // NaN poisons: no reading
    ++data_.back().frames;
  }
  if (elapsed >= phase.settle_ms + phase.measure_ms) {
    PhaseData& d = data_.back();
    for (std::size_t i = 0; i < sensor_count_; ++i) {
      d.mean_us[i] =
          d.frames > 0 ? sum_us_[i] / d.frames : std::numeric_limits<double>::quiet_NaN();
    }
    ++phase_;
    phase_start_ms_ = -1;
    if (phase_ >= phases_.size()) {
      done_ = true;
      finish(data_);
    }
  }
}

// ---- preconditioning ----

PreconditioningProcedure::PreconditioningProcedure(std::size_t sensor_count,
                                                   PreconditioningOptions options)
    : MaintenanceProcedure(MaintenanceKind::kPreconditioning, sensor_count), options_(options) {
  if (options_.cycles < 4) throw std::invalid_argument("preconditioning: cycles must be >= 4");
  if (!(options_.high_n > options_.low_n) || options_.low_n < 0) {
    throw std::invalid_argument("preconditioning: need 0 <= low_n < high_n");
  }
  for (int c = 0; c < options_.cycles; ++c) {
    add_phase(
        {{RigRequest::Mode::kUniform, 0, options_.high_n}, options_.settle_ms, options_.hold_ms});
    add_phase(
        {{RigRequest::Mode::kUniform, 0, options_.low_n}, options_.settle_ms, options_.hold_ms});
  }
  record_.inputs_json = json{{"cycles", options_.cycles},
                             {"low_n", options_.low_n},
                             {"high_n", options_.high_n},
                             {"hold_ms", options_.hold_ms},
                             {"settle_ms", options_.settle_ms},
                             {"stable_change_percent", options_.stable_change_percent}}
                            .dump();
  for (int c = 0; c < options_.cycles; ++c) {
    record_.value_names.push_back("response_us_cycle" + std::to_string(c + 1));
  }
  record_.value_names.push_back("last_change_percent");
}

void PreconditioningProcedure::finish(const std::vector<PhaseData>& data) {
  record_.sensors.clear();
  int failed = 0;
  double worst = 0;
  int worst_id = 0;
  for (std::size_t i = 0; i < sensor_count_; ++i) {
    SensorResult r;
    r.id = static_cast<int>(i) + 1;
    for (int c = 0; c < options_.cycles; ++c) {
      r.values.push_back(data[static_cast<std::size_t>(2 * c)].mean_us[i]);
    }
    // The last two cycles against the two before (averaging halves the repeatability noise).
    const std::size_t m = r.values.size();
    const double last = r.values[m - 1];
    const double recent = 0.5 * (r.values[m - 1] + r.values[m - 2]);
    const double before = 0.5 * (r.values[m - 3] + r.values[m - 4]);
    const double change = std::abs(recent - before) / std::max(before, 1e-9) * 100.0;
    r.values.push_back(change);
    if (!std::isfinite(last) || last < options_.min_response_us) {
      r.passed = false;
      r.note = "no response at " + fmt(options_.high_n) + " N";
    } else if (!(change <= options_.stable_change_percent)) {
      r.passed = false;
      r.note = "not stable: " + fmt(change) + " % cycle to cycle";
    }
    if (std::isfinite(change) && change > worst) {
      worst = change;
      worst_id = r.id;
    }
    if (!r.passed) ++failed;
    record_.sensors.push_back(std::move(r));
  }
  record_.passed = failed == 0;
  record_.summary = "preconditioning " + std::to_string(options_.cycles) + " cycles " +
                    fmt(options_.low_n) + ".." + fmt(options_.high_n) + " N: " +
                    (record_.passed ? "stable" : std::to_string(failed) + " sensors failed") +
                    ", worst change " + fmt(worst) + " % (sensor " + std::to_string(worst_id) + ")";
  record_.details_json = json{{"worst_change_percent", worst}, {"worst_sensor", worst_id}}.dump();
}

// ---- normalization ----

namespace {

// Gains at each load point from mean conductances; fills the record's sensors.
CalibrationSet normalize_from_means(const CalibrationSet& base,
                                    const std::vector<double>& load_points,
                                    const std::vector<std::vector<double>>& mean_us,  // [k][i]
                                    NormalizationOptions::Reference reference, double min_gain,
                                    double max_gain, const std::string& id,
                                    MaintenanceRecord& record) {
  const std::size_t n = base.sensor_count();
  const std::size_t r = load_points.size();
  CalibrationSet out = base;
  out.id = id;
  out.load_points_n = load_points;
  out.gains.assign(n * r, 1.0);
  std::vector<std::vector<double>> raw(r, std::vector<double>(n, 0.0));
  std::vector<std::vector<bool>> sat(r, std::vector<bool>(n, false));
  std::vector<double> f_mean(r, 0.0);
  for (std::size_t k = 0; k < r; ++k) {
    double sum = 0;
    int count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      bool s = false;
      const auto& curve = base.curves[static_cast<std::size_t>(base.curve_of_sensor[i])];
      const double f = std::isfinite(mean_us[k][i]) ? curve_force(curve, mean_us[k][i], &s)
                                                    : std::numeric_limits<double>::quiet_NaN();
      raw[k][i] = f;
      sat[k][i] = s;
      if (std::isfinite(f) && f > 0 && !s) {
        sum += f;
        ++count;
      }
    }
    f_mean[k] = count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
  }
  record.value_names.clear();
  for (std::size_t k = 0; k < r; ++k)
    record.value_names.push_back("gain_at_" + fmt(load_points[k]) + "N");
  for (std::size_t k = 0; k < r; ++k)
    record.value_names.push_back("deviation_percent_at_" + fmt(load_points[k]) + "N");
  record.sensors.clear();
  int failed = 0;
  double max_dev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    SensorResult s;
    s.id = static_cast<int>(i) + 1;
    std::vector<double> dev(r);
    for (std::size_t k = 0; k < r; ++k) {
      const double f_ref =
          reference == NormalizationOptions::Reference::kKnownLoad ? load_points[k] : f_mean[k];
      const double f = raw[k][i];
      double gain = std::numeric_limits<double>::quiet_NaN();
      if (!std::isfinite(f) || f <= 0) {
        s.passed = false;
        s.note = "no response at " + fmt(load_points[k]) + " N";
      } else if (sat[k][i]) {
        s.passed = false;
        s.note = "saturated at " + fmt(load_points[k]) + " N";
      } else {
        gain = f_ref / f;
        if (!(gain >= min_gain && gain <= max_gain)) {
          s.passed = false;
          s.note = "gain " + fmt(gain) + " out of range at " + fmt(load_points[k]) + " N";
        }
      }
      dev[k] = (f - f_mean[k]) / f_mean[k] * 100.0;
      if (std::isfinite(dev[k])) max_dev = std::max(max_dev, std::abs(dev[k]));
      s.values.push_back(gain);
      // A failed sensor keeps its base gain (clamped into range) so the set stays valid.
      const double keep = base.gain(i, std::min(k, base.load_point_count() - 1));
      out.gains[i * r + k] =
          std::isfinite(gain) && gain > 0 ? std::clamp(gain, min_gain, max_gain) : keep;
    }
    for (double d : dev) s.values.push_back(d);
    if (!s.passed) ++failed;
    record.sensors.push_back(std::move(s));
  }
  record.passed = failed == 0;
  record.summary = "normalization at " + std::to_string(r) + " load points: " +
                   (record.passed ? "all sensors normalized"
                                  : std::to_string(failed) + " sensors failed (base gains kept)") +
                   ", max deviation before " + fmt(max_dev) + " %";
  json d;
  d["load_points_n"] = load_points;
  d["f_mean_n"] = f_mean;
  d["reference"] =
      reference == NormalizationOptions::Reference::kKnownLoad ? "known-load" : "mat-mean";
  d["calibration_id"] = id;
  record.details_json = d.dump();
  return out;
}

}  // namespace

NormalizationProcedure::NormalizationProcedure(CalibrationSet base, NormalizationOptions options)
    : MaintenanceProcedure(MaintenanceKind::kNormalization, base.sensor_count()),
      base_(std::move(base)),
      options_(std::move(options)) {
  result_ = base_;
  auto& lp = options_.load_points_n;
  if (lp.empty()) throw std::invalid_argument("normalization: no load points");
  for (std::size_t k = 0; k < lp.size(); ++k) {
    if (!(lp[k] > 0) || (k > 0 && !(lp[k] > lp[k - 1]))) {
      throw std::invalid_argument("normalization: load points must be > 0 and increasing");
    }
    add_phase({{RigRequest::Mode::kUniform, 0, lp[k]}, options_.settle_ms, options_.measure_ms});
  }
  record_.inputs_json = json{
      {"load_points_n", lp},
      {"reference", options_.reference == NormalizationOptions::Reference::kKnownLoad ? "known-load"
                                                                                      : "mat-mean"},
      {"settle_ms", options_.settle_ms},
      {"measure_ms", options_.measure_ms},
      {"base_calibration",
       base_.id}}.dump();
}

void NormalizationProcedure::finish(const std::vector<PhaseData>& data) {
  std::vector<std::vector<double>> means;
  for (const PhaseData& d : data) means.push_back(d.mean_us);
  CalibrationSet fitted =
      normalize_from_means(base_, options_.load_points_n, means, options_.reference,
                           options_.min_gain, options_.max_gain, options_.id, record_);
  result_ = std::move(fitted);
}

CalibrationSet fit_normalization(const CalibrationSet& base,
                                 const std::vector<LoadedFrames>& recordings, const std::string& id,
                                 MaintenanceRecord* record) {
  if (recordings.empty()) throw CalibrationError("calibrate: no recordings");
  std::vector<LoadedFrames const*> sorted;
  for (const auto& r : recordings) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [](const LoadedFrames* a, const LoadedFrames* b) { return a->load_n < b->load_n; });
  std::vector<double> loads;
  std::vector<std::vector<double>> means;
  const std::size_t n = base.sensor_count();
  for (const LoadedFrames* r : sorted) {
    if (!(r->load_n > 0)) throw CalibrationError("calibrate: load must be > 0 N");
    if (!loads.empty() && !(r->load_n > loads.back())) {
      throw CalibrationError("calibrate: two recordings at the same load " + fmt(r->load_n) + " N");
    }
    if (r->conductance_us.empty()) {
      throw CalibrationError("calibrate: no frames at " + fmt(r->load_n) + " N");
    }
    std::vector<double> mean(n, 0.0);
    for (const auto& frame : r->conductance_us) {
      for (std::size_t i = 0; i < n; ++i) mean[i] += frame.at(i);
    }
    for (double& m : mean) m /= static_cast<double>(r->conductance_us.size());
    loads.push_back(r->load_n);
    means.push_back(std::move(mean));
  }
  MaintenanceRecord local;
  MaintenanceRecord& rec = record ? *record : local;
  rec.kind = MaintenanceKind::kNormalization;
  rec.inputs_json = json{{"load_points_n", loads}, {"base_calibration", base.id}}.dump();
  CalibrationSet out = normalize_from_means(
      base, loads, means, NormalizationOptions::Reference::kKnownLoad, 0.1, 10.0, id, rec);
  out.validate("calibrate");
  return out;
}

// ---- curve fitting and recalibration ----

CurveCalibration fit_cubic_curve(const std::vector<double>& g, const std::vector<double>& f,
                                 bool fit_intercept, const std::string& name, double max_force_n) {
  const std::size_t cols = fit_intercept ? 4 : 3;
  if (g.size() != f.size() || g.size() < cols + 1) {
    throw CalibrationError("curve " + name + ": need at least " + std::to_string(cols + 1) +
                           " points, have " + std::to_string(g.size()));
  }
  // Scale G so the normal matrix stays well conditioned.
  const double scale = std::max(1.0, *std::max_element(g.begin(), g.end()));
  Eigen::MatrixXd a(static_cast<Eigen::Index>(g.size()), static_cast<Eigen::Index>(cols));
  Eigen::VectorXd y(static_cast<Eigen::Index>(g.size()));
  for (std::size_t p = 0; p < g.size(); ++p) {
    const double x = g[p] / scale;
    Eigen::Index c = 0;
    const auto row = static_cast<Eigen::Index>(p);
    if (fit_intercept) a(row, c++) = 1.0;
    a(row, c++) = x;
    a(row, c++) = x * x;
    a(row, c++) = x * x * x;
    y(row) = f[p];
  }
  const Eigen::VectorXd coef = a.colPivHouseholderQr().solve(y);
  CurveCalibration out;
  out.name = name;
  Eigen::Index c = 0;
  out.a = fit_intercept ? coef(c++) : 0.0;
  out.b = coef(c++) / scale;
  out.c = coef(c++) / (scale * scale);
  out.d = coef(c++) / (scale * scale * scale);
  mat::CalibrationCurve as_mat{name, out.a, out.b, out.c, out.d, 0};
  const double own_max = as_mat.valid_max_conductance_us(max_force_n);
  const double data_max = *std::max_element(g.begin(), g.end());
  out.valid_max_conductance_us = std::min(own_max, data_max);
  return out;
}

namespace {

// Per phase, every sensor's mean conductance (uS): a run of consecutive phases' PhaseData.
using PhaseMeans = std::vector<std::span<const double>>;

// One reference curve fitted on its ramp.
struct ReferenceFit {
  bool taken = false;  // good enough to replace the base's curve
  double rms_n = 0, max_error_percent = 0;
  std::string note;  // why it was not taken
  json details;      // its entry in details_json "curves"
};

// The ramp's (G, F) points at the reference sensor: valid readings, up to where the conductance
// stops rising (the curve's end: beyond it the polymer barely responds).
void ramp_points(const PhaseMeans& ramp_us, std::size_t ref, const RecalibrationOptions& options,
                 std::vector<double>& g, std::vector<double>& f) {
  double last_g = 0;
  for (std::size_t p = 0; p < ramp_us.size(); ++p) {
    const double gp = ramp_us[p][ref];
    if (!std::isfinite(gp) || gp <= 0) continue;
    if (!g.empty() && gp < last_g * (1.0 + options.min_rise_fraction)) break;  // saturated
    g.push_back(gp);
    f.push_back(options.ramp_loads_n[p]);
    last_g = gp;
  }
}

// Fits the cubic through the reference sensor's ramp; curve becomes the fit if it is taken.
ReferenceFit fit_reference_curve(const PhaseMeans& ramp_us, int reference_id,
                                 const RecalibrationOptions& options, CurveCalibration& curve) {
  std::vector<double> g, f;
  ramp_points(ramp_us, static_cast<std::size_t>(reference_id - 1), options, g, f);
  ReferenceFit fit;
  try {
    CurveCalibration c = fit_cubic_curve(g, f, options.fit_intercept, curve.name);
    double sq = 0, mx = 0;
    for (std::size_t p = 0; p < g.size(); ++p) {
      const double e = c.force_n(g[p]) - f[p];
      sq += e * e;
      mx = std::max(mx, std::abs(e) / f[p] * 100.0);
    }
    fit.rms_n = std::sqrt(sq / static_cast<double>(g.size()));
    fit.max_error_percent = mx;
    if (!(mx <= options.max_fit_error_percent) || !(c.valid_max_conductance_us > 0)) {
      fit.note = "fit max error " + fmt(mx) + " %";
    } else {
      fit.taken = true;
      curve = c;
    }
    fit.details = {{"curve", curve_json(c)},
                   {"reference_sensor", reference_id},
                   {"points", g.size()},
                   {"rms_n", fit.rms_n},
                   {"max_error_percent", mx}};
  } catch (const CalibrationError& e) {
    fit.note = e.what();
    fit.details = {{"reference_sensor", reference_id}, {"error", e.what()}};
  }
  return fit;
}

// The uniform loads sensor i is compared on: those where it is inside every curve's range (a
// curve is not judged where another one is clamped); fewer than 3 such loads: all of them, each
// curve on its own range, a missing point costing 100 %.
std::vector<std::size_t> comparison_loads(const PhaseMeans& uniform_us, std::size_t i,
                                          double common_max_us) {
  std::vector<std::size_t> loads;
  for (std::size_t k = 0; k < uniform_us.size(); ++k) {
    const double gk = uniform_us[k][i];
    if (std::isfinite(gk) && gk > 0 && gk < common_max_us) loads.push_back(k);
  }
  if (loads.size() < 3) {
    loads.clear();
    for (std::size_t k = 0; k < uniform_us.size(); ++k) loads.push_back(k);
  }
  return loads;
}

// Eq. 4-10's D for sensor i on one curve: the largest spread (percent) of the gains F / curve(G)
// over the loads around their log mean; infinite when too few points are on the curve.
double curve_deviation_percent(const PhaseMeans& uniform_us, std::size_t i,
                               const std::vector<std::size_t>& loads,
                               const std::vector<double>& uniform_loads_n,
                               const CurveCalibration& curve) {
  std::vector<double> q;
  for (std::size_t k : loads) {
    const double gk = uniform_us[k][i];
    bool sat = false;
    const double fk = std::isfinite(gk) ? curve_force(curve, gk, &sat) : 0.0;
    if (fk > 0 && !sat) q.push_back(uniform_loads_n[k] / fk);
  }
  if (q.size() < std::min<std::size_t>(loads.size(), 2)) {
    return std::numeric_limits<double>::infinity();
  }
  if (q.empty()) return std::numeric_limits<double>::infinity();
  double log_mean = 0;
  for (double v : q) log_mean += std::log(v);
  log_mean = std::exp(log_mean / static_cast<double>(q.size()));
  double dev = 0;
  for (double v : q) dev = std::max(dev, std::abs(v / log_mean - 1.0) * 100.0);
  dev += 100.0 * static_cast<double>(loads.size() - q.size());
  return dev;
}

// Eq. 4-10 assignment: each sensor to the curve of least D (out.curve_of_sensor). Returns each
// sensor's D, percent (infinite: no curve fits).
std::vector<double> assign_curves(const PhaseMeans& uniform_us,
                                  const std::vector<double>& uniform_loads_n,
                                  const CalibrationSet& base, double keep_margin_percent,
                                  CalibrationSet& out) {
  const std::size_t n = out.sensor_count();
  std::vector<double> best_dev(n, std::numeric_limits<double>::infinity());
  double common_max_us = std::numeric_limits<double>::infinity();
  for (const auto& c : out.curves) {
    common_max_us = std::min(common_max_us, c.valid_max_conductance_us);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<std::size_t> loads = comparison_loads(uniform_us, i, common_max_us);
    int best = out.curve_of_sensor[i];
    std::vector<double> devs(out.curves.size(), std::numeric_limits<double>::infinity());
    for (std::size_t j = 0; j < out.curves.size(); ++j) {
      devs[j] = curve_deviation_percent(uniform_us, i, loads, uniform_loads_n, out.curves[j]);
      if (devs[j] < best_dev[i]) {
        best_dev[i] = devs[j];
        best = static_cast<int>(j);
      }
    }
    // Curves of nearly the same shape are interchangeable: keep the current one unless another
    // is clearly better.
    const auto current = static_cast<std::size_t>(base.curve_of_sensor[i]);
    if (current < devs.size() && devs[current] <= best_dev[i] + keep_margin_percent) {
      best = static_cast<int>(current);
      best_dev[i] = devs[current];
    }
    out.curve_of_sensor[i] = best;
  }
  return best_dev;
}

// Gains at the base's load points for the assigned curves (those points are among the uniform
// loads).
void set_gains(const PhaseMeans& uniform_us, const std::vector<double>& uniform_loads_n,
               const CalibrationSet& base, CalibrationSet& out) {
  const std::size_t r = base.load_points_n.size();
  for (std::size_t i = 0; i < out.sensor_count(); ++i) {
    const auto& curve = out.curves[static_cast<std::size_t>(out.curve_of_sensor[i])];
    for (std::size_t k = 0; k < r; ++k) {
      const auto it = std::find_if(uniform_loads_n.begin(), uniform_loads_n.end(), [&](double v) {
        return std::abs(v - base.load_points_n[k]) < 1e-9;
      });
      const double gk = uniform_us[static_cast<std::size_t>(it - uniform_loads_n.begin())][i];
      const double fk = std::isfinite(gk) ? curve_force(curve, gk) : 0.0;
      const double gain = fk > 0 ? base.load_points_n[k] / fk : base.gain(i, k);
      out.gains[i * r + k] = std::clamp(gain, 0.1, 10.0);
    }
  }
}

// Per sensor: [curve, D %, previous curve, fit RMS N, fit max error %] (the fit values on
// reference sensors only); fails where no curve fits or the sensor's reference fit was not taken.
std::vector<SensorResult> recalibration_results(const CalibrationSet& base,
                                                const CalibrationSet& out,
                                                const std::vector<int>& reference_ids,
                                                const std::vector<ReferenceFit>& fits,
                                                const std::vector<double>& best_dev) {
  std::vector<SensorResult> results;
  for (std::size_t i = 0; i < out.sensor_count(); ++i) {
    SensorResult s;
    s.id = static_cast<int>(i) + 1;
    s.values = {static_cast<double>(out.curve_of_sensor[i]), best_dev[i],
                static_cast<double>(base.curve_of_sensor[i]),
                std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    if (!std::isfinite(best_dev[i])) {
      s.passed = false;
      s.note = "no curve fits the response";
    }
    for (std::size_t j = 0; j < reference_ids.size(); ++j) {
      if (reference_ids[j] == s.id) {
        s.values[3] = fits[j].rms_n;
        s.values[4] = fits[j].max_error_percent;
        if (!fits[j].note.empty()) {
          s.passed = false;
          s.note = "reference of " + base.curves[j].name + ": " + fits[j].note;
        }
      }
    }
    results.push_back(std::move(s));
  }
  return results;
}

}  // namespace

std::vector<int> RecalibrationProcedure::reference_sensors(const mat::MatSpec& spec) {
  // Table 4-4 prints 25 as F6's sensor, but sensor 25 uses F1 (Table 4-5) and §4.2.2.2's list of
  // calibration sensors names 65, which uses F6. Rule: the printed reference if it uses the curve,
  // else the §4.2.2.2 sensor of that place if it does, else the first sensor using the curve.
  static constexpr std::array<int, 7> kSection4222{61, 38, 55, 58, 29, 65, 64};
  const auto uses = [&](int id, std::size_t curve) {
    return id >= 1 && static_cast<std::size_t>(id) <= spec.sensor_count() &&
           spec.sensor(id).curve == static_cast<int>(curve);
  };
  std::vector<int> ids;
  for (std::size_t j = 0; j < spec.curves.size(); ++j) {
    int id = spec.curves[j].reference_sensor_id;
    if (!uses(id, j) && j < kSection4222.size() && uses(kSection4222[j], j)) id = kSection4222[j];
    if (!uses(id, j)) {
      for (const auto& s : spec.sensors) {
        if (s.curve == static_cast<int>(j)) {
          id = s.id;
          break;
        }
      }
    }
    ids.push_back(id);
  }
  return ids;
}

RecalibrationProcedure::RecalibrationProcedure(CalibrationSet base,
                                               std::vector<int> reference_sensor_ids,
                                               RecalibrationOptions options)
    : MaintenanceProcedure(MaintenanceKind::kRecalibration, base.sensor_count()),
      base_(std::move(base)),
      reference_ids_(std::move(reference_sensor_ids)),
      options_(std::move(options)) {
  result_ = base_;
  if (reference_ids_.size() != base_.curves.size()) {
    throw std::invalid_argument("recalibration: one reference sensor per curve needed");
  }
  for (int id : reference_ids_) {
    if (id < 1 || static_cast<std::size_t>(id) > base_.sensor_count()) {
      throw std::invalid_argument("recalibration: reference sensor " + std::to_string(id) +
                                  " not on the mat");
    }
  }
  for (int id : reference_ids_) {
    for (double load : options_.ramp_loads_n) {
      add_phase({{RigRequest::Mode::kSensor, id, load}, options_.settle_ms, options_.measure_ms});
    }
    add_phase({{RigRequest::Mode::kNone, 0, 0}, options_.settle_ms, 0});  // actuator moves on
  }
  uniform_loads_ = options_.assign_loads_n;
  for (double lp : base_.load_points_n) uniform_loads_.push_back(lp);
  std::sort(uniform_loads_.begin(), uniform_loads_.end());
  uniform_loads_.erase(std::unique(uniform_loads_.begin(), uniform_loads_.end(),
                                   [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                       uniform_loads_.end());
  for (double load : uniform_loads_) {
    add_phase({{RigRequest::Mode::kUniform, 0, load}, options_.settle_ms, options_.measure_ms});
  }
  record_.inputs_json =
      json{{"reference_sensors", reference_ids_}, {"ramp_loads_n", options_.ramp_loads_n},
           {"uniform_loads_n", uniform_loads_},   {"fit_intercept", options_.fit_intercept},
           {"settle_ms", options_.settle_ms},     {"measure_ms", options_.measure_ms},
           {"base_calibration", base_.id}}
          .dump();
  record_.value_names = {"curve", "deviation_percent", "previous_curve", "fit_rms_n",
                         "fit_max_error_percent"};
}

void RecalibrationProcedure::finish(const std::vector<PhaseData>& data) {
  // The constructor's phases: per reference curve its ramp and a release, then the uniform loads.
  const std::size_t ramp = options_.ramp_loads_n.size();
  const auto means_of = [&](std::size_t first, std::size_t count) {
    PhaseMeans means;
    for (std::size_t k = 0; k < count; ++k) means.emplace_back(data[first + k].mean_us);
    return means;
  };
  CalibrationSet out = base_;
  out.id = options_.id;
  std::vector<ReferenceFit> fits;
  for (std::size_t j = 0; j < base_.curves.size(); ++j) {
    fits.push_back(fit_reference_curve(means_of(j * (ramp + 1), ramp), reference_ids_[j], options_,
                                       out.curves[j]));
  }
  const PhaseMeans uniform_us = means_of(base_.curves.size() * (ramp + 1), uniform_loads_.size());
  const std::vector<double> best_dev =
      assign_curves(uniform_us, uniform_loads_, base_, options_.keep_margin_percent, out);
  set_gains(uniform_us, uniform_loads_, base_, out);

  record_.sensors = recalibration_results(base_, out, reference_ids_, fits, best_dev);
  int moved = 0, failed = 0;
  for (std::size_t i = 0; i < sensor_count_; ++i) {
    if (out.curve_of_sensor[i] != base_.curve_of_sensor[i]) ++moved;
    if (!record_.sensors[i].passed) ++failed;
  }
  const bool fitted = std::all_of(fits.begin(), fits.end(), [](const auto& f) { return f.taken; });
  record_.passed = fitted && failed == 0;
  if (record_.passed) {
    out.validate("recalibration");
    result_ = out;
  }
  record_.summary = "recalibration of " + std::to_string(reference_ids_.size()) +
                    " reference curves: " +
                    (record_.passed ? "fitted" : std::to_string(failed) + " sensors failed") +
                    ", " + std::to_string(moved) + " sensors re-assigned";
  json curves_j = json::array();
  for (const ReferenceFit& fit : fits) curves_j.push_back(fit.details);
  json d;
  d["curves"] = curves_j;
  d["reassigned"] = moved;
  d["calibration_id"] = out.id;
  record_.details_json = d.dump();
}

// ---- zero check ----

ZeroCheckProcedure::ZeroCheckProcedure(std::size_t sensor_count, ZeroCheckOptions options)
    : MaintenanceProcedure(MaintenanceKind::kZeroCheck, sensor_count), options_(options) {
  add_phase({{RigRequest::Mode::kNone, 0, 0}, options_.settle_ms, options_.measure_ms});
  record_.inputs_json = json{
      {"threshold_us", options_.threshold_us},
      {"settle_ms", options_.settle_ms},
      {"measure_ms",
       options_.measure_ms}}.dump();
  record_.value_names = {"mean_us"};
}

void ZeroCheckProcedure::finish(const std::vector<PhaseData>& data) {
  record_.sensors.clear();
  std::vector<int> offenders;
  for (std::size_t i = 0; i < sensor_count_; ++i) {
    SensorResult s;
    s.id = static_cast<int>(i) + 1;
    const double m = data[0].mean_us[i];
    s.values = {m};
    if (!std::isfinite(m)) {
      s.passed = false;
      s.note = "no reading (full scale or invalid)";
    } else if (m >= options_.threshold_us) {
      s.passed = false;
      s.note = "reads " + fmt(m) + " uS on an empty seat";
    }
    if (!s.passed) offenders.push_back(s.id);
    record_.sensors.push_back(std::move(s));
  }
  record_.passed = offenders.empty();
  std::string list;
  for (int id : offenders) list += (list.empty() ? "" : ",") + std::to_string(id);
  record_.summary = record_.passed
                        ? "zero check: all sensors below " + fmt(options_.threshold_us) + " uS"
                        : "zero check: " + std::to_string(offenders.size()) +
                              " sensors loaded on an empty seat: " + list;
  record_.details_json = json{{"offenders", offenders}}.dump();
}

}  // namespace seat_agent
