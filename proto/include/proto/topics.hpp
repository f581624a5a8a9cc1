// The cabin's topics: for each IDL type, its topic name, its QoS class and the names of its
// writer and reader profiles in config/cabin-dds.xml. docs/cabin-network.md is the table of the
// same facts for people; tests check the two agree with the XML.
//
//   using T = proto::TopicTraits<cabin::SeatStatus>;
//   T::kName;            // "cabin/v1/seat_status"
//   T::kWriterProfile;   // "seat_status_writer"
#pragma once

#include <cstdint>
#include <string_view>

#include "cabinPubSubTypes.h"

namespace proto {

// What a topic needs from DDS; each has code defaults equal to its XML profiles.
enum class QosClass : std::uint8_t {
  kState,    // RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per instance: the latest state, at once
  kMap,      // BEST_EFFORT, VOLATILE, KEEP_LAST 1: displays want the newest, not every one
  kCommand,  // RELIABLE, VOLATILE, KEEP_LAST 8 per instance: commands, results, acks
  kRecord,   // RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 64 per instance: maintenance records
};
std::string_view to_string(QosClass qos);

template <typename T>
struct TopicTraits;

#define CABIN_TOPIC(TYPE, NAME, QOS)                                    \
  template <>                                                           \
  struct TopicTraits<cabin::TYPE> {                                     \
    using PubSubType = cabin::TYPE##PubSubType;                         \
    static constexpr std::string_view kName = "cabin/v1/" #NAME;        \
    static constexpr std::string_view kWriterProfile = #NAME "_writer"; \
    static constexpr std::string_view kReaderProfile = #NAME "_reader"; \
    static constexpr QosClass kQos = QosClass::QOS;                     \
  }

CABIN_TOPIC(CabinState, cabin_state, kState);
CABIN_TOPIC(SeatStatus, seat_status, kState);
CABIN_TOPIC(SeatPressureMap, seat_map, kMap);
CABIN_TOPIC(SeatCommand, seat_command, kCommand);
CABIN_TOPIC(CommandResult, command_result, kCommand);
CABIN_TOPIC(MaintenanceRecord, maintenance_record, kRecord);
CABIN_TOPIC(MaintenanceAck, maintenance_ack, kCommand);

#undef CABIN_TOPIC

}  // namespace proto
