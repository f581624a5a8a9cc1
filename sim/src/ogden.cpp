#include "sim/ogden.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/numbers.hpp"

namespace sim {
namespace {

// lambda and the sign that turns the Ogden nominal stress into a positive compressive stress.
struct Stretch {
  double lambda;
  double sign;
};

Stretch stretch_of(double strain, StretchConvention convention) {
  if (convention == StretchConvention::kThesis) return {1.0 + strain, 1.0};
  return {1.0 - strain, -1.0};
}

// Uniaxial incompressible Ogden, thesis Eq. 3-51 convention (psi = sum mu/alpha (...)):
// P(lambda) = sum mu_i (lambda^(alpha_i - 1) - lambda^(-alpha_i / 2 - 1)).
double term_shape(double lambda, double alpha) {
  return std::pow(lambda, alpha - 1.0) - std::pow(lambda, -alpha / 2.0 - 1.0);
}

double term_shape_dlambda(double lambda, double alpha) {
  return (alpha - 1.0) * std::pow(lambda, alpha - 2.0) +
         (alpha / 2.0 + 1.0) * std::pow(lambda, -alpha / 2.0 - 2.0);
}

double term_shape_dalpha(double lambda, double alpha) {
  const double log_lambda = std::log(lambda);
  return log_lambda * std::pow(lambda, alpha - 1.0) +
         0.5 * log_lambda * std::pow(lambda, -alpha / 2.0 - 1.0);
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream fields(line);
  std::string field;
  while (std::getline(fields, field, ',')) out.push_back(trim(field));
  return out;
}

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

struct Problem {
  const CompressionTable& table;
  StretchConvention convention;
  int terms;
};

OgdenModel to_model(const Vector& p, const Problem& problem) {
  OgdenModel m;
  m.convention = problem.convention;
  for (int i = 0; i < problem.terms; ++i) m.terms.push_back({p[2 * i], p[2 * i + 1]});
  return m;
}

// Residuals and Jacobian (rows: data points; columns: mu_1, alpha_1, mu_2, ...).
void evaluate(const Vector& p, const Problem& problem, Vector& residual, Matrix& jacobian) {
  const std::size_t n = problem.table.strain.size();
  residual.resize(static_cast<Eigen::Index>(n));
  jacobian.resize(static_cast<Eigen::Index>(n), 2 * problem.terms);
  for (std::size_t j = 0; j < n; ++j) {
    const auto [lambda, sign] = stretch_of(problem.table.strain[j], problem.convention);
    double stress = 0;
    for (int i = 0; i < problem.terms; ++i) {
      const double mu = p[2 * i];
      const double alpha = p[2 * i + 1];
      const double shape = term_shape(lambda, alpha);
      stress += mu * shape;
      jacobian(static_cast<Eigen::Index>(j), 2 * i) = sign * shape;
      jacobian(static_cast<Eigen::Index>(j), 2 * i + 1) =
          sign * mu * term_shape_dalpha(lambda, alpha);
    }
    residual[static_cast<Eigen::Index>(j)] = sign * stress - problem.table.stress_kpa[j];
  }
}

// Levenberg-Marquardt with Marquardt's diagonal scaling. Returns the final cost (1/2 |r|^2).
double levenberg_marquardt(Vector& p, const Problem& problem, int& iterations) {
  constexpr int kMaxIterations = 400;
  constexpr double kExponentLimit = 60.0;  // |alpha| beyond this overflows lambda^alpha
  Vector r;
  Matrix jac;
  evaluate(p, problem, r, jac);
  double cost = 0.5 * r.squaredNorm();
  double damping = 1e-3;
  iterations = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    iterations = it + 1;
    const Matrix jtj = jac.transpose() * jac;
    const Vector jtr = jac.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Matrix a = jtj;
      a.diagonal() += damping * jtj.diagonal().cwiseMax(1e-12);
      const Vector step = a.ldlt().solve(-jtr);
      Vector trial = p + step;
      bool valid = step.allFinite();
      for (int i = 0; i < problem.terms && valid; ++i) {
        valid = std::abs(trial[2 * i + 1]) < kExponentLimit;
      }
      if (valid) {
        Vector r_trial;
        Matrix jac_trial;
        evaluate(trial, problem, r_trial, jac_trial);
        const double trial_cost = 0.5 * r_trial.squaredNorm();
        if (std::isfinite(trial_cost) && trial_cost < cost) {
          const double relative_gain = (cost - trial_cost) / std::max(cost, 1e-300);
          p = trial;
          r = r_trial;
          jac = jac_trial;
          cost = trial_cost;
          damping = std::max(damping / 3.0, 1e-12);
          improved = true;
          if (relative_gain < 1e-12) return cost;
        }
      }
      if (!improved) damping *= 4.0;
    }
    if (!improved) break;
  }
  return cost;
}

}  // namespace

OgdenModel OgdenModel::thesis_foam() {
  return {{{0.259, 24.285}, {10.892, 3.355}, {16.523, -0.093}}, StretchConvention::kThesis};
}

OgdenModel OgdenModel::thesis_foam_gel() {
  return {{{0.087, 31.579}, {10.987, 1.851}, {66.171, -0.044}}, StretchConvention::kThesis};
}

double OgdenModel::stress_kpa(double strain) const {
  const auto [lambda, sign] = stretch_of(strain, convention);
  double stress = 0;
  for (const auto& t : terms) stress += t.mu_kpa * term_shape(lambda, t.alpha);
  return sign * stress;
}

double OgdenModel::stiffness_kpa(double strain) const {
  const auto [lambda, sign] = stretch_of(strain, convention);
  // d lambda / d strain is +1 (kThesis) or -1 (kCompression): the sign cancels with `sign`.
  double slope = 0;
  for (const auto& t : terms) slope += t.mu_kpa * term_shape_dlambda(lambda, t.alpha);
  return slope;
}

double OgdenModel::initial_modulus_kpa() const {
  double shear = 0;
  for (const auto& t : terms) shear += 0.5 * t.mu_kpa * t.alpha;
  return 3.0 * shear;
}

CompressionTable parse_compression_csv(const std::string& text, const std::string& origin) {
  CompressionTable table;
  table.origin = origin;
  std::istringstream in(text);
  std::string line;
  int strain_col = -1;
  int stress_col = -1;
  bool header_seen = false;
  for (int line_number = 1; std::getline(in, line); ++line_number) {
    line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const auto fields = split_csv(line);
    const std::string where = origin + ":" + std::to_string(line_number) + ": ";
    double probe = 0;
    if (!header_seen) {
      header_seen = true;
      if (!common::parse_number(common::trim_spaces(fields[0]), probe)) {
        for (std::size_t i = 0; i < fields.size(); ++i) {
          if (fields[i] == "strain") strain_col = static_cast<int>(i);
          if (fields[i] == "stress_kPa" || fields[i] == "stress_kpa")
            stress_col = static_cast<int>(i);
        }
        if (strain_col < 0 || stress_col < 0) {
          throw std::runtime_error(where + "header must name columns 'strain' and 'stress_kPa'");
        }
        continue;
      }
      if (fields.size() != 2) {
        throw std::runtime_error(where + "without a header, expected 2 columns strain,stress_kPa");
      }
      strain_col = 0;
      stress_col = 1;
    }
    const auto need = static_cast<std::size_t>(std::max(strain_col, stress_col)) + 1;
    // A row whose stress cell is empty (Table A-0-7 has one, lost in the OCR) is skipped and
    // counted, not guessed.
    const auto stress_index = static_cast<std::size_t>(stress_col);
    if (fields.size() == need - 1 || (fields.size() >= need && fields[stress_index].empty())) {
      ++table.skipped_rows;
      continue;
    }
    if (fields.size() < need) {
      throw std::runtime_error(where + "expected at least " + std::to_string(need) +
                               " columns, got " + std::to_string(fields.size()));
    }
    double strain = 0;
    double stress = 0;
    if (!common::parse_number(common::trim_spaces(fields[static_cast<std::size_t>(strain_col)]),
                              strain) ||
        strain < 0 || strain >= 1) {
      throw std::runtime_error(where + "strain must be a number in [0, 1), got '" +
                               fields[static_cast<std::size_t>(strain_col)] + "'");
    }
    if (!common::parse_number(common::trim_spaces(fields[static_cast<std::size_t>(stress_col)]),
                              stress)) {
      throw std::runtime_error(where + "stress is not a number: '" +
                               fields[static_cast<std::size_t>(stress_col)] + "'");
    }
    table.strain.push_back(strain);
    table.stress_kpa.push_back(stress);
  }
  if (table.strain.size() < 4) {
    throw std::runtime_error(origin + ": need at least 4 data rows, got " +
                             std::to_string(table.strain.size()));
  }
  return table;
}

CompressionTable load_compression_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_compression_csv(buffer.str(), path);
}

double r_squared(const OgdenModel& model, const CompressionTable& table) {
  const std::size_t n = table.strain.size();
  double mean = 0;
  for (double s : table.stress_kpa) mean += s;
  mean /= static_cast<double>(n);
  double ss_res = 0;
  double ss_tot = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const double e = model.stress_kpa(table.strain[j]) - table.stress_kpa[j];
    ss_res += e * e;
    ss_tot += (table.stress_kpa[j] - mean) * (table.stress_kpa[j] - mean);
  }
  return ss_tot > 0 ? 1.0 - ss_res / ss_tot : 0.0;
}

OgdenFit fit_ogden(const CompressionTable& table, int terms, StretchConvention convention) {
  if (terms < 1 || terms > 3) throw std::invalid_argument("Ogden fit: terms must be 1, 2 or 3");
  if (table.strain.size() < static_cast<std::size_t>(2 * terms + 1)) {
    throw std::invalid_argument("Ogden fit: too few data points for " + std::to_string(terms) +
                                " terms");
  }
  const Problem problem{table, convention, terms};
  // Exponent grid for the starts; strictly descending tuples so no start is a permutation of
  // another. Values span softening (< 2), stiffening (> 2) and negative exponents.
  static constexpr double kGrid[] = {-4.0, -1.0, -0.1, 1.0, 2.5, 5.0, 10.0, 20.0, 32.0};
  constexpr int kGridSize = static_cast<int>(std::size(kGrid));
  std::vector<std::vector<double>> starts;
  for (int a = 0; a < kGridSize; ++a) {
    if (terms == 1) {
      starts.push_back({kGrid[a]});
      continue;
    }
    for (int b = 0; b < a; ++b) {
      if (terms == 2) {
        starts.push_back({kGrid[a], kGrid[b]});
        continue;
      }
      for (int c = 0; c < b; ++c) starts.push_back({kGrid[a], kGrid[b], kGrid[c]});
    }
  }

  OgdenFit best;
  double best_cost = std::numeric_limits<double>::infinity();
  const auto n = static_cast<Eigen::Index>(table.strain.size());
  for (const auto& alphas : starts) {
    // With the exponents fixed the stress is linear in the mu: solve them by least squares.
    Matrix basis(n, terms);
    Vector target(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      const auto [lambda, sign] = stretch_of(table.strain[static_cast<std::size_t>(j)], convention);
      for (int i = 0; i < terms; ++i)
        basis(j, i) = sign * term_shape(lambda, alphas[static_cast<std::size_t>(i)]);
      target[j] = table.stress_kpa[static_cast<std::size_t>(j)];
    }
    const Vector mu = basis.colPivHouseholderQr().solve(target);
    Vector p(2 * terms);
    for (int i = 0; i < terms; ++i) {
      p[2 * i] = mu[i];
      p[2 * i + 1] = alphas[static_cast<std::size_t>(i)];
    }
    if (!p.allFinite()) continue;
    int iterations = 0;
    const double cost = levenberg_marquardt(p, problem, iterations);
    if (std::isfinite(cost) && cost < best_cost) {
      best_cost = cost;
      best.model = to_model(p, problem);
      best.iterations = iterations;
    }
  }
  best.starts = static_cast<int>(starts.size());
  best.r_squared = r_squared(best.model, table);
  best.rmse_kpa = std::sqrt(2.0 * best_cost / static_cast<double>(n));
  return best;
}

}  // namespace sim
