// The seat filter (proto/seat_filter.hpp) on real serialized samples of every per-seat topic,
// on bytes that are not a sample, and the parameters its factory accepts.
#include "proto/seat_filter.hpp"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <string>
#include <vector>

#include "cabinPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

template <typename PubSubType, typename T>
Payload serialized(T sample) {
  PubSubType type;
  Payload payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return payload;
}

std::optional<std::string> seat_of(const Payload& p) {
  const auto id = proto::leading_seat_id(p.data, p.length);
  return id ? std::optional<std::string>(std::string(*id)) : std::nullopt;
}

// A filter made by the factory, as Fast DDS makes one for a reader.
struct MadeFilter {
  proto::SeatFilterFactory factory;
  dds::IContentFilter* filter = nullptr;
  dds::IContentFilterFactory::ReturnCode_t make(
      const char* expression, std::vector<const char*> parameters,
      const char* filter_class = proto::kSeatFilterClass) {
    dds::LoanableSequence<const char*> seq(static_cast<int>(parameters.size()));
    seq.length(static_cast<int>(parameters.size()));
    for (std::size_t i = 0; i < parameters.size(); ++i) seq[static_cast<int>(i)] = parameters[i];
    return factory.create_content_filter(filter_class, "cabin::MaintenanceAck", nullptr, expression,
                                         seq, filter);
  }
  bool passes(const Payload& p) const {
    return filter->evaluate(p, dds::IContentFilter::FilterSampleInfo{},
                            eprosima::fastrtps::rtps::GUID_t{});
  }
  ~MadeFilter() {
    if (filter != nullptr) factory.delete_content_filter(proto::kSeatFilterClass, filter);
  }
};

TEST(SeatFilter, ReadsTheSeatIdOfEveryPerSeatTopic) {
  cabin::SeatCommand command;
  command.seat_id("12C");
  command.command_id("c-1");
  cabin::MaintenanceAck ack;
  ack.seat_id("3A");
  ack.record_id("3A-1-1");
  cabin::CalibrationAck calibration_ack;
  calibration_ack.seat_id("999K");
  cabin::CalibrationRestore restore;
  restore.seat_id("7F");
  restore.calibration_json(std::string(20'000, 'x'));
  EXPECT_EQ(seat_of(serialized<cabin::SeatCommandPubSubType>(command)), "12C");
  EXPECT_EQ(seat_of(serialized<cabin::MaintenanceAckPubSubType>(ack)), "3A");
  EXPECT_EQ(seat_of(serialized<cabin::CalibrationAckPubSubType>(calibration_ack)), "999K");
  EXPECT_EQ(seat_of(serialized<cabin::CalibrationRestorePubSubType>(restore)), "7F");
  cabin::SeatUnit unit;
  unit.seat_id("30K");
  unit.unit_serial("SU-1");
  EXPECT_EQ(seat_of(serialized<cabin::SeatUnitPubSubType>(unit)), "30K");
}

TEST(SeatFilter, BytesThatAreNotASampleHaveNoSeat) {
  cabin::MaintenanceAck ack;
  ack.seat_id("3A");
  const Payload payload = serialized<cabin::MaintenanceAckPubSubType>(ack);
  const std::vector<unsigned char> good(payload.data, payload.data + payload.length);
  const auto seat = [](const std::vector<unsigned char>& bytes, std::size_t length) {
    return proto::leading_seat_id(bytes.data(), length);
  };
  ASSERT_EQ(seat(good, good.size()), "3A");
  EXPECT_EQ(proto::leading_seat_id(nullptr, 0), std::nullopt);
  EXPECT_EQ(seat(good, 7), std::nullopt);          // shorter than a string's length
  EXPECT_EQ(seat(good, 4 + 4 + 2), std::nullopt);  // the string cut short
  auto bad = good;
  bad[1] = 7;  // not a CDR encapsulation
  EXPECT_EQ(seat(bad, bad.size()), std::nullopt);
  bad = good;
  bad[4] = 0xFF;  // a length past the end
  EXPECT_EQ(seat(bad, bad.size()), std::nullopt);
  bad = good;
  bad[4 + 4 + 2] = 'X';  // no terminating NUL
  EXPECT_EQ(seat(bad, bad.size()), std::nullopt);
  bad = good;
  bad[4] = 0;  // a zero length: not even the NUL
  EXPECT_EQ(seat(bad, bad.size()), std::nullopt);
  bad = good;
  bad[4 + 4 + 1] = 0;  // "3\0": the type reads "3", the bytes say more
  EXPECT_EQ(seat(bad, bad.size()), std::nullopt);
}

TEST(SeatFilter, AnIdLongerThanTheTypeHoldsHasNoSeat) {
  // A CDR string of `text`, little endian, as a sample would start.
  const auto leading = [](const std::string& text) {
    std::vector<unsigned char> bytes{0, 1, 0, 0};
    const auto size = static_cast<std::uint32_t>(text.size() + 1);
    for (int shift = 0; shift < 32; shift += 8) {
      bytes.push_back(static_cast<unsigned char>((size >> shift) & 0xFFU));
    }
    bytes.insert(bytes.end(), text.begin(), text.end());
    bytes.push_back(0);
    bytes.resize(bytes.size() + 16, 0);  // the sample's other members
    const auto id = proto::leading_seat_id(bytes.data(), bytes.size());
    return id ? std::optional<std::string>(std::string(*id)) : std::nullopt;
  };
  EXPECT_EQ(leading("12C"), "12C");
  EXPECT_EQ(leading("12345678"), "12345678");  // SeatId is string<8>
  // The generated type keeps the first 8 characters ("12C-zero"): the filter must not pass a
  // sample on an id the type does not have.
  EXPECT_EQ(leading("12C-zero-1"), std::nullopt);
}

TEST(SeatFilter, PassesOnlyItsSeatAndIsUpdatedInPlace) {
  cabin::MaintenanceAck mine, other;
  mine.seat_id("3A");
  other.seat_id("3B");
  MadeFilter f;
  ASSERT_EQ(f.make("seat_id = %0", {"'3A'"}), dds::IContentFilterFactory::ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(f.passes(serialized<cabin::MaintenanceAckPubSubType>(mine)));
  EXPECT_FALSE(f.passes(serialized<cabin::MaintenanceAckPubSubType>(other)));
  Payload garbage(16);
  garbage.length = 16;
  EXPECT_FALSE(f.passes(garbage));
  dds::IContentFilter* before = f.filter;
  ASSERT_EQ(f.make("seat_id = %0", {"'3B'"}), dds::IContentFilterFactory::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(f.filter, before);
  EXPECT_TRUE(f.passes(serialized<cabin::MaintenanceAckPubSubType>(other)));
  EXPECT_FALSE(f.passes(serialized<cabin::MaintenanceAckPubSubType>(mine)));
}

TEST(SeatFilter, TheFactoryRefusesWhatIsNotASeatFilter) {
  using RC = dds::IContentFilterFactory::ReturnCode_t;
  MadeFilter f;
  EXPECT_EQ(f.make("seat_id = %0", {"'3A'"}, "DDSSQL"), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(f.make("seat_id <> %0", {"'3A'"}), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(f.make("seat_id = %0", {}), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(f.make("seat_id = %0", {"'3A'", "'3B'"}), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(f.make("seat_id = %0", {"3A"}), RC::RETCODE_BAD_PARAMETER);     // not quoted
  EXPECT_EQ(f.make("seat_id = %0", {"'03A'"}), RC::RETCODE_BAD_PARAMETER);  // not a seat id
  EXPECT_EQ(f.make("seat_id = %0", {"'"}), RC::RETCODE_BAD_PARAMETER);
  EXPECT_EQ(f.filter, nullptr);
  EXPECT_EQ(proto::seat_filter_parameter("12C"), "'12C'");
}

}  // namespace
