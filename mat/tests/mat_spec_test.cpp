// The mat as data: the embedded thesis mat, its shipped JSON twin, and clear errors for broken
// mat files.
#include "mat/mat_spec.hpp"

#include <gtest/gtest.h>

#include <array>

using mat::MatSpec;
using mat::MatSpecError;
using mat::Region;

namespace {

std::string error_of(std::string_view text) {
  try {
    MatSpec::from_json_text(text, "test.json");
  } catch (const MatSpecError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST(ThesisMat, HasSeventyTwoSensorsOnATwelveBySixGridEachPlaceOnce) {
  const MatSpec spec = MatSpec::thesis();
  ASSERT_EQ(spec.sensor_count(), 72u);
  int placed = 0;
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) placed += spec.sensor_id_at(row, col) != 0;
  }
  EXPECT_EQ(placed, 72);
  EXPECT_DOUBLE_EQ(spec.element_area_m2(), 0.04 * 0.08);
}

TEST(ThesisMat, PlacesSensorsAsTable46Says) {
  const MatSpec spec = MatSpec::thesis();
  // Table 4-6 (repaired per shared/thesis README): ID 1 at row III, column XII.
  EXPECT_EQ(spec.sensor(1).row, 11);
  EXPECT_EQ(spec.sensor(1).col, 2);
  // ID 10 at row III, column I (bottom of the mat).
  EXPECT_EQ(spec.sensor(10).row, 0);
  EXPECT_EQ(spec.sensor(10).col, 2);
  // ID 29 at row II, column II; its curve is F5 (Table 4-5), the curve measured on it.
  EXPECT_EQ(spec.sensor(29).row, 1);
  EXPECT_EQ(spec.sensor(29).col, 1);
  EXPECT_EQ(spec.curves[static_cast<std::size_t>(spec.sensor(29).curve)].name, "F5");
}

TEST(ThesisMat, RegionsHoldTheSensorCountsOfTheDefaultMap) {
  const MatSpec spec = MatSpec::thesis();
  std::array<int, mat::kRegionCount> counts{};
  for (const auto& s : spec.sensors) ++counts[static_cast<std::size_t>(s.region)];
  EXPECT_EQ(counts, (std::array<int, 5>{12, 10, 10, 20, 20}));
}

TEST(CalibrationCurve, F5IsValidUpToItsFirstMaximumNear646Microsiemens) {
  const MatSpec spec = MatSpec::thesis();
  const auto& f5 = spec.curves[4];
  const double g_max = f5.valid_max_conductance_us(spec.max_force_n);
  EXPECT_NEAR(g_max, 646.0, 2.0);
  EXPECT_NEAR(f5.force_n(g_max), 15.8, 0.2);
}

TEST(CalibrationCurve, AMonotonicCurveIsValidUntilTheForceRangeEnds) {
  const MatSpec spec = MatSpec::thesis();
  const auto& f1 = spec.curves[0];  // derivative never zero
  const double g_max = f1.valid_max_conductance_us(spec.max_force_n);
  EXPECT_NEAR(f1.force_n(g_max), spec.max_force_n, 0.01);
}

TEST(MatFile, ShippedThesisJsonEqualsTheEmbeddedDefault) {
  const MatSpec shipped = MatSpec::load(SEAT_THESIS_MAT_JSON);
  EXPECT_EQ(shipped.to_json_text(), MatSpec::thesis().to_json_text());
}

TEST(MatFile, RoundTripsThroughJson) {
  const MatSpec spec = MatSpec::thesis();
  EXPECT_EQ(MatSpec::from_json_text(spec.to_json_text(), "x").to_json_text(), spec.to_json_text());
}

TEST(MatFile, BrokenFilesSayWhatAndWhere) {
  EXPECT_NE(error_of("{").find("test.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of("[]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"format":"other"})").find("'format'"), std::string::npos);

  std::string text = MatSpec::thesis().to_json_text();
  const auto replace = [](std::string s, const std::string& from, const std::string& to) {
    return s.replace(s.find(from), from.size(), to);
  };
  EXPECT_NE(error_of(replace(text, "\"rows\": 12", "\"rows\": \"twelve\""))
                .find("'rows' has the wrong type"),
            std::string::npos);
  EXPECT_NE(error_of(replace(text, "\"curve\": \"F3\"", "\"curve\": \"F9\""))
                .find("sensors[0]: unknown curve 'F9'"),
            std::string::npos);
  EXPECT_NE(
      error_of(replace(text, "\"region\": \"A1\"", "\"region\": \"A7\"")).find("unknown region"),
      std::string::npos);
  EXPECT_NE(error_of(replace(text, "\"row\": 11", "\"row\": 40")).find("outside the 12 x 6 grid"),
            std::string::npos);
  EXPECT_NE(error_of(replace(text, "\"pitch_along_m\": 0.04", "\"pitch_along_m\": -1"))
                .find("pitch_along_m"),
            std::string::npos);
}

TEST(MatFile, AMissingFileSaysSo) {
  try {
    MatSpec::load("/tmp/no-such-mat.json");
    FAIL();
  } catch (const MatSpecError& error) {
    EXPECT_NE(std::string(error.what()).find("cannot open"), std::string::npos);
  }
}
