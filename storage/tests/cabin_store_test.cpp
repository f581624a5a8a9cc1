// The hub's domain operations: seats, profiles, exactly-once maintenance records, the due list,
// history filters, calibration sets per seat and the append-only audit log, each with the
// constraint that guards it both in C++ (kInvalidArgument) and in the schema (kConstraint).
#include "storage/cabin_store.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "storage_test_support.hpp"

using storage::AuditEntry;
using storage::CabinStore;
using storage::ErrorCode;
using storage::InsertOutcome;
using storage::kMsPerDay;
using storage::MaintenanceKind;
using storage::Profile;
using storage::ProfileWrite;
using storage::StoredCalibrationSet;
using storage_test::kNowMs;
using storage_test::record;
using storage_test::TempDb;

namespace {

class CabinStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = CabinStore::open(file_.path(), storage_test::hub_options());
    ASSERT_OK(opened);
    store_.emplace(std::move(*opened));
    ASSERT_OK(store_->upsert_seat("12C", "thesis", kNowMs - 30 * kMsPerDay));
  }

  // Raw SQL straight at the schema, to show its constraints hold without the C++ checks.
  storage::Status raw(std::string_view sql) {
    return store_->database().exec_script(sql, "raw test SQL");
  }

  StoredCalibrationSet calibration_set(const std::string& id, const std::string& seat,
                                       const std::string& json) {
    return StoredCalibrationSet{.set_id = id,
                                .seat_id = seat,
                                .format_version = 1,
                                .mat_name = "thesis",
                                .created_ms = kNowMs,
                                .calibration_json = json};
  }

  TempDb file_;
  std::optional<CabinStore> store_;
};

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

// Seats ------------------------------------------------------------------------------------------

TEST(SeatId, AcceptsARowAndALetterAToK) {
  for (const char* id : {"1A", "12C", "99K", "999K", "30I"}) {
    EXPECT_TRUE(storage::validate_seat_id(id).ok()) << id;
  }
}

TEST(SeatId, RejectsOtherTextSayingWhatIsWrong) {
  const std::pair<const char*, const char*> cases[] = {
      {"12c", "upper case"},    {"12L", "letter A..K"}, {"0A", "start with 0"},
      {"012C", "start with 0"}, {"1234A", "length"},    {"C12", "letter A..K"},
      {"", "length"},           {"1 C", "digits"},      {"AA", "digits"}};
  for (const auto& [id, reason] : cases) {
    const storage::Status status = storage::validate_seat_id(id);
    ASSERT_FALSE(status.ok()) << id;
    EXPECT_EQ(status.code(), ErrorCode::kInvalidArgument);
    EXPECT_TRUE(contains(status.error().message, reason)) << status.error().message;
    EXPECT_TRUE(contains(status.error().message, "e.g. 12C"));
  }
}

TEST_F(CabinStoreTest, UpsertSeatWidensFirstAndLastSeenAndKeepsTheLatestMatName) {
  ASSERT_OK(store_->upsert_seat("12C", "thesis-v2", kNowMs));
  ASSERT_OK(store_->upsert_seat("12C", "stale", kNowMs - 40 * kMsPerDay));  // a late message
  auto seat = store_->seat("12C");
  ASSERT_OK(seat);
  EXPECT_EQ(seat->first_seen_ms, kNowMs - 40 * kMsPerDay);
  EXPECT_EQ(seat->last_seen_ms, kNowMs);
  EXPECT_EQ(seat->mat_name, "thesis-v2");
}

TEST_F(CabinStoreTest, ListsSeatsInCabinOrder) {
  for (const char* id : {"2A", "1B", "1A", "30K", "3C"}) {
    ASSERT_OK(store_->upsert_seat(id, "thesis", kNowMs));
  }
  auto seats = store_->seats();
  ASSERT_OK(seats);
  std::vector<std::string> ids;
  for (const auto& seat : *seats) ids.push_back(seat.seat_id);
  EXPECT_EQ(ids, (std::vector<std::string>{"1A", "1B", "2A", "3C", "12C", "30K"}));
}

TEST_F(CabinStoreTest, AnUnknownSeatIsNotFoundAndABadIdIsInvalid) {
  EXPECT_EQ(store_->seat("14A").code(), ErrorCode::kNotFound);
  EXPECT_EQ(store_->seat("14a").code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(store_->upsert_seat("14L", "thesis", kNowMs).code(), ErrorCode::kInvalidArgument);
  // The schema refuses it too.
  EXPECT_EQ(raw("INSERT INTO seats VALUES ('14L', 'thesis', 0, 0)").code(), ErrorCode::kConstraint);
}

// Profiles ---------------------------------------------------------------------------------------

TEST_F(CabinStoreTest, StoresAProfileAndSendsItBackWarmForTheNextFlight) {
  const Profile profile{.passenger_id = "p-7f3a",
                        .ideal_model = storage::IdealModel::kMergl,
                        .lumbar_preference = 0.25,
                        .learned_settings_json = R"({ "spring_kpa": [3.1, 2.4], "a": 1 })",
                        .updated_ms = kNowMs};
  EXPECT_EQ(*store_->put_profile(profile), ProfileWrite::kInserted);
  auto stored = store_->profile("p-7f3a");
  ASSERT_OK(stored);
  EXPECT_EQ(stored->ideal_model, storage::IdealModel::kMergl);
  EXPECT_DOUBLE_EQ(stored->lumbar_preference, 0.25);
  EXPECT_EQ(stored->learned_settings_json, R"({"a":1,"spring_kpa":[3.1,2.4]})");  // canonical

  Profile deboarded = profile;
  deboarded.learned_settings_json = R"({"spring_kpa":[3.3,2.2]})";
  deboarded.updated_ms = kNowMs + 3 * storage::kMsPerHour;
  EXPECT_EQ(*store_->put_profile(deboarded), ProfileWrite::kUpdated);
  EXPECT_EQ(store_->profile("p-7f3a")->learned_settings_json, deboarded.learned_settings_json);
}

TEST_F(CabinStoreTest, AnOlderProfileUpdateArrivingLateDoesNotOverwriteANewerOne) {
  Profile profile{.passenger_id = "p-1", .updated_ms = kNowMs};
  profile.learned_settings_json = R"({"v":2})";
  ASSERT_OK(store_->put_profile(profile));
  profile.learned_settings_json = R"({"v":1})";
  profile.updated_ms = kNowMs - 1;
  EXPECT_EQ(*store_->put_profile(profile), ProfileWrite::kKeptNewer);
  EXPECT_EQ(store_->profile("p-1")->learned_settings_json, R"({"v":2})");
}

TEST_F(CabinStoreTest, AProfileWithAnUnknownIdealModelIsRefusedByParseAndBySchema) {
  const auto model = storage::parse_ideal_model("firm");
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(model.error().message, "zenk or mergl"));
  const storage::Status s = raw("INSERT INTO profiles VALUES ('p-2', 'firm', 0.0, '{}', 0)");
  EXPECT_EQ(s.code(), ErrorCode::kConstraint) << s.to_string();
  EXPECT_TRUE(contains(s.error().message, "CHECK constraint failed")) << s.error().message;
}

TEST_F(CabinStoreTest, AProfileWithLumbarOutOfRangeOrBrokenJsonIsInvalid) {
  Profile profile{.passenger_id = "p-3", .lumbar_preference = 1.5};
  auto r = store_->put_profile(profile);
  EXPECT_EQ(r.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(r.error().message, "lumbar_preference")) << r.error().message;
  profile.lumbar_preference = 0;
  profile.learned_settings_json = "{spring";
  r = store_->put_profile(profile);
  EXPECT_EQ(r.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(r.error().message, "learned_settings_json is not JSON"))
      << r.error().message;
  EXPECT_EQ(store_->profile("p-3").code(), ErrorCode::kNotFound);
}

// Maintenance records ----------------------------------------------------------------------------

TEST_F(CabinStoreTest, ARecordForAnUnregisteredSeatViolatesTheForeignKey) {
  auto r =
      store_->record_maintenance(record("14A-b1-1", "14A", MaintenanceKind::kZeroCheck, kNowMs));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.code(), ErrorCode::kConstraint);
  EXPECT_TRUE(contains(r.error().message, "seat 14A is not registered")) << r.error().message;
  EXPECT_TRUE(contains(r.error().message, "FOREIGN KEY")) << r.error().message;
}

TEST_F(CabinStoreTest, ANegativeDurationIsRefusedByTheStoreAndByTheSchema) {
  auto bad = record("12C-b1-1", "12C", MaintenanceKind::kNormalize, kNowMs);
  bad.duration_ms = -5;
  auto r = store_->record_maintenance(bad);
  EXPECT_EQ(r.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(r.error().message, "duration_ms -5 is negative")) << r.error().message;
  const storage::Status s =
      raw("INSERT INTO maintenance_records VALUES "
          "('12C-b1-1', '12C', 'normalize', 0, 10, 1, 'ok', '{}', -5, 0)");
  EXPECT_EQ(s.code(), ErrorCode::kConstraint) << s.to_string();
}

TEST_F(CabinStoreTest, ARecordThatEndsBeforeItStartsOrHasBrokenDetailsIsInvalid) {
  auto bad = record("12C-b1-1", "12C", MaintenanceKind::kNormalize, kNowMs);
  bad.started_ms = bad.finished_ms + 1;
  EXPECT_EQ(store_->record_maintenance(bad).code(), ErrorCode::kInvalidArgument);
  bad = record("12C-b1-1", "12C", MaintenanceKind::kNormalize, kNowMs);
  bad.details_json = R"({"sensors": [)";
  auto r = store_->record_maintenance(bad);
  EXPECT_EQ(r.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(r.error().message, "details_json is not JSON")) << r.error().message;
  EXPECT_EQ(raw("INSERT INTO maintenance_records VALUES "
                "('x', '12C', 'polish', 0, 10, 1, 'ok', '{}', 5, 0)")
                .code(),
            ErrorCode::kConstraint);
}

TEST_F(CabinStoreTest, TheSameRecordStoredTwiceIsADuplicateAndOneRow) {
  const auto r = record("12C-b1-1", "12C", MaintenanceKind::kRecalibrate, kNowMs);
  EXPECT_EQ(*store_->record_maintenance(r), InsertOutcome::kInserted);
  EXPECT_EQ(*store_->record_maintenance(r), InsertOutcome::kDuplicate);
  auto history = store_->history({});
  ASSERT_OK(history);
  ASSERT_EQ(history->size(), 1u);
  EXPECT_EQ((*history)[0].received_ms, kNowMs);
  EXPECT_EQ((*history)[0].details_json, R"({"sensors":[{"gain":1.04,"id":29}]})");
}

TEST_F(CabinStoreTest, AResendWithDifferentJsonSpacingIsStillADuplicate) {
  auto r = record("12C-b1-1", "12C", MaintenanceKind::kRecalibrate, kNowMs);
  ASSERT_OK(store_->record_maintenance(r));
  r.details_json = "{ \"sensors\" : [ { \"gain\" : 1.04, \"id\" : 29 } ] }";
  EXPECT_EQ(*store_->record_maintenance(r), InsertOutcome::kDuplicate);
}

TEST_F(CabinStoreTest, TheSameIdWithOtherContentIsAConflictAndTheStoredRecordStays) {
  auto r = record("12C-b1-1", "12C", MaintenanceKind::kRecalibrate, kNowMs);
  ASSERT_OK(store_->record_maintenance(r));
  r.passed = false;
  r.summary = "sensor 29 out of limits";
  auto again = store_->record_maintenance(r);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.code(), ErrorCode::kConflict);
  EXPECT_TRUE(contains(again.error().message, "12C-b1-1")) << again.error().message;
  EXPECT_TRUE(contains(again.error().message, "passed 1 stored, 0 resent"))
      << again.error().message;
  EXPECT_TRUE(store_->maintenance_record("12C-b1-1")->passed);
}

TEST_F(CabinStoreTest, ARecordMadeWhileTheHubWasDownIsStoredExactlyOnceWhenItReturns) {
  // The seat's outbox: r1 reached the hub but the acknowledgement was lost as the hub went down;
  // r2 was made while the hub was down.
  const auto r1 = record("12C-b7-1", "12C", MaintenanceKind::kZeroCheck, kNowMs - 60'000);
  const auto r2 = record("12C-b7-2", "12C", MaintenanceKind::kPrecondition, kNowMs);
  EXPECT_EQ(*store_->record_maintenance(r1), InsertOutcome::kInserted);
  store_.reset();  // the hub goes down

  auto back = CabinStore::open(file_.path(), storage_test::hub_options(kNowMs + 600'000));
  ASSERT_OK(back);
  // On reconnect the seat resends its whole outbox, in order, and clears what is acknowledged.
  EXPECT_EQ(*back->record_maintenance(r1), InsertOutcome::kDuplicate);
  EXPECT_EQ(*back->record_maintenance(r2), InsertOutcome::kInserted);
  EXPECT_EQ(*back->record_maintenance(r2), InsertOutcome::kDuplicate);  // a second resend
  auto history = back->history({.seat_id = "12C"});
  ASSERT_OK(history);
  ASSERT_EQ(history->size(), 2u);
  EXPECT_EQ((*history)[0].record_id, "12C-b7-1");
  EXPECT_EQ((*history)[0].received_ms, kNowMs);  // first arrival is kept
  EXPECT_EQ((*history)[1].received_ms, kNowMs + 600'000);
}

TEST_F(CabinStoreTest, HistoryFiltersBySeatKindAndTime) {
  ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
  const std::int64_t day = kMsPerDay;
  for (const auto& r : {record("12C-1", "12C", MaintenanceKind::kRecalibrate, kNowMs - 20 * day),
                        record("12C-2", "12C", MaintenanceKind::kZeroCheck, kNowMs - 10 * day),
                        record("12C-3", "12C", MaintenanceKind::kRecalibrate, kNowMs - 1 * day),
                        record("14A-1", "14A", MaintenanceKind::kRecalibrate, kNowMs - 5 * day),
                        record("14A-2", "14A", MaintenanceKind::kFault, kNowMs - 2 * day, false)}) {
    ASSERT_OK(store_->record_maintenance(r));
  }
  const auto ids = [&](const storage::HistoryFilter& filter) {
    std::vector<std::string> out;
    auto history = store_->history(filter);
    EXPECT_TRUE(history.ok()) << history.to_string();
    if (history.ok()) {
      for (const auto& r : *history) out.push_back(r.record_id);
    }
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(ids({}), (V{"12C-1", "12C-2", "14A-1", "14A-2", "12C-3"}));  // by started time
  EXPECT_EQ(ids({.seat_id = "12C"}), (V{"12C-1", "12C-2", "12C-3"}));
  EXPECT_EQ(ids({.kind = MaintenanceKind::kRecalibrate}), (V{"12C-1", "14A-1", "12C-3"}));
  // cabin-ctl history 12C --since <7 days ago> --kind recalibrate
  EXPECT_EQ(
      ids({.seat_id = "12C", .kind = MaintenanceKind::kRecalibrate, .since_ms = kNowMs - 7 * day}),
      (V{"12C-3"}));
  EXPECT_EQ(ids({.since_ms = kNowMs - 11 * day, .until_ms = kNowMs - 3 * day}),
            (V{"12C-2", "14A-1"}));
  EXPECT_EQ(ids({.limit = 2}), (V{"12C-1", "12C-2"}));
  EXPECT_EQ(store_->history({.seat_id = "12c"}).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(store_->history({.limit = 0}).code(), ErrorCode::kInvalidArgument);
}

// Due list ---------------------------------------------------------------------------------------

TEST_F(CabinStoreTest, ASeatThatWasNeverMaintainedIsDueForEveryRoutineProcedure) {
  auto due = store_->due(kNowMs, *storage::parse_age_ms("90d"));
  ASSERT_OK(due);
  ASSERT_EQ(due->size(), 4u);
  for (std::size_t i = 0; i < due->size(); ++i) {
    EXPECT_EQ((*due)[i].seat_id, "12C");
    EXPECT_EQ((*due)[i].kind, storage::kRoutineMaintenance[i]);
    EXPECT_EQ((*due)[i].last_passed_ms, std::nullopt);
  }
}

TEST_F(CabinStoreTest, RecalibratedAHundredDaysAgoIsDueForNinetyDaysAndTenDaysAgoIsNot) {
  ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
  const std::int64_t day = kMsPerDay;
  ASSERT_OK(store_->record_maintenance(
      record("12C-1", "12C", MaintenanceKind::kRecalibrate, kNowMs - 100 * day)));
  ASSERT_OK(store_->record_maintenance(
      record("14A-1", "14A", MaintenanceKind::kRecalibrate, kNowMs - 10 * day)));
  // A failed recalibration is not a recalibration: 14A's last passed one still counts.
  ASSERT_OK(store_->record_maintenance(
      record("14A-2", "14A", MaintenanceKind::kRecalibrate, kNowMs - 1 * day, false)));

  auto due = store_->due(kNowMs, *storage::parse_age_ms("90d"));
  ASSERT_OK(due);
  std::vector<std::string> recalibrate_due;
  for (const auto& item : *due) {
    if (item.kind == MaintenanceKind::kRecalibrate) recalibrate_due.push_back(item.seat_id);
    if (item.seat_id == "12C" && item.kind == MaintenanceKind::kRecalibrate) {
      EXPECT_EQ(item.last_passed_ms, kNowMs - 100 * day);
    }
  }
  EXPECT_EQ(recalibrate_due, (std::vector<std::string>{"12C"}));
  // 3 other procedures never done on each seat + 12C's recalibration.
  EXPECT_EQ(due->size(), 7u);
}

TEST_F(CabinStoreTest, ARecalibrationExactlyNinetyDaysOldIsNotYetOlderThanNinetyDays) {
  ASSERT_OK(store_->record_maintenance(
      record("12C-1", "12C", MaintenanceKind::kRecalibrate, kNowMs - 90 * kMsPerDay)));
  auto due = store_->due(kNowMs, 90 * kMsPerDay);
  ASSERT_OK(due);
  for (const auto& item : *due) EXPECT_NE(item.kind, MaintenanceKind::kRecalibrate);
  due = store_->due(kNowMs + 1, 90 * kMsPerDay);
  ASSERT_OK(due);
  EXPECT_EQ(due->size(), 4u);
}

// Calibration sets -------------------------------------------------------------------------------

TEST_F(CabinStoreTest, CalibrationVersionsCountUpPerSeatAndTheLatestIsTheNewest) {
  ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
  EXPECT_EQ(store_->save_calibration(calibration_set("c1", "12C", R"({"g":1})"))->version, 1);
  EXPECT_EQ(store_->save_calibration(calibration_set("c2", "14A", R"({"g":2})"))->version, 1);
  EXPECT_EQ(store_->save_calibration(calibration_set("c3", "12C", R"({"g":3})"))->version, 2);

  auto latest = store_->latest_calibration("12C");
  ASSERT_OK(latest);
  EXPECT_EQ(latest->version, 2);
  EXPECT_EQ(latest->set_id, "c3");
  EXPECT_EQ(latest->calibration_json, R"({"g":3})");
  EXPECT_EQ(latest->received_ms, kNowMs);
  EXPECT_EQ(store_->calibration("12C", 1)->set_id, "c1");
  EXPECT_EQ(store_->calibration("12C", 3).code(), ErrorCode::kNotFound);

  auto versions = store_->calibration_versions("12C");
  ASSERT_OK(versions);
  ASSERT_EQ(versions->size(), 2u);
  EXPECT_EQ((*versions)[0].version, 1);
  EXPECT_EQ((*versions)[1].set_id, "c3");
}

// Seat units -------------------------------------------------------------------------------------

TEST_F(CabinStoreTest, ASetKeepsTheUnitItsDocumentNamesAndTheUnitsLatestIsFoundAnywhere) {
  ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
  ASSERT_OK(store_->save_calibration(calibration_set("c1", "12C", R"({"g":1,"unit":"SU-7"})")));
  ASSERT_OK(store_->save_calibration(calibration_set("c2", "12C", R"({"g":2})")));
  EXPECT_EQ(store_->latest_calibration("12C")->unit_serial, "");
  EXPECT_EQ(store_->calibration("12C", 1)->unit_serial, "SU-7");
  EXPECT_EQ(store_->latest_unit_calibration("SU-7")->set_id, "c1");
  EXPECT_EQ(store_->latest_unit_calibration("SU-8").code(), ErrorCode::kNotFound);
  // The unit moved to 14A and was normalized there: its newest set, whichever the seat.
  ASSERT_OK(store_->save_calibration(calibration_set("c3", "14A", R"({"g":3,"unit":"SU-7"})")));
  EXPECT_EQ(store_->latest_unit_calibration("SU-7")->set_id, "c3");

  auto bad = store_->save_calibration(calibration_set("c4", "12C", R"({"unit":"su 7"})"));
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(contains(bad.error().message, "unit serial \"su 7\" must start with"))
      << bad.error().message;
  bad = store_->save_calibration(calibration_set("c5", "12C", R"({"unit":7})"));
  ASSERT_FALSE(bad.ok());
  EXPECT_TRUE(contains(bad.error().message, "\"unit\" is not a string")) << bad.error().message;
}

TEST_F(CabinStoreTest, InstallingAUnitEndsTheSeatsAndTheUnitsOpenInstallations) {
  ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
  auto first = store_->install_unit("12C", "SU-A", kNowMs);
  ASSERT_OK(first);
  EXPECT_TRUE(first->changed);
  EXPECT_TRUE(first->ended.empty());
  // Heard again at the same seat (every agent start): nothing changes.
  auto again = store_->install_unit("12C", "SU-A", kNowMs + 10);
  ASSERT_OK(again);
  EXPECT_FALSE(again->changed);
  EXPECT_EQ(again->installed.installation_id, first->installed.installation_id);

  ASSERT_OK(store_->install_unit("14A", "SU-B", kNowMs + 20));
  // SU-A moves to 14A: its 12C installation and SU-B's at 14A end.
  auto moved = store_->install_unit("14A", "SU-A", kNowMs + 100);
  ASSERT_OK(moved);
  EXPECT_TRUE(moved->changed);
  ASSERT_EQ(moved->ended.size(), 2u);
  for (const storage::Installation& e : moved->ended) EXPECT_EQ(e.to_ms, kNowMs + 100);

  auto current = store_->current_installations();
  ASSERT_OK(current);
  ASSERT_EQ(current->size(), 1u);
  EXPECT_EQ((*current)[0].seat_id, "14A");
  EXPECT_EQ((*current)[0].unit_serial, "SU-A");
  auto history = store_->unit_history("SU-A");
  ASSERT_OK(history);
  ASSERT_EQ(history->size(), 2u);
  EXPECT_EQ((*history)[0].seat_id, "12C");
  EXPECT_EQ((*history)[0].to_ms, kNowMs + 100);
  EXPECT_EQ((*history)[1].seat_id, "14A");
  EXPECT_FALSE((*history)[1].to_ms);

  EXPECT_EQ(store_->install_unit("3F", "SU-C", kNowMs).code(), ErrorCode::kConstraint);
  EXPECT_EQ(store_->install_unit("12C", "", kNowMs).code(), ErrorCode::kInvalidArgument);
  // The schema holds without the C++ checks: one open installation per seat.
  EXPECT_FALSE(raw("INSERT INTO seat_installations (unit_serial, seat_id, from_ms) "
                   "VALUES ('SU-Z', '14A', 1)")
                   .ok());
  EXPECT_FALSE(raw("INSERT INTO seat_installations (unit_serial, seat_id, from_ms) "
                   "VALUES ('su', '12C', 1)")
                   .ok());
}

TEST_F(CabinStoreTest, AReplacedSeatComputerGetsItsMatCalibrationBack) {
  const std::string blob = R"({"format":1,"gains":[1.02,0.97],"curves":["F1","F5"]})";
  ASSERT_OK(store_->save_calibration(calibration_set("12C-b1-cal", "12C", blob)));
  store_.reset();

  // The new seat computer in 12C has no calibration of its own; the hub (a new process) has it.
  auto hub = CabinStore::open(file_.path());
  ASSERT_OK(hub);
  auto latest = hub->latest_calibration("12C");
  ASSERT_OK(latest);
  EXPECT_EQ(latest->set_id, "12C-b1-cal");
  EXPECT_EQ(latest->mat_name, "thesis");
  EXPECT_EQ(nlohmann::json::parse(latest->calibration_json), nlohmann::json::parse(blob));
}

TEST_F(CabinStoreTest, AResentCalibrationSetIsADuplicateWithItsVersionAndOtherContentConflicts) {
  const auto set = calibration_set("c1", "12C", R"({"g":1})");
  ASSERT_OK(store_->save_calibration(set));
  auto again = store_->save_calibration(set);
  ASSERT_OK(again);
  EXPECT_EQ(again->outcome, InsertOutcome::kDuplicate);
  EXPECT_EQ(again->version, 1);
  auto other = store_->save_calibration(calibration_set("c1", "12C", R"({"g":2})"));
  EXPECT_EQ(other.code(), ErrorCode::kConflict);
  EXPECT_EQ(store_->calibration_versions("12C")->size(), 1u);
}

TEST_F(CabinStoreTest, ASeatWithoutCalibrationIsNotFoundAndAnUnknownSeatCannotHaveOne) {
  EXPECT_EQ(store_->latest_calibration("12C").code(), ErrorCode::kNotFound);
  auto r = store_->save_calibration(calibration_set("c9", "14A", "{}"));
  EXPECT_EQ(r.code(), ErrorCode::kConstraint);
  EXPECT_TRUE(contains(r.error().message, "seat 14A is not registered")) << r.error().message;
  EXPECT_EQ(store_->save_calibration(calibration_set("c9", "12C", "not json")).code(),
            ErrorCode::kInvalidArgument);
}

// Audit log --------------------------------------------------------------------------------------

TEST_F(CabinStoreTest, TheAuditLogIsQueriedByTimeRangeKindAndSeat) {
  const std::int64_t t = kNowMs;
  const AuditEntry entries[] = {
      {.time_ms = t, .actor = "hub", .kind = "phase", .detail = "taxi"},
      {.time_ms = t + 10,
       .actor = "safety",
       .kind = "lockout",
       .seat_id = "12C",
       .detail = "air-spring over pressure"},
      {.time_ms = t + 20,
       .actor = "crew:FA2",
       .kind = "ack",
       .seat_id = "12C",
       .detail = "lockout seen"},
      {.time_ms = t + 30, .actor = "hub", .kind = "phase", .detail = "takeoff"},
  };
  std::int64_t last_id = 0;
  for (const auto& entry : entries) {
    auto id = store_->append_audit(entry);
    ASSERT_OK(id);
    EXPECT_GT(*id, last_id);
    last_id = *id;
  }
  const auto details = [&](const storage::AuditFilter& filter) {
    std::vector<std::string> out;
    auto found = store_->audit(filter);
    EXPECT_TRUE(found.ok()) << found.to_string();
    if (found.ok()) {
      for (const auto& e : *found) out.push_back(e.detail);
    }
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(details({.kind = "phase"}), (V{"taxi", "takeoff"}));
  EXPECT_EQ(details({.seat_id = "12C"}), (V{"air-spring over pressure", "lockout seen"}));
  EXPECT_EQ(details({.since_ms = t + 10, .until_ms = t + 30}),
            (V{"air-spring over pressure", "lockout seen"}));
  auto all = store_->audit({});
  ASSERT_OK(all);
  ASSERT_EQ(all->size(), 4u);
  EXPECT_EQ((*all)[1].actor, "safety");
  EXPECT_EQ((*all)[1].seat_id, "12C");
  EXPECT_EQ((*all)[0].seat_id, std::nullopt);
}

TEST_F(CabinStoreTest, TheAuditLogRefusesUpdatesAndDeletes) {
  ASSERT_OK(store_->append_audit(
      {.time_ms = kNowMs, .actor = "hub", .kind = "phase", .detail = "cruise"}));
  for (const char* sql : {"UPDATE audit_log SET detail = 'landing'", "DELETE FROM audit_log"}) {
    const storage::Status s = raw(sql);
    EXPECT_EQ(s.code(), ErrorCode::kConstraint) << sql;
    EXPECT_TRUE(contains(s.error().message, "append-only")) << s.error().message;
  }
  EXPECT_EQ(store_->audit({})->at(0).detail, "cruise");
}

TEST_F(CabinStoreTest, AnAuditEntryNeedsAnActorALowerCaseKindAndAValidSeat) {
  EXPECT_EQ(store_->append_audit({.time_ms = kNowMs, .actor = "", .kind = "phase"}).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(store_->append_audit({.time_ms = kNowMs, .actor = "hub", .kind = "Phase"}).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(
      store_->append_audit({.time_ms = kNowMs, .actor = "hub", .kind = "ack", .seat_id = "12Z"})
          .code(),
      ErrorCode::kInvalidArgument);
  // A seat the hub never registered is fine in the audit log: it records what was said.
  ASSERT_OK(store_->append_audit(
      {.time_ms = kNowMs, .actor = "crew:FA1", .kind = "command", .seat_id = "40K"}));
}

// Transactions across calls ----------------------------------------------------------------------

TEST_F(CabinStoreTest, CallsInsideAnUncommittedTransactionAreAllUndone) {
  {
    auto txn = store_->begin();
    ASSERT_OK(txn);
    ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
    ASSERT_OK(store_->append_audit(
        {.time_ms = kNowMs, .actor = "hub", .kind = "assign", .seat_id = "14A"}));
  }
  EXPECT_EQ(store_->seat("14A").code(), ErrorCode::kNotFound);
  EXPECT_TRUE(store_->audit({})->empty());
  {
    auto txn = store_->begin();
    ASSERT_OK(txn);
    ASSERT_OK(store_->upsert_seat("14A", "thesis", kNowMs));
    ASSERT_OK(store_->record_maintenance(
        record("14A-1", "14A", MaintenanceKind::kZeroCheck, kNowMs)));  // a savepoint inside
    ASSERT_OK(txn->commit());
  }
  ASSERT_OK(store_->seat("14A"));
  ASSERT_OK(store_->maintenance_record("14A-1"));
}
