// Incoming messages are checked before use: NaN and out-of-range values, unknown enum values,
// bad seat ids and empty ids give a clear error; good messages give none.
#include "proto/validate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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
  s.proto_version(2);
  EXPECT_EQ(proto::validate(s), "CabinState: proto_version 2 is not 1");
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
