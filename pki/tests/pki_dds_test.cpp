// The files cabin-pki makes, given to Fast DDS 2.9's builtin security plugins on loopback: the
// hub's cabin state reaches a seat, a seat's status the hub (its reader in "seat-*"); a participant
// without security, an expired identity and a retired node's old files get nothing; a seat cannot
// write the hub's topics nor in another seat's partition. Each test on its own domain
// (test_domain.hpp); every wait is bounded.
#include <gtest/gtest.h>

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <optional>
#include <string>

#include "pki/node_files.hpp"
#include "pki/pki_dir.hpp"
#include "proto/qos_defaults.hpp"
#include "proto/topics.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
namespace fs = std::filesystem;
using std::chrono::milliseconds;
using StateTraits = proto::TopicTraits<cabin::CabinState>;
using StatusTraits = proto::TopicTraits<cabin::SeatStatus>;

constexpr milliseconds kMatchLimit{10'000};
// How long a participant that must not match is watched after the secured pair has matched.
constexpr milliseconds kNoMatchWatch{2'000};

// A participant on loopback, secured with a node directory's files or (nullopt) not at all,
// with the cabin's topics registered; deleted with everything in it.
class Node {
 public:
  Node(int domain, const std::string& name, const std::optional<fs::path>& node_dir) {
    dds::DomainParticipantQos qos = proto::default_participant_qos(proto::Network::kLoopback);
    qos.name(name);
    if (node_dir) {
      for (const auto& [key, value] : pki::security_properties(pki::node_files(*node_dir))) {
        qos.properties().properties().emplace_back(key, value);
      }
    }
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (participant_ == nullptr) return;
    state_type_.register_type(participant_);
    status_type_.register_type(participant_);
  }
  ~Node() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  bool ok() const { return participant_ != nullptr; }

  // `partition` empty: none, the default partition.
  dds::DataWriter* writer(std::string_view topic, const std::string& partition) {
    dds::PublisherQos pq = dds::PUBLISHER_QOS_DEFAULT;
    if (!partition.empty()) pq.partition().push_back(partition.c_str());
    dds::Publisher* pub = participant_->create_publisher(pq);
    if (pub == nullptr) return nullptr;
    return pub->create_datawriter(topic_for(topic),
                                  proto::default_writer_qos(proto::QosClass::kState));
  }

  dds::DataReader* reader(std::string_view topic, const std::string& partition) {
    dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back(partition.c_str());
    dds::Subscriber* sub = participant_->create_subscriber(sq);
    if (sub == nullptr) return nullptr;
    return sub->create_datareader(topic_for(topic),
                                  proto::default_reader_qos(proto::QosClass::kState));
  }

 private:
  dds::Topic* topic_for(std::string_view name) {
    const std::string topic(name);
    if (dds::Topic* existing = participant_->find_topic(topic, {0, 0})) return existing;
    const std::string type =
        name == StateTraits::kName ? state_type_.get_type_name() : status_type_.get_type_name();
    return participant_->create_topic(topic, type, dds::TOPIC_QOS_DEFAULT);
  }

  dds::DomainParticipant* participant_ = nullptr;
  dds::TypeSupport state_type_{new StateTraits::PubSubType()};
  dds::TypeSupport status_type_{new StatusTraits::PubSubType()};
};

int matched(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

int matched(dds::DataWriter* w) {
  dds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}

class PkiDds : public ::testing::Test {
 protected:
  void SetUp() override {
    proto_test::ignore_profiles_from_environment();
    dir_ = test_support::unique_tmp_path("pki-dds-test");
    pki::InitOptions o;
    o.seats = {"1A", "1B"};
    o.crew = 0;
    o.tech = 0;
    pki::init_pki(dir_, o, now_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path node(const std::string& name) const { return dir_ / name; }

  // Waits (bounded) for the hub's writer to deliver one state sample to `reader`.
  static bool receives_state(dds::DataWriter* writer, dds::DataReader* reader) {
    cabin::CabinState sent;
    sent.proto_version(cabin::CABIN_PROTO_VERSION);
    sent.sample_seq(42);
    if (!writer->write(&sent)) return false;
    return test_support::wait_until(
        [&] {
          cabin::CabinState got;
          dds::SampleInfo info;
          return reader->take_next_sample(&got, &info) == ReturnCode_t::RETCODE_OK &&
                 info.valid_data && got.sample_seq() == 42;
        },
        kMatchLimit);
  }

  fs::path dir_;
  pki::TimePoint now_ = pki::Clock::now();
};

TEST_F(PkiDds, HubStateReachesASeatInTheHubPartition) {
  const int domain = proto_test::test_domain(4);
  Node hub(domain, "cabin-hub", node("cabin-hub"));
  Node seat(domain, "seat-1A", node("seat-1A"));
  ASSERT_TRUE(hub.ok());
  ASSERT_TRUE(seat.ok());
  dds::DataWriter* writer = hub.writer(StateTraits::kName, "hub");
  dds::DataReader* reader = seat.reader(StateTraits::kName, "hub");
  ASSERT_NE(writer, nullptr);
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(test_support::wait_until([&] { return matched(reader) == 1; }, kMatchLimit));
  EXPECT_TRUE(receives_state(writer, reader));
}

TEST_F(PkiDds, TheHubReadsASeatsStatusThroughTheSeatWildcardPartition) {
  const int domain = proto_test::test_domain(9);
  Node hub(domain, "cabin-hub", node("cabin-hub"));
  Node seat(domain, "seat-1B", node("seat-1B"));
  ASSERT_TRUE(hub.ok() && seat.ok());
  dds::DataWriter* writer = seat.writer(StatusTraits::kName, "seat-1B");
  dds::DataReader* reader = hub.reader(StatusTraits::kName, "seat-*");
  ASSERT_TRUE(writer && reader);
  ASSERT_TRUE(test_support::wait_until([&] { return matched(reader) == 1; }, kMatchLimit));
  cabin::SeatStatus sent;
  sent.seat_id("1B");
  ASSERT_TRUE(writer->write(&sent));
  EXPECT_TRUE(test_support::wait_until(
      [&] {
        cabin::SeatStatus got;
        dds::SampleInfo info;
        return reader->take_next_sample(&got, &info) == ReturnCode_t::RETCODE_OK &&
               info.valid_data && got.seat_id() == "1B";
      },
      kMatchLimit));
}

TEST_F(PkiDds, AParticipantWithoutSecurityDiscoversNothing) {
  const int domain = proto_test::test_domain(5);
  Node hub(domain, "cabin-hub", node("cabin-hub"));
  Node seat(domain, "seat-1A", node("seat-1A"));
  Node plain(domain, "plain", std::nullopt);
  ASSERT_TRUE(hub.ok() && seat.ok() && plain.ok());
  dds::DataWriter* writer = hub.writer(StateTraits::kName, "hub");
  dds::DataReader* secured = seat.reader(StateTraits::kName, "hub");
  dds::DataReader* unsecured = plain.reader(StateTraits::kName, "hub");
  ASSERT_TRUE(writer && secured && unsecured);
  ASSERT_TRUE(test_support::wait_until([&] { return matched(secured) == 1; }, kMatchLimit));
  test_support::wait_until([] { return false; }, kNoMatchWatch);
  EXPECT_EQ(matched(unsecured), 0);
  EXPECT_EQ(matched(writer), 1);   // the seat only
  EXPECT_EQ(matched(secured), 1);  // the hub only
}

TEST_F(PkiDds, ASeatCannotWriteHubTopicsNorInAnotherSeatsPartition) {
  const int domain = proto_test::test_domain(6);
  Node seat(domain, "seat-1A", node("seat-1A"));
  ASSERT_TRUE(seat.ok());
  EXPECT_EQ(seat.writer(StateTraits::kName, "hub"), nullptr);
  EXPECT_EQ(seat.writer(StateTraits::kName, "seat-1A"), nullptr);
  EXPECT_EQ(seat.writer(StatusTraits::kName, "seat-1B"), nullptr);
  EXPECT_EQ(seat.writer(StatusTraits::kName, "seat-*"), nullptr);
  EXPECT_EQ(seat.writer(StatusTraits::kName, ""), nullptr);         // no partition at all
  EXPECT_NE(seat.writer(StatusTraits::kName, "seat-1A"), nullptr);  // its own is allowed
}

TEST_F(PkiDds, AnExpiredIdentityIsRefused) {
  pki::AddNodeOptions o;
  o.node = "seat-9A";
  o.valid_until = now_ - std::chrono::days(2);
  pki::add_node(dir_, o, now_);
  Node expired(proto_test::test_domain(7), "seat-9A", node("seat-9A"));
  EXPECT_FALSE(expired.ok());
}

TEST_F(PkiDds, ARetiredNodesOldFilesAreRefusedByNodesWithTheNewOnes) {
  const fs::path old_copy = dir_.string() + "-seat-1B-before-retire";
  fs::copy(node("seat-1B"), old_copy);
  pki::retire_node(dir_, "seat-1B", now_);
  const int domain = proto_test::test_domain(8);
  Node hub(domain, "cabin-hub", node("cabin-hub"));
  Node seat(domain, "seat-1A", node("seat-1A"));
  Node retired(domain, "seat-1B", old_copy);
  fs::remove_all(old_copy);
  ASSERT_TRUE(hub.ok() && seat.ok());
  ASSERT_TRUE(retired.ok());  // its own old files still agree with each other
  dds::DataWriter* writer = hub.writer(StateTraits::kName, "hub");
  dds::DataReader* current = seat.reader(StateTraits::kName, "hub");
  dds::DataReader* old = retired.reader(StateTraits::kName, "hub");
  ASSERT_TRUE(writer && current && old);
  ASSERT_TRUE(test_support::wait_until([&] { return matched(current) == 1; }, kMatchLimit));
  test_support::wait_until([] { return false; }, kNoMatchWatch);
  EXPECT_EQ(matched(old), 0);
  EXPECT_EQ(matched(writer), 1);
  EXPECT_TRUE(receives_state(writer, current));
}

}  // namespace
