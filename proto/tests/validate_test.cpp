// Incoming messages are checked before use: NaN and out-of-range values, unknown enum values,
// bad seat ids and empty ids give a clear error; good messages give none.
#include "proto/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proto/samples.hpp"
#include "storage/cabin_store.hpp"

namespace {

using ::testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(ValidateSeatId, ARowThenASeatLetterAToK) {
  EXPECT_TRUE(proto::is_valid_seat_id("1A"));
  EXPECT_TRUE(proto::is_valid_seat_id("12C"));
  EXPECT_TRUE(proto::is_valid_seat_id("101K"));
  EXPECT_FALSE(proto::is_valid_seat_id(""));
  EXPECT_FALSE(proto::is_valid_seat_id("A12"));
  EXPECT_FALSE(proto::is_valid_seat_id("12c"));
  EXPECT_FALSE(proto::is_valid_seat_id("12 C"));
  EXPECT_FALSE(proto::is_valid_seat_id("123456789"));
  EXPECT_FALSE(proto::is_valid_seat_id("12Z"));  // no seat letter beyond K
  EXPECT_FALSE(proto::is_valid_seat_id("012C"));
  EXPECT_FALSE(proto::is_valid_seat_id("12CD"));
}

// The hub stores what DDS lets through: the two rules must be one.
TEST(ValidateSeatId, TheSameRuleAsTheDatabase) {
  for (const char* id : {"1A", "9K", "12C", "101K", "999A", "", "A", "1", "0A", "012C", "12c",
                         "12L", "12Z", "1000A", "12CD", "1 A", "12-C", "1\tA"}) {
    EXPECT_EQ(proto::is_valid_seat_id(id), storage::validate_seat_id(id).ok()) << "'" << id << "'";
  }
}

TEST(ValidateCabinState, DefaultsAreValid) {
  EXPECT_EQ(proto::validate(proto::make_cabin_state(0)), "");
}

TEST(ValidateCabinState, PressureIsCheckedOnlyWhenValid) {
  cabin::CabinState s = proto::make_cabin_state(0);
  s.cabin_pressure_kpa(kNaN);
  EXPECT_EQ(proto::validate(s), "");  // not valid: not used
  s.cabin_pressure_valid(true);
  EXPECT_THAT(proto::validate(s), HasSubstr("cabin_pressure_kpa = nan kPa is not a finite number"));
  s.cabin_pressure_kpa(200.0F);
  s.cabin_altitude_ft(0.0F);
  EXPECT_THAT(proto::validate(s), HasSubstr("cabin_pressure_kpa = 200 kPa is outside [15, 130]"));
}

TEST(ValidateCabinState, UnknownEnumAndInconsistentLockoutAreRefused) {
  cabin::CabinState s = proto::make_cabin_state(0);
  s.phase(static_cast<cabin::FlightPhase>(17));
  EXPECT_EQ(proto::validate(s), "CabinState: phase = 17 is not a known value");
  s = proto::make_cabin_state(0);
  s.lockout_active(true);
  EXPECT_EQ(proto::validate(s), "CabinState: lockout_active and lockout_reason disagree");
  s = proto::make_cabin_state(0);
  s.proto_version(1);
  EXPECT_EQ(proto::validate(s), "CabinState: proto_version 1 is not 2");
  s = proto::make_cabin_state(0);
  s.hub_alarms(cabin::HUB_ALARM_ALL);
  EXPECT_EQ(proto::validate(s), "");
  s.hub_alarms(cabin::HUB_ALARM_STORAGE | 0x100U);
  EXPECT_EQ(proto::validate(s), "CabinState: hub_alarms has unknown bits 256");
}

TEST(ValidateSeatCommand, TimesFarApartAreRefusedWithoutOverflow) {
  cabin::SeatCommand c;
  c.seat_id("12C");
  c.command_id("hub-1-1");
  c.kind(cabin::CMD_RESET_FAULT);
  c.issued_ms(std::numeric_limits<std::int64_t>::min() + 1);
  c.valid_until_ms(std::numeric_limits<std::int64_t>::max() - 1);  // found by cdr_sample_fuzz
  // Refused (the first reason is the negative time); under UBSan the lifetime check that
  // follows must not overflow either.
  EXPECT_THAT(proto::validate(c), HasSubstr("issued_ms"));
  c.issued_ms(1'772'323'200'000);
  EXPECT_THAT(proto::validate(c), HasSubstr("more than an hour after issued_ms"));
}

TEST(ValidateSeatStatus, NaNAirSpringIsRefusedWithTheField) {
  cabin::SeatStatus s = proto::make_seat_status("12C", 0);
  EXPECT_EQ(proto::validate(s), "");
  s.air_spring_kpa({1.0F, kNaN});
  EXPECT_EQ(proto::validate(s),
            "SeatStatus 12C: air_spring_kpa[1] = nan kPa is not a finite number");
}

TEST(ValidateSeatStatus, UnknownSeatModeFaultBitsAndSeatIdsAreRefused) {
  cabin::SeatStatus s = proto::make_seat_status("12C", 0);
  s.mode(static_cast<cabin::SeatMode>(9));
  EXPECT_THAT(proto::validate(s), HasSubstr("mode = 9 is not a known value"));
  s = proto::make_seat_status("12C", 0);
  s.faults(0x80000000u);
  EXPECT_THAT(proto::validate(s), HasSubstr("faults has unknown bits"));
  s = proto::make_seat_status("", 0);
  EXPECT_THAT(proto::validate(s), HasSubstr("seat_id '' is not a seat id"));
  s = proto::make_seat_status("12C", 0);
  s.region_share({0.1F, 0.1F, 0.1F, 1.5F, 0.1F});
  EXPECT_THAT(proto::validate(s), HasSubstr("region_share[3] = 1.5 is outside [0, 1]"));
  s = proto::make_seat_status("12C", 0);
  s.seat_cabin_pressure_valid(true);
  s.seat_cabin_pressure_kpa(5.0F);
  EXPECT_THAT(proto::validate(s), HasSubstr("seat_cabin_pressure_kpa"));
}

TEST(ValidatePressureMap, SizeMustMatchRowsTimesCols) {
  cabin::SeatPressureMap m;
  m.seat_id("3A");
  m.rows(12);
  m.cols(6);
  m.pressure_kpa().assign(72, 2.0F);
  EXPECT_EQ(proto::validate(m), "");
  m.pressure_kpa().pop_back();
  EXPECT_THAT(proto::validate(m), HasSubstr("pressure_kpa has 71 values, not rows * cols = 72"));
  m.pressure_kpa().push_back(-3.0F);
  EXPECT_THAT(proto::validate(m), HasSubstr("pressure_kpa[71] = -3 kPa is outside"));
}

TEST(ValidateCommand, EachKindChecksItsOwnFields) {
  cabin::SeatCommand c;
  c.seat_id("12C");
  c.command_id("hub-1-1");
  c.kind(cabin::CMD_CLEAR_PASSENGER);
  c.issued_ms(10);
  c.valid_until_ms(5000);
  EXPECT_EQ(proto::validate(c), "");

  c.command_id("");
  EXPECT_THAT(proto::validate(c), HasSubstr("command_id '' is empty"));
  c.command_id("hub-1-1");

  c.kind(cabin::CMD_ASSIGN_PASSENGER);  // profile still empty
  EXPECT_THAT(proto::validate(c), HasSubstr("PassengerProfile"));
  c.profile().passenger_id("p-1");
  c.profile().learned_air_spring_kpa({7.0F, 0.0F});
  EXPECT_THAT(proto::validate(c), HasSubstr("learned_air_spring_kpa[0] = 7 kPa is outside [0, 6]"));
  c.profile().learned_air_spring_kpa({2.0F, 0.0F});
  EXPECT_EQ(proto::validate(c), "");

  c.kind(cabin::CMD_SET_MODE);
  c.mode(cabin::MODE_LOCKED);  // only the hub's lockout locks a seat
  EXPECT_THAT(proto::validate(c), HasSubstr("cannot be commanded"));
  c.mode(cabin::MODE_MANUAL);
  c.manual_air_spring_kpa({kNaN, 1.0F});
  EXPECT_THAT(proto::validate(c), HasSubstr("manual_air_spring_kpa[0] = nan"));

  c.kind(cabin::CMD_START_MAINTENANCE);
  c.maintenance(cabin::MAINT_FINDING);
  EXPECT_THAT(proto::validate(c), HasSubstr("not a procedure a seat can start"));

  c.kind(cabin::CMD_RESET_FAULT);
  c.fault_mask(0);
  EXPECT_THAT(proto::validate(c), HasSubstr("fault_mask is empty"));
  c.fault_mask(cabin::FAULT_DEPRESSURIZATION);
  EXPECT_EQ(proto::validate(c), "");

  c.valid_until_ms(5);
  EXPECT_THAT(proto::validate(c), HasSubstr("valid_until_ms is before issued_ms"));
}

TEST(ValidateMaintenance, RecordNeedsIdsOrderedTimesAndAJsonObject) {
  cabin::MaintenanceRecord r;
  r.seat_id("12C");
  r.record_id("12C-1-1");
  r.kind(cabin::MAINT_ZERO_CHECK);
  r.started_ms(100);
  r.finished_ms(200);
  r.details_json("{\"ok\": true}");
  EXPECT_EQ(proto::validate(r), "");
  r.details_json("[1, 2]");
  EXPECT_THAT(proto::validate(r), HasSubstr("details_json is not a JSON object"));
  r.details_json("");
  r.finished_ms(50);
  EXPECT_THAT(proto::validate(r), HasSubstr("finished_ms is before started_ms"));
  r.finished_ms(200);
  r.record_id("");
  EXPECT_THAT(proto::validate(r), HasSubstr("record_id '' is empty"));

  cabin::MaintenanceAck ack;
  ack.seat_id("12C");
  ack.record_id("12C-1-1");
  EXPECT_EQ(proto::validate(ack), "");
  ack.message("bad\nline");
  EXPECT_THAT(proto::validate(ack), HasSubstr("control characters"));
}

TEST(ValidateCommandResult, NeedsSeatAndCommand) {
  cabin::CommandResult r;
  r.seat_id("12C");
  r.command_id("hub-1-1");
  r.ok(true);
  EXPECT_EQ(proto::validate(r), "");
  r.seat_id("x");
  EXPECT_THAT(proto::validate(r), HasSubstr("is not a seat id"));
}

}  // namespace

namespace {

cabin::CalibrationSetMsg calibration_set() {
  return proto::make_calibration_set("12C", "12C-1700000000000-4", 1'700'000'000'000,
                                     proto::minimal_calibration_json());
}

TEST(ValidateCalibration, AGoodSetPassesAndItsIdsAndTimesAreChecked) {
  cabin::CalibrationSetMsg m = calibration_set();
  EXPECT_EQ(m.set_id().to_string(), "12C-1700000000000-4-cal");
  EXPECT_EQ(proto::validate(m), "");
  m.set_id("");
  EXPECT_THAT(proto::validate(m), HasSubstr("set_id '' is empty"));
  m = calibration_set();
  m.seat_id("12Z");
  EXPECT_THAT(proto::validate(m), HasSubstr("is not a seat id"));
  m = calibration_set();
  m.created_ms(-1);
  EXPECT_THAT(proto::validate(m), HasSubstr("created_ms = -1 ms is negative"));
  m = calibration_set();
  m.format_version(0);
  EXPECT_THAT(proto::validate(m), HasSubstr("format_version must be 1 or more"));
}

TEST(ValidateCalibration, TheDocumentMustBeASeatCalibrationOfThatMatAndVersion) {
  cabin::CalibrationSetMsg m = calibration_set();
  m.calibration_json("{\"format\": \"seat-calibration\", ");
  EXPECT_THAT(proto::validate(m), HasSubstr("calibration_json is not valid JSON"));
  m.calibration_json("[1, 2]");
  EXPECT_THAT(proto::validate(m), HasSubstr("not a JSON object"));
  m.calibration_json("");
  EXPECT_THAT(proto::validate(m), HasSubstr("calibration_json is empty"));
  m.calibration_json(proto::minimal_calibration_json("lab-mat"));
  EXPECT_THAT(proto::validate(m), HasSubstr("\"mat\" is 'lab-mat', not mat_name 'thesis'"));
  m = calibration_set();
  m.format_version(2);
  EXPECT_THAT(proto::validate(m), HasSubstr("\"version\" is not format_version 2"));
  m = calibration_set();
  m.calibration_json(R"({"format":"something-else","version":1,"mat":"thesis"})");
  EXPECT_THAT(proto::validate(m), HasSubstr("\"format\" is 'something-else'"));
  m.calibration_json(R"({"format":"seat-calibration","version":1,"mat":"thesis","curves":[]})");
  EXPECT_THAT(proto::validate(m), HasSubstr("\"load_points_n\" is missing or empty"));
}

TEST(ValidateCalibration, ANanGainPrintedAsNullIsRefusedWithItsPath) {
  // nlohmann::json prints NaN and infinities as null: that is how a NaN arrives.
  cabin::CalibrationSetMsg m = proto::make_calibration_set(
      "12C", "12C-1-1", 5, proto::minimal_calibration_json("thesis", "x", std::nan("")));
  EXPECT_THAT(proto::validate(m), HasSubstr("calibration_json: sensors[0].gains[0] is null"));
  m.calibration_json(R"({"format":"seat-calibration","version":1,"mat":"thesis",
      "load_points_n":[1e999],"curves":[1],"sensors":[1]})");
  EXPECT_THAT(proto::validate(m), HasSubstr("not valid JSON")) << "the parser refuses overflow";
}

TEST(ValidateCalibration, AnOversizedOrDeeplyNestedDocumentIsRefusedWithoutCrashing) {
  cabin::CalibrationSetMsg m = calibration_set();
  // A sender that did not check the bound: the bounded string keeps CALIBRATION_JSON_MAX bytes.
  std::string big = proto::minimal_calibration_json();
  big.insert(1, "\"pad\":\"" + std::string(cabin::CALIBRATION_JSON_MAX, 'x') + "\",");
  m.calibration_json(big);
  EXPECT_EQ(m.calibration_json().size(), cabin::CALIBRATION_JSON_MAX);
  EXPECT_THAT(proto::validate(m), HasSubstr("at CALIBRATION_JSON_MAX: cut off"));
  // 10,000 levels of arrays: refused by the depth bound, not by a stack overflow.
  std::string deep = R"({"format":"seat-calibration","version":1,"mat":"thesis",)"
                     R"("load_points_n":[1],"curves":[1],"sensors":[)" +
                     std::string(10'000, '[') + std::string(10'000, ']') + "]}";
  m.calibration_json(deep);
  EXPECT_THAT(proto::validate(m), HasSubstr("nests deeper than 8 levels"));
  EXPECT_EQ(proto::check_calibration_json(proto::minimal_calibration_json(), 1, "thesis"), "");
}

TEST(ValidateCalibration, AckRequestAndRestore) {
  cabin::CalibrationAck ack;
  ack.seat_id("12C");
  ack.set_id("12C-1-1-cal");
  ack.stored(true);
  ack.version(0);
  EXPECT_THAT(proto::validate(ack), HasSubstr("a stored set has version 1 or more"));
  ack.version(3);
  EXPECT_EQ(proto::validate(ack), "");

  cabin::CalibrationRequest q;
  q.seat_id("12C");
  q.request_id("12C-1700000000000-req");
  q.mat_name("thesis");
  EXPECT_EQ(proto::validate(q), "");
  q.mat_name("");
  EXPECT_THAT(proto::validate(q), HasSubstr("mat_name '' is empty or has control characters"));
  q.mat_name("thesis mat, unit 7");
  EXPECT_EQ(proto::validate(q), "") << "a mat name may have spaces";

  cabin::CalibrationRestore r;
  r.seat_id("12C");
  r.request_id("12C-1700000000000-req");
  r.found(false);
  r.message("no calibration set stored for seat 12C");
  EXPECT_EQ(proto::validate(r), "") << "nothing found: the set fields are not looked at";
  r.found(true);
  EXPECT_THAT(proto::validate(r), HasSubstr("set_id '' is empty"));
  r.set_id("12C-1-1-cal");
  r.version(1);
  r.format_version(1);
  r.mat_name("thesis");
  r.calibration_json(proto::minimal_calibration_json("thesis", "x", std::nan("")));
  EXPECT_THAT(proto::validate(r), HasSubstr("sensors[0].gains[0] is null"));
  r.calibration_json(proto::minimal_calibration_json());
  EXPECT_EQ(proto::validate(r), "");
}

}  // namespace
