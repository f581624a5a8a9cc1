// The seat filter: a DDS content filter that passes the samples of one seat, for the per-seat
// topics the hub addresses (commands, acknowledgements, restored sets; proto::OnlySeat). Fast DDS
// evaluates it in the hub's writers, so an answer to one seat goes to that seat only.
//
// Every such type starts with `@key SeatId seat_id` (a bounded string): the filter reads that
// first member from the serialized sample, with no type description needed. Fast DDS's standard
// DDSSQL filter would need the types' TypeObjects and, in 2.9, cannot compare a typedef'd
// string (SeatId): "type is not primitive".
//
//   participant.register_content_filter_factory(proto::kSeatFilterClass, &factory);
//   participant.create_contentfilteredtopic(name, topic, proto::kSeatFilterExpression,
//                                           {proto::seat_filter_parameter("12C")},
//                                           proto::kSeatFilterClass);
#pragma once

#include <cstdint>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace proto {

inline constexpr const char* kSeatFilterClass = "CABIN_SEAT_ID";
inline constexpr std::string_view kSeatFilterExpression = "seat_id = %0";

// The expression's parameter for a seat id, quoted as in DDS-SQL: '12C'.
std::string seat_filter_parameter(std::string_view seat_id);

// The seat id a serialized sample starts with (4-byte encapsulation header, then a CDR string),
// or nothing when the bytes are not that or the generated type would read another id from them
// (cut at an inner NUL, or at SeatId's bound).
std::optional<std::string_view> leading_seat_id(const unsigned char* data, std::size_t length);

// How many samples this process's seat filters have evaluated: in a writer's process, proof that
// the writer filtered (a reader filters in its own process).
std::uint64_t seat_filter_evaluations();

// Fast DDS's filter interfaces have no virtual destructor; the factory and its filters are
// always destroyed as themselves (delete_content_filter casts back first).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class SeatFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(
      const char* filter_class_name, const char* type_name,
      const eprosima::fastdds::dds::TopicDataType* data_type, const char* filter_expression,
      const ParameterSeq& filter_parameters,
      eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(
      const char* filter_class_name,
      eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};
#pragma GCC diagnostic pop

}  // namespace proto
