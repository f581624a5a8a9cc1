// libFuzzer target for what a DDS reader does with a sample's bytes: the deserializer of each
// cabin topic type as Fast DDS calls it (proto::TopicTraits<T>::PubSubType: the generated one,
// made not to throw), then proto::validate(), and the seat filter's reader of the leading seat id
// (proto::leading_seat_id) on the same bytes.
//
// Input: byte 0 picks the type (modulo the twelve types, in the IDL's order); the rest is the
// serialized payload as Fast DDS hands it to the type (encapsulation header, then CDR). Checks,
// trapping on any violation:
//   - deserializing and validating never crash or throw (ASan/UBSan do the rest); bytes refused
//     are counted as malformed samples;
//   - a sample of a type keyed by seat id, read from plain CDR, has the seat id the filter reads;
//   - a sample that validates serializes, and those bytes deserialize to a sample that validates
//     again and serializes to the same bytes.
//
// Seeds: tests/fuzz/corpus/cdr_sample/ (samples of every type, as proto::make_* builds them).
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "proto/checked_type.hpp"
#include "proto/seat_filter.hpp"
#include "proto/topics.hpp"
#include "proto/validate.hpp"

namespace {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

void check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename T>
constexpr bool kKeyedBySeat =
    !std::is_same_v<T, cabin::CabinState> && !std::is_same_v<T, cabin::PassengerProfile>;

// PassengerProfile is no topic of its own (it travels inside SeatCommand), so it names its type.
// hub's database), so it names its type.
template <typename T, typename PubSubType = typename proto::TopicTraits<T>::PubSubType>
void exercise(const std::uint8_t* data, std::size_t size) {
  PubSubType type;
  Payload payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  const auto seat = proto::leading_seat_id(payload.data, payload.length);
  T sample;
  proto::take_malformed_samples();
  if (!type.deserialize(&payload, &sample)) {
    (void)proto::take_malformed_samples();  // counted when it threw inside; either way refused
    return;
  }
  check(proto::take_malformed_samples().count == 0);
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
  // Compared as bytes, not with ==: a float the sample's kind does not use may hold a NaN, which
  // validate() leaves alone and which is never equal to itself.
  Payload twice(type.getSerializedSizeProvider(&back)());
  check(type.serialize(&back, &twice));
  check(twice.length == again.length && std::memcmp(twice.data, again.data, again.length) == 0);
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
  switch (data[0] % 13) {
    case 0:
      exercise<cabin::CabinState>(bytes, n);
      break;
    case 1:
      exercise<cabin::SeatStatus>(bytes, n);
      break;
    case 2:
      exercise<cabin::SeatPressureMap>(bytes, n);
      break;
    case 3:
      exercise<cabin::PassengerProfile,
               proto::CheckedPubSubType<cabin::PassengerProfilePubSubType>>(bytes, n);
      break;
    case 4:
      exercise<cabin::SeatCommand>(bytes, n);
      break;
    case 5:
      exercise<cabin::CommandResult>(bytes, n);
      break;
    case 6:
      exercise<cabin::MaintenanceRecord>(bytes, n);
      break;
    case 7:
      exercise<cabin::MaintenanceAck>(bytes, n);
      break;
    case 8:
      exercise<cabin::CalibrationSetMsg>(bytes, n);
      break;
    case 9:
      exercise<cabin::CalibrationAck>(bytes, n);
      break;
    case 10:
      exercise<cabin::CalibrationRequest>(bytes, n);
      break;
    case 11:
      exercise<cabin::CalibrationRestore>(bytes, n);
      break;
    default:
      exercise<cabin::SeatUnit>(bytes, n);
      break;
  }
  return 0;
}
