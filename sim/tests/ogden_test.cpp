// The Ogden model against thesis Table 5-1 and Table A-0-7, and the least-squares fit.
#include "sim/ogden.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {

std::string data_file() { return std::string(SEAT_SIM_DATA_DIR) + "/compression_foam_gel.csv"; }

TEST(Ogden, table_5_1_reproduces_table_a_0_7_with_the_thesis_stretch) {
  const sim::CompressionTable table = sim::load_compression_csv(data_file());
  EXPECT_EQ(table.strain.size(), 108u);
  EXPECT_EQ(table.skipped_rows, 1);  // the row whose stress the OCR lost
  EXPECT_GT(sim::r_squared(sim::OgdenModel::thesis_foam_gel(), table), 0.99);
  // 20 kPa at 18.5 % strain (last rows of Table A-0-7).
  EXPECT_NEAR(sim::OgdenModel::thesis_foam_gel().stress_kpa(0.1853), 19.9, 0.6);
}

TEST(Ogden, the_physical_compression_stretch_does_not_reproduce_the_table) {
  sim::OgdenModel m = sim::OgdenModel::thesis_foam_gel();
  m.convention = sim::StretchConvention::kCompression;
  // lambda = 1 - e gives 8.7 kPa where the test measured 20 kPa: why the model uses kThesis.
  EXPECT_NEAR(m.stress_kpa(0.185), 8.7, 0.3);
}

TEST(Ogden, stiffness_is_the_derivative_of_stress) {
  for (const auto& model : {sim::OgdenModel::thesis_foam_gel(), sim::OgdenModel::thesis_foam()}) {
    for (double e = 0.01; e < 0.3; e += 0.03) {
      const double h = 1e-6;
      const double numeric = (model.stress_kpa(e + h) - model.stress_kpa(e - h)) / (2 * h);
      EXPECT_NEAR(model.stiffness_kpa(e), numeric, 1e-4 * std::abs(numeric) + 1e-6) << e;
    }
  }
}

TEST(Ogden, fit_reaches_r2_of_0_99_for_one_to_three_terms) {
  const sim::CompressionTable table = sim::load_compression_csv(data_file());
  for (int terms = 1; terms <= 3; ++terms) {
    const sim::OgdenFit fit = sim::fit_ogden(table, terms);
    EXPECT_GE(fit.r_squared, 0.99) << terms;
    EXPECT_EQ(fit.model.terms.size(), static_cast<std::size_t>(terms));
    EXPECT_NEAR(fit.r_squared, sim::r_squared(fit.model, table), 1e-12);
  }
}

TEST(Ogden, fit_recovers_known_parameters_from_clean_data) {
  const sim::OgdenModel truth{{{2.0, 8.0}}, sim::StretchConvention::kThesis};
  sim::CompressionTable table;
  for (int i = 0; i <= 20; ++i) {
    table.strain.push_back(0.01 * i);
    table.stress_kpa.push_back(truth.stress_kpa(0.01 * i));
  }
  const sim::OgdenFit fit = sim::fit_ogden(table, 1);
  EXPECT_NEAR(fit.model.terms[0].mu_kpa, 2.0, 1e-3);
  EXPECT_NEAR(fit.model.terms[0].alpha, 8.0, 1e-3);
  EXPECT_GT(fit.r_squared, 0.999999);
}

TEST(Ogden, csv_errors_name_file_and_line) {
  try {
    sim::parse_compression_csv("strain,stress_kPa\n0.1,1.0\n0.2,abc\n", "t.csv");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:3:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sim::parse_compression_csv("a,b\n1,2\n", "h.csv"), std::runtime_error);
  EXPECT_THROW(sim::parse_compression_csv("strain,stress_kPa\n0.1,1\n", "few.csv"),
               std::runtime_error);
  EXPECT_THROW(sim::fit_ogden(sim::parse_compression_csv("0,0\n0.1,1\n0.2,2\n0.3,3\n", "x"), 4),
               std::invalid_argument);
}

}  // namespace
