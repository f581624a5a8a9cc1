// The generated cabin types round-trip through the generated CDR serializer (the bytes that go on
// the wire), keys are what the IDL says, and bounds hold.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "cabinPubSubTypes.h"
#include "proto/samples.hpp"
#include "proto/topics.hpp"

namespace {

using eprosima::fastrtps::rtps::InstanceHandle_t;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// Serializes with the type's TopicDataType (what a DataWriter does) and back.
template <typename PubSub, typename T>
T round_trip(const T& in, std::uint32_t* bytes = nullptr) {
  PubSub type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<T*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<T*>(&in), &payload));
  if (bytes != nullptr) *bytes = payload.length;
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

template <typename PubSub, typename T>
InstanceHandle_t key_of(const T& sample) {
  PubSub type;
  InstanceHandle_t handle;
  EXPECT_TRUE(type.getKey(const_cast<T*>(&sample), &handle, false));
  return handle;
}

cabin::SeatStatus busy_status() {
  cabin::SeatStatus s = proto::make_seat_status("12C", 1'700'000'000'123);
  s.sample_seq(987654321012ULL);
  s.mode(cabin::MODE_AUTO);
  s.acked_lockout_seq(41);
  s.compressor_off(false);
  s.lockout_compliant(false);
  s.faults(cabin::FAULT_LEAK | cabin::FAULT_MAT_SENSOR);
  s.latched_faults(cabin::FAULT_DEPRESSURIZATION);
  s.air_spring_kpa({2.5F, 1.25F});
  s.seat_cabin_pressure_valid(true);
  s.seat_cabin_pressure_kpa(77.9F);
  s.occupied(true);
  s.passenger_id("p-7f3a");
  s.brd_pct(17.25F);
  s.peak_kpa(17.54F);
  s.contact_area_m2(0.1234F);
  s.region_share({0.08F, 0.02F, 0.02F, 0.3F, 0.3F});
  s.learned_air_spring_kpa({2.0F, 1.0F});
  s.auto_mode_s(3600);
  s.frames_ok(100000);
  s.frames_dropped(3);
  return s;
}

TEST(CabinTypes, VersionConstantIsTwo) { EXPECT_EQ(cabin::CABIN_PROTO_VERSION, 2); }

TEST(CabinTypes, CabinStateRoundTrips) {
  cabin::CabinState s = proto::make_cabin_state(1'700'000'000'000);
  s.sample_seq(12);
  s.phase(cabin::PHASE_LANDING);
  s.lockout_active(true);
  s.lockout_reason(cabin::LOCKOUT_LANDING);
  s.lockout_seq(7);
  s.cabin_pressure_valid(true);
  s.cabin_pressure_kpa(77.9F);
  s.cabin_altitude_ft(7000.0F);
  s.cabin_climb_fpm(-300.0F);
  s.seats_reporting(30);
  s.seats_pending(2);
  EXPECT_EQ((round_trip<cabin::CabinStatePubSubType>(s)), s);
}

TEST(CabinTypes, SeatStatusRoundTripsWithEveryFieldSet) {
  const cabin::SeatStatus s = busy_status();
  const cabin::SeatStatus back = round_trip<cabin::SeatStatusPubSubType>(s);
  EXPECT_EQ(back, s);
  EXPECT_EQ(back.passenger_id().to_string(), "p-7f3a");
  EXPECT_FLOAT_EQ(back.air_spring_kpa()[1], 1.25F);
}

TEST(CabinTypes, PressureMapRoundTripsAtTheThesisMatSizeAndAtTheBound) {
  cabin::SeatPressureMap m;
  m.seat_id("3A");
  m.rows(12);
  m.cols(6);
  for (int i = 0; i < 72; ++i) m.pressure_kpa().push_back(0.25F * static_cast<float>(i));
  EXPECT_EQ((round_trip<cabin::SeatPressureMapPubSubType>(m)), m);
  m.pressure_kpa().assign(cabin::MAP_CELLS_MAX, 1.0F);
  std::uint32_t bytes = 0;
  EXPECT_EQ((round_trip<cabin::SeatPressureMapPubSubType>(m, &bytes)), m);
  // One map fits a single UDP datagram on the cabin network.
  EXPECT_LT(bytes, 64'000u);
}

TEST(CabinTypes, CommandWithProfileRoundTrips) {
  cabin::SeatCommand c;
  c.seat_id("12C");
  c.command_id("hub-1700000000000-17");
  c.kind(cabin::CMD_ASSIGN_PASSENGER);
  c.profile().passenger_id("p-7f3a");
  c.profile().ideal_model(cabin::IDEAL_MERGL);
  c.profile().lumbar_preference(0.25F);
  c.profile().has_learned(true);
  c.profile().learned_air_spring_kpa({2.0F, 1.5F});
  c.profile().flights_learned(4);
  c.issued_ms(10);
  c.valid_until_ms(5010);
  EXPECT_EQ((round_trip<cabin::SeatCommandPubSubType>(c)), c);
}

TEST(CabinTypes, ResultRecordAndAckRoundTrip) {
  cabin::CommandResult r;
  r.seat_id("12C");
  r.command_id("hub-1-1");
  r.kind(cabin::CMD_RESET_FAULT);
  r.ok(false);
  r.message("fault still present: cabin pressure 52.1 kPa");
  EXPECT_EQ((round_trip<cabin::CommandResultPubSubType>(r)), r);

  cabin::MaintenanceRecord rec;
  rec.seat_id("12C");
  rec.record_id("12C-1700000000000-3");
  rec.kind(cabin::MAINT_NORMALIZE);
  rec.started_ms(1000);
  rec.finished_ms(61000);
  rec.duration_ms(60000);
  rec.passed(true);
  rec.summary("normalization: 7 groups within +-12.5 %");
  rec.details_json(std::string("{\"max_error_pct\": 10.29, \"pad\": \"") + std::string(6000, 'x') +
                   "\"}");
  EXPECT_EQ((round_trip<cabin::MaintenanceRecordPubSubType>(rec)), rec);

  cabin::MaintenanceAck ack;
  ack.seat_id("12C");
  ack.record_id("12C-1700000000000-3");
  ack.stored(true);
  EXPECT_EQ((round_trip<cabin::MaintenanceAckPubSubType>(ack)), ack);
}

// A bool byte that is neither 0 nor 1, or an unknown encapsulation: the generated deserialize
// throws Fast CDR's BadParamException, which Fast DDS's reader does not catch. The topic's type
// (TopicTraits::PubSubType) refuses the bytes instead and counts them on this thread.
TEST(CabinTypes, MalformedBytesAreRefusedNotThrown) {
  cabin::MaintenanceAck ack;
  ack.seat_id("12C");
  ack.record_id("12C-1700000000000-3");
  using Checked = proto::TopicTraits<cabin::MaintenanceAck>::PubSubType;
  Checked type;
  const auto bytes_of = [&](bool stored) {
    ack.stored(stored);
    SerializedPayload_t payload(type.getSerializedSizeProvider(&ack)());
    EXPECT_TRUE(type.serialize(&ack, &payload));
    return std::vector<unsigned char>(payload.data, payload.data + payload.length);
  };
  const std::vector<unsigned char> stored = bytes_of(true);
  const std::vector<unsigned char> refused = bytes_of(false);
  ASSERT_EQ(stored.size(), refused.size());
  std::size_t bool_at = 0;
  while (bool_at < stored.size() && stored[bool_at] == refused[bool_at]) ++bool_at;
  ASSERT_LT(bool_at, stored.size());

  const auto payload_of = [](std::vector<unsigned char> bytes) {
    SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(payload.data, bytes.data(), bytes.size());
    payload.length = static_cast<std::uint32_t>(bytes.size());
    return payload;
  };
  std::vector<unsigned char> bad_bool = stored;
  bad_bool[bool_at] = 2;
  std::vector<unsigned char> bad_encapsulation = stored;
  bad_encapsulation[1] = 0x7f;

  proto::take_malformed_samples();
  for (const auto& bytes : {bad_bool, bad_encapsulation}) {
    SerializedPayload_t payload = payload_of(bytes);
    cabin::MaintenanceAck out;
    EXPECT_ANY_THROW(cabin::MaintenanceAckPubSubType().deserialize(&payload, &out));
    EXPECT_FALSE(type.deserialize(&payload, &out));
  }
  const proto::MalformedSamples malformed = proto::take_malformed_samples();
  EXPECT_EQ(malformed.count, 2u);
  EXPECT_EQ(malformed.last_reason.rfind("malformed sample: ", 0), 0u) << malformed.last_reason;
  EXPECT_EQ(proto::take_malformed_samples().count, 0u) << "taking the count clears it";

  SerializedPayload_t good = payload_of(stored);
  cabin::MaintenanceAck out;
  EXPECT_TRUE(type.deserialize(&good, &out));
  EXPECT_TRUE(out.stored());
  EXPECT_EQ(proto::take_malformed_samples().count, 0u);
}

TEST(CabinTypes, CalibrationSetAckRequestAndRestoreRoundTrip) {
  // A full-size document: the bound, not the 72-sensor set, is what must fit.
  std::string doc = proto::minimal_calibration_json();
  doc.insert(
      1, "\"pad\":\"" + std::string(cabin::CALIBRATION_JSON_MAX - doc.size() - 10, 'x') + "\",");
  ASSERT_LT(doc.size(), cabin::CALIBRATION_JSON_MAX);
  cabin::CalibrationSetMsg set = proto::make_calibration_set("12C", "12C-1700000000000-3", 7, doc);
  std::uint32_t bytes = 0;
  EXPECT_EQ((round_trip<cabin::CalibrationSetMsgPubSubType>(set, &bytes)), set);
  // One sample fits a UDP datagram, so Fast DDS never fragments it.
  EXPECT_LT(bytes, 64'000u);
  EXPECT_EQ(set.set_id().to_string(), "12C-1700000000000-3-cal");

  cabin::CalibrationAck ack;
  ack.seat_id("12C");
  ack.set_id(set.set_id());
  ack.stored(true);
  ack.version(4);
  EXPECT_EQ((round_trip<cabin::CalibrationAckPubSubType>(ack)), ack);

  cabin::CalibrationRequest q;
  q.seat_id("12C");
  q.request_id("12C-1700000000000-req");
  q.mat_name("thesis");
  EXPECT_EQ((round_trip<cabin::CalibrationRequestPubSubType>(q)), q);

  cabin::CalibrationRestore r;
  r.seat_id("12C");
  r.request_id(q.request_id());
  r.found(true);
  r.set_id(set.set_id());
  r.version(4);
  r.format_version(1);
  r.mat_name("thesis");
  r.calibration_json(doc);
  EXPECT_EQ((round_trip<cabin::CalibrationRestorePubSubType>(r, &bytes)), r);
  EXPECT_LT(bytes, 64'000u);

  cabin::SeatUnit u;
  u.seat_id("12C");
  u.unit_serial("SU-2231-0457");
  u.mat_name("thesis");
  u.agent_time_ms(1'700'000'000'000);
  EXPECT_EQ((round_trip<cabin::SeatUnitPubSubType>(u)), u);
}

TEST(CabinTypes, FastCdrSerializesAndDeserializesDirectly) {
  // The same bytes by hand with Fast CDR: encapsulation header, then the struct.
  const cabin::SeatStatus s = busy_status();
  std::vector<char> buffer(cabin::SeatStatus::getCdrSerializedSize(s) + 4);
  eprosima::fastcdr::FastBuffer fb(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr ser(fb, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  ser.serialize_encapsulation();
  s.serialize(ser);
  eprosima::fastcdr::FastBuffer in(buffer.data(), ser.getSerializedDataLength());
  eprosima::fastcdr::Cdr des(in, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  des.read_encapsulation();
  cabin::SeatStatus back;
  back.deserialize(des);
  EXPECT_EQ(back, s);
}

TEST(CabinTypes, SeatIdIsTheKeyWhereItBelongs) {
  EXPECT_FALSE(cabin::CabinState::isKeyDefined());  // one cabin, one instance
  EXPECT_TRUE(cabin::SeatStatus::isKeyDefined());
  EXPECT_TRUE(cabin::SeatPressureMap::isKeyDefined());
  EXPECT_TRUE(cabin::SeatCommand::isKeyDefined());
  EXPECT_TRUE(cabin::CommandResult::isKeyDefined());
  EXPECT_TRUE(cabin::MaintenanceRecord::isKeyDefined());
  EXPECT_TRUE(cabin::MaintenanceAck::isKeyDefined());
  EXPECT_TRUE(cabin::CalibrationSetMsg::isKeyDefined());
  EXPECT_TRUE(cabin::CalibrationAck::isKeyDefined());
  EXPECT_TRUE(cabin::CalibrationRequest::isKeyDefined());
  EXPECT_TRUE(cabin::CalibrationRestore::isKeyDefined());
  EXPECT_TRUE(cabin::SeatUnit::isKeyDefined());
  EXPECT_LE(cabin::CalibrationSetMsg::getKeyMaxCdrSerializedSize(), 16u);
  EXPECT_LE(cabin::CalibrationRestore::getKeyMaxCdrSerializedSize(), 16u);

  cabin::SeatStatus a = busy_status();
  cabin::SeatStatus b = proto::make_seat_status("12C", 5);  // same seat, other values
  cabin::SeatStatus c = proto::make_seat_status("12D", 5);
  EXPECT_EQ((key_of<cabin::SeatStatusPubSubType>(a)), (key_of<cabin::SeatStatusPubSubType>(b)));
  EXPECT_NE((key_of<cabin::SeatStatusPubSubType>(a)), (key_of<cabin::SeatStatusPubSubType>(c)));
  // A bounded seat id keeps the key within 16 bytes: no MD5, the key is the id itself.
  EXPECT_LE(cabin::SeatStatus::getKeyMaxCdrSerializedSize(), 16u);
}

TEST(CabinTypes, BoundedStringsTruncateInsteadOfOverflowing) {
  // fixed_string<8> keeps at most 8 characters; senders validate before writing.
  cabin::SeatStatus s;
  s.seat_id(std::string("123456789ABC"));
  EXPECT_EQ(s.seat_id().size(), 8u);
}

}  // namespace
