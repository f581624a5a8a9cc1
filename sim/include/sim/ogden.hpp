// The Ogden hyperelastic model in uniaxial compression (thesis Eq. 3-51, §5.2.1, Table 5-1) and
// its fit by nonlinear least squares (Levenberg-Marquardt, Eigen) to a stress-strain table such
// as thesis Table A-0-7. The seat model uses it as the backrest's constitutive law.
//
//   sim::OgdenModel gel = sim::OgdenModel::thesis_foam_gel();        // Table 5-1, PU + gel
//   double p_kpa = gel.stress_kpa(0.10);                              // ~4.0 kPa at 10 % strain
//   sim::CompressionTable t = sim::load_compression_csv("data.csv");  // throws "FILE:LINE: ..."
//   sim::OgdenFit fit = sim::fit_ogden(t, /*terms=*/3);               // fit.model, fit.r_squared
//
// Stretch convention: the thesis's parameters (HyperFit) reproduce Table A-0-7 only when the
// compressive strain e is entered as a stretch lambda = 1 + e (kThesis); with the physical
// lambda = 1 - e (kCompression) the same parameters give 8.7 kPa instead of 20 kPa at e = 0.185.
// Both are offered; docs/simulator.md explains why the seat model uses kThesis.
#pragma once

#include <string>
#include <vector>

namespace sim {

enum class StretchConvention { kThesis, kCompression };

struct OgdenTerm {
  double mu_kpa = 0;
  double alpha = 0;
};

struct OgdenModel {
  std::vector<OgdenTerm> terms;
  StretchConvention convention = StretchConvention::kThesis;

  // Table 5-1: PU foam alone, and PU foam with ballistic gel (the tissue analogue).
  static OgdenModel thesis_foam();
  static OgdenModel thesis_foam_gel();

  // Nominal compressive stress (force over undeformed area, kPa, positive in compression) at a
  // compressive engineering strain (0 = unloaded, positive = compressed).
  double stress_kpa(double strain) const;
  // d stress / d strain, kPa per unit strain.
  double stiffness_kpa(double strain) const;
  // Small-strain modulus, kPa (3 x the shear modulus 1/2 sum mu_i alpha_i).
  double initial_modulus_kpa() const;
};

struct CompressionTable {
  std::vector<double> strain;      // compressive engineering strain
  std::vector<double> stress_kpa;  // nominal stress
  std::string origin;
  int skipped_rows = 0;  // rows with an empty stress cell
};

// CSV with a header naming the columns "strain" and "stress_kPa" (other columns ignored), or two
// unnamed numeric columns strain,stress. '#' starts a comment; a row with an empty stress cell is
// skipped and counted. Throws std::runtime_error with
// "FILE:LINE: what" on malformed input or fewer than 4 rows.
CompressionTable load_compression_csv(const std::string& path);
CompressionTable parse_compression_csv(const std::string& text, const std::string& origin);

struct OgdenFit {
  OgdenModel model;
  double r_squared = 0;
  double rmse_kpa = 0;
  int iterations = 0;  // Levenberg-Marquardt iterations of the winning start
  int starts = 0;      // multi-start initial guesses tried
};

// Nonlinear least squares on stress residuals, 1 to 3 terms. Deterministic multi-start: each
// start fixes the exponents on a grid, solves the mu linearly, then refines all parameters.
// Throws std::invalid_argument for terms outside 1..3 or a table too small for the terms.
OgdenFit fit_ogden(const CompressionTable& table, int terms,
                   StretchConvention convention = StretchConvention::kThesis);

double r_squared(const OgdenModel& model, const CompressionTable& table);

}  // namespace sim
