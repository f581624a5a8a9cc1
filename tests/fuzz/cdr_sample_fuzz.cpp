// libFuzzer target for what a DDS reader does with a sample's bytes: the generated deserializer
// of each cabin topic type (proto/idl/cabin.idl), then proto::validate(), and the seat filter's
// reader of the leading seat id (proto::leading_seat_id) on the same bytes.
//
// Input: byte 0 picks the type (modulo the twelve types, in the IDL's order); the rest is the
// serialized payload as Fast DDS hands it to the type (encapsulation header, then CDR). Checks,
// trapping on any violation:
//   - deserializing and validating never crash (ASan/UBSan do the rest);
//   - a sample of a type keyed by seat id, read from plain CDR, has the seat id the filter reads;
//   - a sample that validates serializes, and those bytes deserialize to an equal sample that
//     validates again.
//
// Seeds: tests/fuzz/corpus/cdr_sample/ (samples of every type, as proto::make_* builds them).
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "cabinPubSubTypes.h"
#include "proto/seat_filter.hpp"
#include "proto/validate.hpp"

namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename T>
constexpr bool kKeyedBySeat =
    !std::is_same_v<T, cabin::CabinState> && !std::is_same_v<T, cabin::PassengerProfile>;

template <typename T, typename PubSubType>
void exercise(const std::uint8_t* data, std::size_t size) {
  PubSubType type;
  Payload payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  const auto seat = proto::leading_seat_id(payload.data, payload.length);
  T sample;
  if (!type.deserialize(&payload, &sample)) return;
  if constexpr (kKeyedBySeat<T>) {
    // Plain CDR (encapsulation 0x0000 or 0x0001): the filter and the type agree on the seat.
    if (seat) check(*seat == sample.seat_id().to_string());
  }
  const std::string why = proto::validate(sample);
  if (!why.empty()) return;

  Payload again(type.getSerializedSizeProvider(&sample)());
  check(type.serialize(&sample, &again));
  T back;
  check(type.deserialize(&again, &back));
  check(back == sample);
  check(proto::validate(back).empty());
  if constexpr (kKeyedBySeat<T>) {
    const auto reread = proto::leading_seat_id(again.data, again.length);
    check(reread && *reread == sample.seat_id().to_string());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* bytes = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 12) {
    case 0:
      exercise<cabin::CabinState, cabin::CabinStatePubSubType>(bytes, n);
      break;
    case 1:
      exercise<cabin::SeatStatus, cabin::SeatStatusPubSubType>(bytes, n);
      break;
    case 2:
      exercise<cabin::SeatPressureMap, cabin::SeatPressureMapPubSubType>(bytes, n);
      break;
    case 3:
      exercise<cabin::PassengerProfile, cabin::PassengerProfilePubSubType>(bytes, n);
      break;
    case 4:
      exercise<cabin::SeatCommand, cabin::SeatCommandPubSubType>(bytes, n);
      break;
    case 5:
      exercise<cabin::CommandResult, cabin::CommandResultPubSubType>(bytes, n);
      break;
    case 6:
      exercise<cabin::MaintenanceRecord, cabin::MaintenanceRecordPubSubType>(bytes, n);
      break;
    case 7:
      exercise<cabin::MaintenanceAck, cabin::MaintenanceAckPubSubType>(bytes, n);
      break;
    case 8:
      exercise<cabin::CalibrationSetMsg, cabin::CalibrationSetMsgPubSubType>(bytes, n);
      break;
    case 9:
      exercise<cabin::CalibrationAck, cabin::CalibrationAckPubSubType>(bytes, n);
      break;
    case 10:
      exercise<cabin::CalibrationRequest, cabin::CalibrationRequestPubSubType>(bytes, n);
      break;
    default:
      exercise<cabin::CalibrationRestore, cabin::CalibrationRestorePubSubType>(bytes, n);
      break;
  }
  return 0;
}
