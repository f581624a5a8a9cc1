// The QoS the adapter uses when no XML profile is loaded. They equal config/cabin-dds.xml
// (proto/tests/dds_adapter_test.cpp checks that), so a node without the file behaves the same.
//
//   eprosima::fastdds::dds::DataWriterQos q = proto::default_writer_qos(proto::QosClass::kState);
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "proto/dds.hpp"
#include "proto/topics.hpp"

namespace proto {

inline constexpr std::int32_t kMaxInstances = 256;  // seats (keys) one reader or writer keeps
inline constexpr std::int32_t kAllocatedSamples = 32;
inline constexpr std::int32_t kPerSampleAllocatedSamples = 1;  // PayloadMemory::kPerSample topics
// Reliable writers announce every 20 ms while a sample is unacknowledged, so a lost lockout is
// repaired within tens of ms, not the default 3 s (decisions/036-heartbeat-every-20-ms.md).
inline constexpr std::uint32_t kHeartbeatPeriodNs = 20'000'000;
// Unicast discovery on 127.0.0.1 reaches this many participants of one domain on one host.
inline constexpr std::uint32_t kLoopbackInitialPeersRange = 64;

std::int32_t history_depth(QosClass qos);
eprosima::fastdds::dds::DataWriterQos default_writer_qos(
    QosClass qos, PayloadMemory memory = PayloadMemory::kPreallocated);
eprosima::fastdds::dds::DataReaderQos default_reader_qos(
    QosClass qos, PayloadMemory memory = PayloadMemory::kPreallocated);
eprosima::fastdds::dds::DomainParticipantQos default_participant_qos(Network network);

}  // namespace proto
