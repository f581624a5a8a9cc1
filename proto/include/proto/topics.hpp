// The cabin's topics: for each IDL type, its topic name, its QoS class and the names of its
// writer and reader profiles in config/cabin-dds.xml. docs/cabin-network.md is the table of the
// same facts for people; tests check the two agree with the XML.
//
//   using T = proto::TopicTraits<cabin::SeatStatus>;
//   T::kName;            // "cabin/v2/seat_status"
//   T::kWriterProfile;   // "seat_status_writer"
//   T::PubSubType;       // the generated type, its deserialize made safe (checked_type.hpp)
#pragma once

#include <cstdint>
#include <string_view>

#include "cabinPubSubTypes.h"
#include "proto/checked_type.hpp"

namespace proto {

// What a topic needs from DDS; each has code defaults equal to its XML profiles.
enum class QosClass : std::uint8_t {
  kState,    // RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 per instance: the latest state, at once
  kMap,      // BEST_EFFORT, VOLATILE, KEEP_LAST 1: displays want the newest, not every one
  kCommand,  // RELIABLE, VOLATILE, KEEP_LAST 8 per instance: commands, results, acks
  kRecord,   // RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 64 per instance: maintenance records and
             // calibration sets, resent until acknowledged
};
std::string_view to_string(QosClass qos);

// How an endpoint keeps its samples' bytes. kPreallocated: allocated_samples buffers of the
// type's maximum size up front (no allocation per sample; the default). kPerSample: each buffer
// sized to its sample when it arrives and reused (DYNAMIC_REUSABLE), for the rare, large types
// whose maximum is tens of KB: preallocated, one calibration-set endpoint cost ~1 MB of RSS
// (32 x 33 KB, measured), against ~8 KB for a real set.
enum class PayloadMemory : std::uint8_t { kPreallocated, kPerSample };

template <typename T>
struct TopicTraits;

// Topic names carry the protocol version (cabin.idl's header).
static_assert(cabin::CABIN_PROTO_VERSION == 2, "rename the topics: cabin/v<version>/...");

#define CABIN_TOPIC_WITH(TYPE, NAME, QOS, MEMORY)                       \
  template <>                                                           \
  struct TopicTraits<cabin::TYPE> {                                     \
    using PubSubType = CheckedPubSubType<cabin::TYPE##PubSubType>;      \
    static constexpr std::string_view kName = "cabin/v2/" #NAME;        \
    static constexpr std::string_view kWriterProfile = #NAME "_writer"; \
    static constexpr std::string_view kReaderProfile = #NAME "_reader"; \
    static constexpr QosClass kQos = QosClass::QOS;                     \
    static constexpr PayloadMemory kMemory = PayloadMemory::MEMORY;     \
  }
#define CABIN_TOPIC(TYPE, NAME, QOS) CABIN_TOPIC_WITH(TYPE, NAME, QOS, kPreallocated)

CABIN_TOPIC(CabinState, cabin_state, kState);
CABIN_TOPIC(SeatStatus, seat_status, kState);
CABIN_TOPIC(SeatPressureMap, seat_map, kMap);
CABIN_TOPIC(SeatCommand, seat_command, kCommand);
CABIN_TOPIC(CommandResult, command_result, kCommand);
CABIN_TOPIC(MaintenanceRecord, maintenance_record, kRecord);
CABIN_TOPIC(MaintenanceAck, maintenance_ack, kCommand);
// Calibration sets per seat: added under version 1 as new topics (cabin.idl's header).
CABIN_TOPIC_WITH(CalibrationSetMsg, calibration_set, kRecord, kPerSample);
CABIN_TOPIC(CalibrationAck, calibration_ack, kCommand);
CABIN_TOPIC(CalibrationRequest, calibration_request, kCommand);
CABIN_TOPIC_WITH(CalibrationRestore, calibration_restore, kCommand, kPerSample);
// Seat units: added under version 2 as a new topic.
CABIN_TOPIC(SeatUnit, seat_unit, kState);

#undef CABIN_TOPIC
#undef CABIN_TOPIC_WITH

}  // namespace proto
