// The cabin types as Fast DDS reads them: fastddsgen's TopicDataType, with a deserialize that
// never throws. The generated one catches only Fast CDR's NotEnoughMemoryException; a sample's
// other faults (a bool byte that is neither 0 nor 1, an unknown encapsulation) throw
// BadParamException through Fast DDS's reader, and so end the process. Any node on the cabin
// network can send those bytes, so here every exception makes the sample undecodable: Fast DDS
// drops it, and the reader's thread keeps a count and the reason for proto::Subscriber, which
// counts it as rejected (dds.hpp).
//
//   proto::CheckedPubSubType<cabin::SeatStatusPubSubType> type;   // TopicTraits<T>::PubSubType
//   type.deserialize(&payload, &sample);                        // false for malformed bytes
//   proto::MalformedSamples m = proto::take_malformed_samples(); // m.count, m.last_reason
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <exception>
#include <string>
#include <utility>

namespace proto {

// Samples whose bytes failed to decode on this thread since the last take_malformed_samples().
struct MalformedSamples {
  std::uint64_t count = 0;
  std::string last_reason;  // "malformed sample: Unexpected byte value in Cdr::deserialize(bool)"
};

namespace detail {
inline thread_local MalformedSamples malformed_on_this_thread;
}  // namespace detail

// Returns this thread's count and clears it.
inline MalformedSamples take_malformed_samples() {
  MalformedSamples out = std::move(detail::malformed_on_this_thread);
  detail::malformed_on_this_thread = {};
  return out;
}

template <typename Generated>
class CheckedPubSubType final : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (const std::exception& e) {  // eprosima::fastcdr::exception::Exception among them
      MalformedSamples& m = detail::malformed_on_this_thread;
      ++m.count;
      m.last_reason = std::string("malformed sample: ") + e.what();
      return false;
    }
  }
};

}  // namespace proto
