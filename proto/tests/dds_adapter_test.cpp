// The DDS adapter in one process on loopback: profiles from the XML equal the code defaults,
// samples flow by listener and by polling, bad samples are dropped with a reason, and
// construction errors say what failed. Each test on its own domain (test_domain.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "proto/dds.hpp"
#include "proto/qos_defaults.hpp"
#include "proto/samples.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr milliseconds kMatchLimit{10'000};

// Polls every 5 ms: DDS delivery is what is measured.
template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  return test_support::wait_until(pred, limit, std::chrono::milliseconds(5));
}

proto::ParticipantOptions options(int offset, std::string profiles = CABIN_DDS_PROFILES) {
  proto::ParticipantOptions o;
  o.domain_id = proto_test::test_domain(offset);
  o.network = proto::Network::kLoopback;
  o.name = "dds-adapter-test";
  o.profiles_file = std::move(profiles);
  return o;
}

template <typename T>
void expect_xml_equals_defaults(proto::Participant& participant) {
  using Traits = proto::TopicTraits<T>;
  dds::DataWriterQos wx;
  dds::DataReaderQos rx;
  dds::Publisher* pub = participant.native().create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  dds::Subscriber* sub = participant.native().create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_EQ(pub->get_datawriter_qos_from_profile(std::string(Traits::kWriterProfile), wx),
            ReturnCode_t::RETCODE_OK)
      << Traits::kWriterProfile;
  ASSERT_EQ(sub->get_datareader_qos_from_profile(std::string(Traits::kReaderProfile), rx),
            ReturnCode_t::RETCODE_OK)
      << Traits::kReaderProfile;
  const dds::DataWriterQos wd = proto::default_writer_qos(Traits::kQos, Traits::kMemory);
  const dds::DataReaderQos rd = proto::default_reader_qos(Traits::kQos, Traits::kMemory);
  SCOPED_TRACE(std::string(Traits::kName));
  EXPECT_EQ(wx.reliability().kind, wd.reliability().kind);
  EXPECT_EQ(wx.durability().kind, wd.durability().kind);
  EXPECT_EQ(wx.history().kind, wd.history().kind);
  EXPECT_EQ(wx.history().depth, wd.history().depth);
  EXPECT_EQ(wx.resource_limits(), wd.resource_limits());
  EXPECT_EQ(wx.data_sharing().kind(), dds::OFF);
  EXPECT_EQ(wx.endpoint().history_memory_policy, wd.endpoint().history_memory_policy);
  EXPECT_EQ(rx.endpoint().history_memory_policy, rd.endpoint().history_memory_policy);
  EXPECT_EQ(wx.reliable_writer_qos().times.heartbeatPeriod,
            wd.reliable_writer_qos().times.heartbeatPeriod);
  EXPECT_EQ(rx.reliability().kind, rd.reliability().kind);
  EXPECT_EQ(rx.durability().kind, rd.durability().kind);
  EXPECT_EQ(rx.history().depth, rd.history().depth);
  EXPECT_EQ(rx.resource_limits(), rd.resource_limits());
  EXPECT_EQ(rx.data_sharing().kind(), dds::OFF);
  participant.native().delete_publisher(pub);
  participant.native().delete_subscriber(sub);
}

TEST(DdsProfiles, XmlProfilesEqualTheCodeDefaultsForEveryTopic) {
  proto_test::ignore_profiles_from_environment();
  proto::Participant participant(options(0));
  ASSERT_TRUE(participant.qos_from_xml());
  expect_xml_equals_defaults<cabin::CabinState>(participant);
  expect_xml_equals_defaults<cabin::SeatStatus>(participant);
  expect_xml_equals_defaults<cabin::SeatPressureMap>(participant);
  expect_xml_equals_defaults<cabin::SeatCommand>(participant);
  expect_xml_equals_defaults<cabin::CommandResult>(participant);
  expect_xml_equals_defaults<cabin::MaintenanceRecord>(participant);
  expect_xml_equals_defaults<cabin::MaintenanceAck>(participant);
  expect_xml_equals_defaults<cabin::CalibrationSetMsg>(participant);
  expect_xml_equals_defaults<cabin::CalibrationAck>(participant);
  expect_xml_equals_defaults<cabin::CalibrationRequest>(participant);
  expect_xml_equals_defaults<cabin::CalibrationRestore>(participant);
  expect_xml_equals_defaults<cabin::SeatUnit>(participant);
}

TEST(DdsProfiles, StateIsReliableTransientLocalKeepLastOne) {
  const dds::DataWriterQos q = proto::default_writer_qos(proto::QosClass::kState);
  EXPECT_EQ(q.reliability().kind, dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(q.durability().kind, dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(q.history().kind, dds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(q.history().depth, 1);
  const dds::DataReaderQos m = proto::default_reader_qos(proto::QosClass::kMap);
  EXPECT_EQ(m.reliability().kind, dds::BEST_EFFORT_RELIABILITY_QOS);
  EXPECT_EQ(m.durability().kind, dds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(proto::history_depth(proto::QosClass::kRecord), 64);
  // The calibration sets' 32 KiB bound is not preallocated 32 times per endpoint.
  EXPECT_EQ(proto::TopicTraits<cabin::CalibrationSetMsg>::kMemory,
            proto::PayloadMemory::kPerSample);
  EXPECT_EQ(proto::default_writer_qos(proto::QosClass::kRecord, proto::PayloadMemory::kPerSample)
                .endpoint()
                .history_memory_policy,
            eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
  EXPECT_EQ(q.endpoint().history_memory_policy,
            eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE);
}

TEST(DdsProfiles, LoopbackProfileUsesOnlyUdpOn127001) {
  proto_test::ignore_profiles_from_environment();
  ASSERT_EQ(proto::load_profiles_file(CABIN_DDS_PROFILES), "");
  dds::DomainParticipantQos xml;
  ASSERT_EQ(dds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                "cabin_loopback", xml),
            ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(xml.transport().use_builtin_transports);  // no shared memory
  ASSERT_EQ(xml.transport().user_transports.size(), 1u);
  const dds::DomainParticipantQos code = proto::default_participant_qos(proto::Network::kLoopback);
  EXPECT_FALSE(code.transport().use_builtin_transports);
  EXPECT_EQ(xml.wire_protocol().builtin.initialPeersList,
            code.wire_protocol().builtin.initialPeersList);
  dds::DomainParticipantQos network;
  ASSERT_EQ(dds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                "cabin_network", network),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(network.transport().use_builtin_transports);  // UDPv4 + SHM
}

TEST(DdsAdapter, ListenerDeliversValidSamplesAndDropsBadOnes) {
  proto_test::ignore_profiles_from_environment();
  proto::Participant participant(options(1));
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<cabin::SeatStatus> got;
  std::vector<std::string> rejected;
  proto::Subscriber<cabin::SeatStatus> sub(
      participant,
      [&](const cabin::SeatStatus& s, const proto::SampleMeta& meta) {
        EXPECT_GT(meta.source_time_ns, 0);
        std::lock_guard<std::mutex> lock(mutex);
        got.push_back(s);
        cv.notify_all();
      },
      [&](const std::string& why) {
        std::lock_guard<std::mutex> lock(mutex);
        rejected.push_back(why);
      });
  proto::Publisher<cabin::SeatStatus> pub(participant);
  ASSERT_TRUE(wait_until([&] { return pub.matched() == 1 && sub.matched() == 1; }, kMatchLimit));

  cabin::SeatStatus bad = proto::make_seat_status("12C", proto::wall_clock_ms());
  bad.air_spring_kpa({std::numeric_limits<float>::quiet_NaN(), 0.0F});
  ASSERT_TRUE(pub.write(bad));
  cabin::SeatStatus good = proto::make_seat_status("12C", proto::wall_clock_ms());
  good.acked_lockout_seq(3);
  ASSERT_TRUE(pub.write(good));

  std::unique_lock<std::mutex> lock(mutex);
  ASSERT_TRUE(cv.wait_for(lock, milliseconds(5000), [&] { return !got.empty(); }));
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].acked_lockout_seq(), 3u);
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_EQ(rejected[0], "SeatStatus 12C: air_spring_kpa[0] = nan kPa is not a finite number");
  EXPECT_EQ(sub.rejected(), 1u);
  EXPECT_EQ(sub.received(), 2u);
  EXPECT_EQ(sub.last_rejection(), rejected[0]);
}

TEST(DdsAdapter, PollingTakesWhatArrivedOneSamplePerSeat) {
  proto_test::ignore_profiles_from_environment();
  proto::Participant participant(options(2));
  proto::Subscriber<cabin::SeatStatus> sub(participant);
  proto::Publisher<cabin::SeatStatus> pub(participant);
  ASSERT_TRUE(wait_until([&] { return pub.matched() == 1; }, kMatchLimit));
  for (const char* seat : {"1A", "1B", "1C"}) {
    for (std::uint32_t seq = 1; seq <= 3; ++seq) {
      cabin::SeatStatus s = proto::make_seat_status(seat, 0);
      s.acked_lockout_seq(seq);
      ASSERT_TRUE(pub.write(s));
    }
  }
  std::vector<cabin::SeatStatus> got;
  ASSERT_TRUE(wait_until(
      [&] {
        for (auto& s : sub.take()) got.push_back(s);
        return got.size() >= 3;
      },
      milliseconds(5000)));
  // KEEP_LAST 1 per seat: at most the newest of each seat is left to take.
  for (const auto& s : got) EXPECT_EQ(s.acked_lockout_seq(), 3u) << s.seat_id().to_string();
}

TEST(DdsAdapter, WorksWithCodeDefaultsWhenThereIsNoProfilesFile) {
  proto_test::ignore_profiles_from_environment();
  proto::Participant participant(options(3, /*profiles=*/""));
  EXPECT_FALSE(participant.qos_from_xml());
  proto::Publisher<cabin::CabinState> pub(participant);
  EXPECT_FALSE(pub.qos_from_xml());
  cabin::CabinState state = proto::make_cabin_state(proto::wall_clock_ms());
  state.lockout_seq(11);
  ASSERT_TRUE(pub.write(state));
  // TRANSIENT_LOCAL: a reader created after the write still gets it.
  proto::Subscriber<cabin::CabinState> sub(participant);
  std::vector<cabin::CabinState> got;
  ASSERT_TRUE(wait_until(
      [&] {
        for (auto& s : sub.take()) got.push_back(s);
        return !got.empty();
      },
      milliseconds(5000)));
  EXPECT_EQ(got.back().lockout_seq(), 11u);
}

TEST(DdsAdapter, ConstructionErrorsSayWhatFailed) {
  proto_test::ignore_profiles_from_environment();
  proto::ParticipantOptions o = options(4);
  o.domain_id = 300;
  try {
    proto::Participant p(o);
    FAIL() << "domain 300 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "cannot create DDS participant on domain 300: the domain id must be 0..232");
  }
  o = options(4, "/nonexistent/cabin-dds.xml");
  try {
    proto::Participant p(o);
    FAIL() << "missing profiles accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(
        std::string(e.what()).find("cannot load DDS profiles from '/nonexistent/cabin-dds.xml'"),
        std::string::npos)
        << e.what();
  }
  proto::Participant p(options(4));
  try {
    proto::Subscriber<cabin::MaintenanceAck> acks(p, proto::OnlySeat{"1A' OR '1'='1"},
                                                  [](const auto&, const auto&) {});
    FAIL() << "a seat filter on a malformed seat id accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(),
                 "cannot filter DDS topic cabin/v2/maintenance_ack on seat id '1A' OR '1'='1': "
                 "not a seat id (12C: a row 1..999 and a letter A..K)");
  }
}

}  // namespace
