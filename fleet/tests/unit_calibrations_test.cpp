#include "fleet/unit_calibrations.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

using fleet::UnitCalibrationStep;

fleet::UnitCalibration ground_set(const std::string& set_id = "12C-1772323110000-4-cal",
                                  std::int64_t created_ms = 1'772'323'110'000) {
  return {.unit = "SU-1042",
          .installed_seat_id = "3B",
          .aircraft_id = "C-GSEA",
          .seat_id = "12C",
          .set_id = set_id,
          .format_version = 1,
          .mat_name = "thesis",
          .created_ms = created_ms,
          .calibration_json =
              R"({"format": "seat-calibration", "gains": [1.0, 0.98], "unit": "SU-1042"})"};
}

TEST(UnitCalibrationJson, AListSurvivesTheRoundTrip) {
  const fleet::UnitCalibrationList list{.aircraft_id = "C-FTJP", .sets = {ground_set()}};
  const auto back = fleet::unit_calibrations_from_json(fleet::unit_calibrations_to_json(list));
  ASSERT_TRUE(back.ok()) << back.to_string();
  EXPECT_EQ(back->aircraft_id, "C-FTJP");
  ASSERT_EQ(back->sets.size(), 1u);
  const fleet::UnitCalibration& s = back->sets[0];
  EXPECT_EQ(s.unit, "SU-1042");
  EXPECT_EQ(s.installed_seat_id, "3B");
  EXPECT_EQ(s.aircraft_id, "C-GSEA");
  EXPECT_EQ(s.seat_id, "12C");
  EXPECT_EQ(s.set_id, "12C-1772323110000-4-cal");
  EXPECT_EQ(s.created_ms, 1'772'323'110'000);
  EXPECT_EQ(s.calibration_json, ground_set().calibration_json);
}

TEST(UnitCalibrationJson, BadInputIsRefusedNamingTheEntryAndField) {
  const auto refused = [](const std::string& text) {
    auto r = fleet::unit_calibrations_from_json(text);
    EXPECT_FALSE(r.ok()) << text;
    return r.ok() ? std::string() : r.error().message;
  };
  EXPECT_NE(refused(R"({"format": "fleet-erasures"})").find("fleet-calibrations"),
            std::string::npos);
  nlohmann::json j = nlohmann::json::parse(
      fleet::unit_calibrations_to_json({.aircraft_id = "C-FTJP", .sets = {ground_set()}}));
  nlohmann::json missing = j;
  missing["calibration_sets"][0].erase("created_ms");
  EXPECT_NE(refused(missing.dump()).find("calibration_sets[0]: missing field 'created_ms'"),
            std::string::npos);
  nlohmann::json bad_unit = j;
  bad_unit["calibration_sets"][0]["unit"] = "su 1";
  EXPECT_NE(refused(bad_unit.dump()).find("unit 'su 1'"), std::string::npos);
  nlohmann::json other_unit = j;
  other_unit["calibration_sets"][0]["calibration_json"] = R"({"unit": "SU-9"})";
  EXPECT_NE(refused(other_unit.dump()).find("does not name unit 'SU-1042'"), std::string::npos);
  nlohmann::json bad_seat = j;
  bad_seat["calibration_sets"][0]["installed_seat_id"] = "0B";
  EXPECT_NE(refused(bad_seat.dump()).find("installed_seat_id '0B'"), std::string::npos);
}

TEST(UnitCalibrationId, TheHubKeepsASetFromElsewhereUnderItsOrigin) {
  EXPECT_EQ(*fleet::imported_set_id("C-GSEA", "12C-1-4-cal"), "C-GSEA/12C-1-4-cal");
  EXPECT_TRUE(fleet::is_imported_set_id("C-GSEA/12C-1-4-cal"));
  EXPECT_FALSE(fleet::is_imported_set_id("12C-1-4-cal"));  // what a seat makes
  EXPECT_FALSE(fleet::imported_set_id("C/GSEA", "12C-1-4-cal").ok());
  EXPECT_FALSE(fleet::imported_set_id("C-GSEA", "").ok());
  EXPECT_FALSE(fleet::imported_set_id("C-GSEA", "a b").ok());
  const auto too_long = fleet::imported_set_id("C-GSEA", std::string(42, 'x'));
  ASSERT_FALSE(too_long.ok());
  EXPECT_NE(too_long.error().message.find("48"), std::string::npos);
  EXPECT_TRUE(fleet::imported_set_id("C-GSEA", std::string(41, 'x')).ok());  // 48 in all
}

TEST(UnitCalibrationPlan, ASetIsImportedOnlyWhenNewerThanWhatTheHubRestoresAndNotHeld) {
  const fleet::UnitCalibration s = ground_set();
  const std::string id = "C-GSEA/" + s.set_id;
  // Nothing of the unit on board: import.
  auto plan = fleet::plan_unit_calibrations({s}, {});
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].step, UnitCalibrationStep::kImport);
  EXPECT_EQ(plan[0].hub_set_id, id);
  // An older set of the unit on board: import. One as recent (made on board later): not.
  EXPECT_EQ(fleet::plan_unit_calibrations(
                {s}, {.restored_created_ms = {{"SU-1042", s.created_ms - 1}}})[0]
                .step,
            UnitCalibrationStep::kImport);
  EXPECT_EQ(
      fleet::plan_unit_calibrations({s}, {.restored_created_ms = {{"SU-1042", s.created_ms}}})[0]
          .step,
      UnitCalibrationStep::kNotNewer);
  // Held under its id: the same document, however spaced and ordered, is held; another is a
  // conflict, never handed over.
  const std::string same = R"({"unit":"SU-1042","gains":[1.0,0.98],"format":"seat-calibration"})";
  EXPECT_EQ(fleet::plan_unit_calibrations({s}, {.documents = {{id, same}}})[0].step,
            UnitCalibrationStep::kHeld);
  const auto conflict = fleet::plan_unit_calibrations(
      {s}, {.restored_created_ms = {{"SU-1042", 0}},
            .documents = {{id, R"({"unit":"SU-1042","gains":[0.5]})"}}});
  EXPECT_EQ(conflict[0].step, UnitCalibrationStep::kConflict);
  EXPECT_NE(conflict[0].note.find("kept"), std::string::npos);
  // A seat-made id of the hub's own is not the imported id: no collision.
  EXPECT_EQ(fleet::plan_unit_calibrations({s}, {.documents = {{s.set_id, "{}"}}})[0].step,
            UnitCalibrationStep::kImport);
  // An id that cannot fit the cabin's: reported, not handed over.
  EXPECT_EQ(fleet::plan_unit_calibrations({ground_set(std::string(45, 'x'))}, {})[0].step,
            UnitCalibrationStep::kUnusable);
}

}  // namespace
