// cabin-intruder: an attacker on the cabin network, for the security tests. It uses what anyone
// with the project's generated types has: the Fast DDS API directly (not proto::Participant, whose
// own checks an attacker would not run), a partition of its choosing and, optionally, a node's
// security files (a stolen or misused identity).
//
//   cabin-intruder --domain 42 state --lockout off --phase 4 --seq 9 --repeat 20
//   cabin-intruder --domain 42 --security pki/seat-1A status --seat 1B --pressure-kpa 50
//   cabin-intruder --domain 42 command --seat 1A --kind reset_fault
//   cabin-intruder --domain 42 ack --seat 1A --record 1A-1-1
//
// It writes the sample --repeat times, --period-ms apart, once a reader has matched (or when
// --wait-ms has passed), and meanwhile reads seat_status from every seat partition. It prints one
// JSON line: {"created":true,"matched":1,"written":20,"statuses_heard":0,"error":""}.
// Exit: 0 it wrote to at least one matched reader; 3 no reader ever matched; 4 DDS refused to
// create the participant or the writer (permissions, certificates); 2 usage.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

#include "common/version.hpp"
#include "pki/node_files.hpp"
#include "proto/qos_defaults.hpp"
#include "proto/samples.hpp"
#include "proto/topics.hpp"

namespace {

namespace dds = eprosima::fastdds::dds;
using Clock = std::chrono::steady_clock;

struct Options {
  int domain = 0;
  std::string security_dir;
  std::string partition;  // empty: the topic's own (hub topics "hub", seat topics "seat-<seat>")
  int repeat = 1;
  int period_ms = 100;
  int wait_ms = 10'000;
  // state
  std::string lockout = "off";
  int phase = cabin::PHASE_CRUISE;
  std::uint32_t seq = 1;
  // seat samples and commands
  std::string seat = "1A";
  double pressure_kpa = 50.0;
  std::string kind = "reset_fault";
  std::string record = "1A-1-1";
  bool stored = true;
};

struct Outcome {
  bool created = false;
  std::size_t matched = 0;
  int written = 0;
  std::atomic<int> statuses_heard{0};
  std::string error;
};

dds::DomainParticipantQos participant_qos(const Options& o) {
  dds::DomainParticipantQos qos = proto::default_participant_qos(proto::Network::kLoopback);
  qos.name("cabin-intruder");
  if (o.security_dir.empty()) return qos;
  auto& properties = qos.properties().properties();
  for (auto& [name, value] : pki::security_properties(pki::node_files(o.security_dir))) {
    properties.emplace_back(name, value);
  }
  return qos;
}

class StatusCounter : public dds::DataReaderListener {
 public:
  explicit StatusCounter(std::atomic<int>& heard) : heard_(heard) {}
  void on_data_available(dds::DataReader* reader) override {
    cabin::SeatStatus s;
    dds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) ++heard_;
    }
  }

 private:
  std::atomic<int>& heard_;
};

// One participant with a writer of T in `partition` and a reader of every seat's status.
template <typename T>
class Intruder {
 public:
  Intruder(const Options& o, const std::string& partition, Outcome& out)
      : out_(out), counter_(out.statuses_heard) {
    factory_ = dds::DomainParticipantFactory::get_instance();
    participant_ =
        factory_->create_participant(static_cast<dds::DomainId_t>(o.domain), participant_qos(o));
    if (participant_ == nullptr) {
      out_.error = "DDS refused the participant";
      return;
    }
    write_type_.reset(new typename proto::TopicTraits<T>::PubSubType());
    status_type_.reset(new cabin::SeatStatusPubSubType());
    write_type_.register_type(participant_);
    status_type_.register_type(participant_);
    using Traits = proto::TopicTraits<T>;
    dds::Topic* topic = participant_->create_topic(
        std::string(Traits::kName), write_type_.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    dds::PublisherQos pq = dds::PUBLISHER_QOS_DEFAULT;
    if (!partition.empty()) pq.partition().push_back(partition.c_str());
    dds::Publisher* publisher = participant_->create_publisher(pq);
    if (topic == nullptr || publisher == nullptr) {
      out_.error = "DDS refused the topic or the publisher";
      return;
    }
    writer_ = publisher->create_datawriter(
        topic, proto::default_writer_qos(Traits::kQos, Traits::kMemory));
    if (writer_ == nullptr) {
      out_.error = "DDS refused a writer of " + std::string(Traits::kName) + " in partition '" +
                   partition + "'";
      return;
    }
    out_.created = true;
    listen_to_statuses();
  }
  ~Intruder() {
    if (participant_ == nullptr) return;
    if (reader_ != nullptr) reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    factory_->delete_participant(participant_);
  }
  Intruder(const Intruder&) = delete;
  Intruder& operator=(const Intruder&) = delete;

  void run(const Options& o, const T& sample) {
    if (writer_ == nullptr) return;
    const auto deadline = Clock::now() + std::chrono::milliseconds(o.wait_ms);
    while (matched() == 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    out_.matched = matched();
    if (out_.matched == 0) return;
    for (int i = 0; i < o.repeat; ++i) {
      T copy = sample;
      if constexpr (std::is_same_v<T, cabin::CabinState>) {
        copy.sample_seq(static_cast<std::uint64_t>(i) + 1);
        copy.hub_time_ms(proto::wall_clock_ms());
      }
      if (writer_->write(&copy)) ++out_.written;
      std::this_thread::sleep_for(std::chrono::milliseconds(o.period_ms));
    }
    out_.matched = std::max(out_.matched, matched());
  }

 private:
  std::size_t matched() const {
    dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return static_cast<std::size_t>(status.current_count);
  }
  void listen_to_statuses() {
    dds::Topic* topic =
        participant_->create_topic(std::string(proto::TopicTraits<cabin::SeatStatus>::kName),
                                   status_type_.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back("seat-*");
    dds::Subscriber* subscriber = participant_->create_subscriber(sq);
    if (topic == nullptr || subscriber == nullptr) return;
    // A reader may be refused by the permissions; the writer's attack goes on without it.
    reader_ =
        subscriber->create_datareader(topic, proto::default_reader_qos(proto::QosClass::kState),
                                      &counter_, dds::StatusMask::data_available());
  }

  Outcome& out_;
  StatusCounter counter_;
  dds::DomainParticipantFactory* factory_ = nullptr;
  dds::DomainParticipant* participant_ = nullptr;
  dds::TypeSupport write_type_;
  dds::TypeSupport status_type_;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
};

template <typename T>
void attack(const Options& o, const std::string& own_partition, const T& sample, Outcome& out) {
  Intruder<T> intruder(o, o.partition.empty() ? own_partition : o.partition, out);
  intruder.run(o, sample);
}

cabin::CabinState forged_state(const Options& o) {
  cabin::CabinState s = proto::make_cabin_state(proto::wall_clock_ms());
  s.phase(static_cast<cabin::FlightPhase>(o.phase));
  const bool on = o.lockout == "on";
  s.lockout_active(on);
  s.lockout_reason(on ? cabin::LOCKOUT_TAXI : cabin::LOCKOUT_NONE);
  s.lockout_seq(o.seq);
  return s;
}

cabin::SeatCommand forged_command(const Options& o) {
  cabin::SeatCommand c;
  c.seat_id(o.seat);
  c.command_id("intruder-" + std::to_string(proto::wall_clock_ms()));
  c.issued_ms(proto::wall_clock_ms());
  c.valid_until_ms(proto::wall_clock_ms() + 60'000);
  if (o.kind == "manual") {
    c.kind(cabin::CMD_SET_MODE);
    c.mode(cabin::MODE_MANUAL);
    c.manual_air_spring_kpa({5.5F, 5.5F});
  } else {
    c.kind(cabin::CMD_RESET_FAULT);
    c.fault_mask(0xFFFFFFFFU);
  }
  c.profile().passenger_id("nobody");
  return c;
}

cabin::SeatStatus forged_status(const Options& o) {
  cabin::SeatStatus s = proto::make_seat_status(o.seat, proto::wall_clock_ms());
  s.sample_seq(1);
  s.seat_cabin_pressure_valid(true);
  s.seat_cabin_pressure_kpa(static_cast<float>(o.pressure_kpa));
  return s;
}

cabin::MaintenanceAck forged_ack(const Options& o) {
  cabin::MaintenanceAck a;
  a.seat_id(o.seat);
  a.record_id(o.record);
  a.stored(o.stored);
  a.message(o.stored ? "" : "refused");
  a.hub_time_ms(proto::wall_clock_ms());
  return a;
}

cabin::MaintenanceRecord forged_record(const Options& o) {
  cabin::MaintenanceRecord r;
  r.seat_id(o.seat);
  r.record_id(o.record);
  r.kind(cabin::MAINT_ZERO_CHECK);
  r.started_ms(proto::wall_clock_ms() - 1000);
  r.finished_ms(proto::wall_clock_ms());
  r.duration_ms(1000);
  r.passed(true);
  r.summary("zero check passed");
  r.details_json("{}");
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-intruder: an attacker on the cabin network (security tests)"};
  common::add_version_flag(app, "cabin-intruder");
  app.require_subcommand(1);
  Options o;
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--security", o.security_dir, "a node directory from cabin-pki to use");
  app.add_option("--partition", o.partition, "write in this partition instead of the topic's");
  app.add_option("--repeat", o.repeat, "samples to write")->check(CLI::Range(1, 10'000));
  app.add_option("--period-ms", o.period_ms, "between samples")->check(CLI::Range(1, 60'000));
  app.add_option("--wait-ms", o.wait_ms, "wait this long for a reader")
      ->check(CLI::Range(1, 120'000));
  CLI::App* state = app.add_subcommand("state", "a CabinState as if from the hub");
  state->add_option("--lockout", o.lockout, "on or off")->check(CLI::IsMember({"on", "off"}));
  state->add_option("--phase", o.phase, "FlightPhase number (4: cruise)")->check(CLI::Range(0, 9));
  state->add_option("--seq", o.seq, "lockout_seq");
  CLI::App* command = app.add_subcommand("command", "a SeatCommand as if from the hub");
  CLI::App* status = app.add_subcommand("status", "a SeatStatus as if from a seat");
  CLI::App* ack = app.add_subcommand("ack", "a MaintenanceAck as if from the hub");
  CLI::App* record = app.add_subcommand("record", "a MaintenanceRecord as if from a seat");
  for (CLI::App* sub : {command, status, ack, record}) {
    sub->add_option("--seat", o.seat, "seat id");
  }
  command->add_option("--kind", o.kind, "reset_fault or manual")
      ->check(CLI::IsMember({"reset_fault", "manual"}));
  status->add_option("--pressure-kpa", o.pressure_kpa, "the cabin pressure it reports");
  ack->add_option("--record", o.record, "record id");
  ack->add_option("--stored", o.stored, "true: stored, false: refused (the seat drops it)");
  record->add_option("--record", o.record, "record id");
  CLI11_PARSE(app, argc, argv);

  Outcome out;
  const std::string seat_partition = "seat-" + o.seat;
  if (state->parsed()) attack(o, "hub", forged_state(o), out);
  if (command->parsed()) attack(o, "hub", forged_command(o), out);
  if (ack->parsed()) attack(o, "hub", forged_ack(o), out);
  if (status->parsed()) attack(o, seat_partition, forged_status(o), out);
  if (record->parsed()) attack(o, seat_partition, forged_record(o), out);
  std::printf(
      "{\"created\":%s,\"matched\":%zu,\"written\":%d,\"statuses_heard\":%d,\"error\":\"%s\"}\n",
      out.created ? "true" : "false", out.matched, out.written, out.statuses_heard.load(),
      out.error.c_str());
  std::fflush(stdout);
  // Without the exit handlers: Fast DDS 2.9's PKI-DH leaks its OpenSSL handshake objects when an
  // authentication fails (a foreign certificate), and this attacker's leak report would take
  // the place of its exit code under LeakSanitizer.
  std::_Exit(!out.created ? 4 : out.matched > 0 ? 0 : 3);
}
