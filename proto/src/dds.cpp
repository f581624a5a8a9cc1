#include "proto/dds.hpp"

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/config.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>

#include "pki/node_check.hpp"
#include "pki/node_files.hpp"
#include "proto/qos_defaults.hpp"
#include "proto/seat_filter.hpp"

namespace proto {

namespace dds = eprosima::fastdds::dds;

namespace {

constexpr int kMaxDomainId = 232;  // RTPS default port mapping: 7400 + 250 * domain < 65536

// Profiles files loaded in this process, and whether each loaded.
std::mutex& profiles_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, std::string>& loaded_profiles() {
  static std::map<std::string, std::string> files;  // path -> error ("" = loaded)
  return files;
}
std::string profiles_env() {
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  return env != nullptr ? std::string(env) : std::string{};
}

struct QosShape {
  bool reliable;
  bool transient_local;
  std::int32_t depth;
};

QosShape shape_of(QosClass c) {
  switch (c) {
    case QosClass::kState:
      return {true, true, 1};
    case QosClass::kMap:
      return {false, false, 1};
    case QosClass::kCommand:
      return {true, false, 8};
    case QosClass::kRecord:
      return {true, true, 64};
  }
  return {true, false, 1};
}

// kPerSample: payload buffers sized per sample, and one sample object allocated up front instead
// of kAllocatedSamples (a reader's loan pool holds whole samples: 32 x 33 KB, each zeroed by
// fixed_string's constructor, was 1.1 MB of RSS per calibration reader, measured).
template <typename Qos>
void apply_memory(PayloadMemory memory, Qos& q) {
  const bool per_sample = memory == PayloadMemory::kPerSample;
  q.endpoint().history_memory_policy =
      per_sample ? eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE
                 : eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  if (per_sample) q.resource_limits().allocated_samples = kPerSampleAllocatedSamples;
}

template <typename Qos>
void apply_common(const QosShape& s, Qos& q) {
  q.reliability().kind =
      s.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind =
      s.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = s.depth;
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = s.depth;
  q.resource_limits().max_samples = kMaxInstances * s.depth;
  q.resource_limits().allocated_samples = kAllocatedSamples;
  q.data_sharing().off();
}

}  // namespace

dds::DataWriterQos default_writer_qos(QosClass c, PayloadMemory memory) {
  dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
  const QosShape s = shape_of(c);
  apply_common(s, q);
  apply_memory(memory, q);
  if (s.reliable) {
    q.reliable_writer_qos().times.heartbeatPeriod =
        eprosima::fastrtps::Duration_t(0, kHeartbeatPeriodNs);
  }
  return q;
}

dds::DataReaderQos default_reader_qos(QosClass c, PayloadMemory memory) {
  dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
  apply_common(shape_of(c), q);
  apply_memory(memory, q);
  return q;
}

dds::DomainParticipantQos default_participant_qos(Network network) {
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  if (network == Network::kLoopback) {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = kLoopbackInitialPeersRange;
    q.transport().user_transports.push_back(udp);
    q.transport().use_builtin_transports = false;
    eprosima::fastrtps::rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
    q.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  return q;
}

std::int32_t history_depth(QosClass c) { return shape_of(c).depth; }

std::string_view to_string(QosClass qos) {
  switch (qos) {
    case QosClass::kState:
      return "state";
    case QosClass::kMap:
      return "map";
    case QosClass::kCommand:
      return "command";
    case QosClass::kRecord:
      return "record";
  }
  return "?";
}

std::string_view participant_profile(Network network) {
  return network == Network::kLoopback ? "cabin_loopback" : "cabin_network";
}

std::string load_profiles_file(const std::string& path) {
  std::lock_guard<std::mutex> lock(profiles_mutex());
  auto& files = loaded_profiles();
  if (const auto it = files.find(path); it != files.end()) return it->second;
  std::string error;
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(path) !=
      ReturnCode_t::RETCODE_OK) {
    error = "cannot load DDS profiles from '" + path + "' (missing, or not Fast DDS 2.9 XML)";
  }
  files.emplace(path, error);
  return error;
}

// ---------------------------------------------------------------------------------------------

namespace {

using Guid = std::array<std::uint8_t, 16>;

Guid guid_bytes(const eprosima::fastrtps::rtps::GUID_t& guid) {
  Guid out{};
  std::memcpy(out.data(), guid.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, guid.entityId.value, 4);
  return out;
}

// Checks the node's files before Fast DDS sees them (its own refusal says only "failed"), then
// names them in the properties its builtin plugins read.
void apply_security(const ParticipantOptions& options, dds::DomainParticipantQos& qos,
                    const std::string& where) {
  const std::filesystem::path dir = options.security_dir;
  if (std::string problem = pki::check_node(dir, std::chrono::system_clock::now());
      !problem.empty()) {
    throw SecurityError(where + "security files unusable: " + problem);
  }
  const std::string node = pki::node_name(dir);
  if (!node_fits_role(node, options.role, options.seat_id)) {
    throw SecurityError(where + "the identity in " + dir.string() + " is " + node + ", not " +
                        node_name(options.role, options.seat_id));
  }
  auto& properties = qos.properties().properties();
  for (auto& [name, value] : pki::security_properties(pki::node_files(dir))) {
    properties.emplace_back(name, value);
  }
}

// Fast DDS 2.10 made discovery servers authenticate their clients; 2.9's server neither
// authenticates nor exchanges keys, so a secured cabin on it discovers nothing (measured: no
// participant, no match in 6 s) or, were governance to allow it, would discover unauthenticated.
constexpr bool kSecureDiscoveryServer = FASTRTPS_VERSION_MAJOR > 2 ||
                                        (FASTRTPS_VERSION_MAJOR == 2 &&
                                         FASTRTPS_VERSION_MINOR >= 10);

// RTPS's default multicast group for discovery (SPDP).
constexpr const char* kDefaultMulticastAddress = "239.255.0.1";

eprosima::fastrtps::rtps::Locator_t server_locator(const DiscoveryServer& server) {
  eprosima::fastrtps::rtps::Locator_t locator;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, server.address);
  eprosima::fastrtps::rtps::IPLocator::setPhysicalPort(locator, server.port);
  return locator;
}

// Simple discovery toward the hub's nodes (DiscoveryMode::kHubPeers), still Fast DDS's PDPSimple,
// so the security plugins authenticate every participant discovered as with kSimple.
//   A listed node listens for announcements at its entry's address and port (a port of its own,
//   above every participant's, so a seat knows it: a pinned participantId would not do, Fast
//   DDS moves a participant whose port is taken to the next one silently) and keeps the
//   default multicast locator and the profile's initial peers, so simple-discovery nodes
//   (tools, displays) still find it.
//   An unlisted node (a seat) has the listed entries as its only initial peers and no
//   multicast locator: its announcements reach the hub's nodes only, and it hears only those
//   that answer it (PDPSimple answers a new participant at its unicast locators at once), so
//   never another seat. Its unicast locator is "any address, port 0": Fast DDS fills in its
//   participant's port and the profile's interfaces (127.0.0.1 only on cabin_loopback).
// The QoS came from the XML profile first: these lists replace the profile's.
void apply_hub_peers(const Discovery& d, dds::DomainParticipantQos& qos, const std::string& where) {
  namespace rtps = eprosima::fastrtps::rtps;
  if (d.servers.empty() || d.servers.size() > static_cast<std::size_t>(kMaxDiscoveryServers)) {
    throw std::runtime_error(where + "discovery hub_peers needs 1.." +
                             std::to_string(kMaxDiscoveryServers) + " hub nodes");
  }
  if (d.server_id != kNotListed &&
      (d.server_id < 0 || static_cast<std::size_t>(d.server_id) >= d.servers.size())) {
    throw std::runtime_error(where + "discovery hub_peers: entry " + std::to_string(d.server_id) +
                             " is not in the list of " + std::to_string(d.servers.size()) +
                             " hub nodes");
  }
  auto& builtin = qos.wire_protocol().builtin;
  if (d.server_id != kNotListed) {
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(
        server_locator(d.servers[static_cast<std::size_t>(d.server_id)]));
    rtps::Locator_t multicast;
    rtps::IPLocator::setIPv4(multicast, kDefaultMulticastAddress);
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficMulticastLocatorList.push_back(multicast);  // port 0: the domain's
    return;
  }
  builtin.initialPeersList.clear();
  for (const DiscoveryServer& node : d.servers) {
    builtin.initialPeersList.push_back(server_locator(node));
  }
  builtin.metatrafficMulticastLocatorList.clear();
  rtps::Locator_t any;  // UDPv4, 0.0.0.0, port 0
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(any);
}

// Maps options.discovery onto Fast DDS's discovery server settings: a server listens at its own
// entry (metatraffic unicast) under its id's default GUID prefix and connects to the other
// servers; a client connects to every server. Neither announces to the initial peers.
void apply_discovery(const ParticipantOptions& options, dds::DomainParticipantQos& qos,
                     const std::string& where) {
  namespace rtps = eprosima::fastrtps::rtps;
  const Discovery& d = options.discovery;
  if (d.mode == DiscoveryMode::kSimple) return;
  if (d.mode == DiscoveryMode::kHubPeers) {
    apply_hub_peers(d, qos, where);
    return;
  }
  if (!kSecureDiscoveryServer && !options.security_dir.empty()) {
    throw SecurityError(where + "discovery " + std::string(to_string(d.mode)) + " with DDS " +
                        "Security needs Fast DDS 2.10 (" + FASTRTPS_VERSION_STR +
                        " authenticates nobody found through a server): use simple discovery");
  }
  if (d.servers.empty() || d.servers.size() > static_cast<std::size_t>(kMaxDiscoveryServers)) {
    throw std::runtime_error(where + "discovery " + std::string(to_string(d.mode)) + " needs 1.." +
                             std::to_string(kMaxDiscoveryServers) + " servers");
  }
  if (d.mode == DiscoveryMode::kServer &&
      (d.server_id < 0 || static_cast<std::size_t>(d.server_id) >= d.servers.size())) {
    throw std::runtime_error(where + "discovery server id " + std::to_string(d.server_id) +
                             " is not in the list of " + std::to_string(d.servers.size()) +
                             " servers");
  }
  auto& builtin = qos.wire_protocol().builtin;
  builtin.initialPeersList.clear();
  switch (d.mode) {
    case DiscoveryMode::kServer:
      builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::SERVER;
      break;
    case DiscoveryMode::kClient:
      builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
      break;
    case DiscoveryMode::kSuperClient:
      builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::SUPER_CLIENT;
      break;
    case DiscoveryMode::kSimple:
    case DiscoveryMode::kHubPeers:
      break;
  }
  for (std::size_t i = 0; i < d.servers.size(); ++i) {
    rtps::GuidPrefix_t prefix;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(i),
                                                                       prefix)) {
      throw std::runtime_error(where + "no default GUID prefix for server id " + std::to_string(i));
    }
    const rtps::Locator_t locator = server_locator(d.servers[i]);
    if (d.mode == DiscoveryMode::kServer && static_cast<int>(i) == d.server_id) {
      qos.wire_protocol().prefix = prefix;
      builtin.metatrafficUnicastLocatorList.clear();
      builtin.metatrafficUnicastLocatorList.push_back(locator);
      continue;
    }
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    server.guidPrefix = prefix;
    server.metatrafficUnicastLocatorList.push_back(locator);
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
}

// Where each discovered writer writes: the partition a sample's writer announced, so a reader
// can check it against its role (roles.hpp). Discovery reports a writer before it is matched.
// It also keeps the names of the participants discovered (Fast DDS 2.9 does not list them) and
// the readers discovered.
class WriterDirectory : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      dds::DomainParticipant* /*participant*/,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const Guid guid = guid_bytes(info.info.m_guid);
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::DISCOVERED_PARTICIPANT) {
      participants_[guid] = info.info.m_participantName.to_string();
    } else if (info.status == Status::REMOVED_PARTICIPANT ||
               info.status == Status::DROPPED_PARTICIPANT) {
      participants_.erase(guid);
      // Its endpoints go with it, reported or not.
      const auto same_participant = [&guid](const Guid& endpoint) {
        return std::equal(endpoint.begin(), endpoint.begin() + 12, guid.begin());
      };
      std::erase_if(partitions_, [&](const auto& entry) { return same_participant(entry.first); });
      std::erase_if(readers_, same_participant);
    }
  }

  std::vector<std::string> participant_names() const {
    std::vector<std::string> out;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [guid, name] : participants_) out.push_back(name);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  void on_publisher_discovery(dds::DomainParticipant* /*participant*/,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    const Guid guid = guid_bytes(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::REMOVED_WRITER) {
      partitions_.erase(guid);
      return;
    }
    const auto& names = info.info.m_qos.m_partition.getNames();
    partitions_[guid] = names.empty() ? std::string{} : names.front();
  }

  void on_subscriber_discovery(dds::DomainParticipant* /*participant*/,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
    const Guid guid = guid_bytes(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Status::REMOVED_READER) {
      readers_.erase(guid);
    } else {
      readers_.insert(guid);
    }
  }

  DiscoveredEndpoints endpoints() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {.writers = partitions_.size(), .readers = readers_.size()};
  }

  bool find(const Guid& guid, std::string* partition) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = partitions_.find(guid);
    if (it == partitions_.end()) return false;
    *partition = it->second;
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::map<Guid, std::string> partitions_;
  std::map<Guid, std::string> participants_;
  std::set<Guid> readers_;
};

}  // namespace

struct Participant::Impl {
  std::shared_ptr<dds::DomainParticipantFactory> factory;
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // guards topics and types
  std::map<std::string, dds::Topic*, std::less<>> topics;
  std::set<std::string> types;
  int domain_id = 0;
  bool qos_from_xml = false;
  bool profiles = false;
  bool secured = false;
  DiscoveryMode discovery_mode = DiscoveryMode::kSimple;
  Role role = Role::kOpen;
  Partitions partitions;
  std::array<std::uint8_t, 12> own_prefix{};
  WriterDirectory writers;

  void describe_writer(const eprosima::fastrtps::rtps::GUID_t& guid, SampleMeta& meta) const {
    meta.writer_guid = guid_bytes(guid);
    if (std::memcmp(guid.guidPrefix.value, own_prefix.data(), own_prefix.size()) == 0) {
      meta.writer_known = true;  // our own writer: discovery never reports it
      meta.writer_partition = partitions.publish;
      return;
    }
    meta.writer_known = writers.find(meta.writer_guid, &meta.writer_partition);
    if (!meta.writer_known) meta.writer_partition.clear();
  }

  dds::Topic* topic(const detail::TopicSpec& spec) {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = topics.find(spec.name); it != topics.end()) return it->second;
    dds::TypeSupport type(spec.make_type());
    const std::string& type_name = type.get_type_name();  // type outlives every use
    if (types.count(type_name) == 0) {
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("cannot register DDS type " + type_name + " on domain " +
                                 std::to_string(domain_id));
      }
      types.insert(type_name);
    }
    dds::Topic* t =
        participant->create_topic(std::string(spec.name), type_name, dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) {
      throw std::runtime_error("cannot create DDS topic " + std::string(spec.name) + " on domain " +
                               std::to_string(domain_id));
    }
    topics.emplace(std::string(spec.name), t);
    return t;
  }

  // The topic's readers of one seat's samples, through a content filter on `seat_id`.
  dds::ContentFilteredTopic* seat_topic(const detail::TopicSpec& spec, std::string_view seat_id) {
    if (!is_valid_seat_id(seat_id)) {
      throw std::runtime_error("cannot filter DDS topic " + std::string(spec.name) +
                               " on seat id '" + std::string(seat_id) +
                               "': not a seat id (12C: a row 1..999 and a letter A..K)");
    }
    dds::Topic* related = topic(spec);
    const std::string name = std::string(spec.name) + "/seat/" + std::string(seat_id);
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = filtered_topics.find(name); it != filtered_topics.end()) return it->second;
    dds::ContentFilteredTopic* t = participant->create_contentfilteredtopic(
        name, related, std::string(kSeatFilterExpression), {seat_filter_parameter(seat_id)},
        kSeatFilterClass);
    if (t == nullptr) {
      throw std::runtime_error("cannot create DDS content filter " + name + " on domain " +
                               std::to_string(domain_id));
    }
    filtered_topics.emplace(name, t);
    return t;
  }
  std::map<std::string, dds::ContentFilteredTopic*, std::less<>> filtered_topics;
};

Participant::Participant(const ParticipantOptions& options) : impl_(std::make_unique<Impl>()) {
  const std::string where =
      "cannot create DDS participant on domain " + std::to_string(options.domain_id) + ": ";
  if (options.domain_id < 0 || options.domain_id > kMaxDomainId) {
    throw std::runtime_error(where + "the domain id must be 0.." + std::to_string(kMaxDomainId));
  }
  impl_->factory = dds::DomainParticipantFactory::get_shared_instance();
  impl_->domain_id = options.domain_id;
  impl_->role = options.role;
  impl_->partitions = partitions_of(options.role, options.seat_id);
  if (options.role == Role::kSeat && !is_valid_seat_id(options.seat_id)) {
    throw std::runtime_error(where + "'" + options.seat_id + "' is not a seat id");
  }

  // An explicit file must load; the environment's file is Fast DDS's own default, so a broken
  // one falls back to code defaults (Fast DDS has logged why). Fast DDS keeps loaded profiles for
  // the whole process, so a participant given neither uses the code's defaults even after another
  // one in the same process loaded a file.
  if (!options.profiles_file.empty()) {
    if (std::string error = load_profiles_file(options.profiles_file); !error.empty()) {
      throw std::runtime_error(where + error);
    }
    impl_->profiles = true;
  } else if (const std::string env = profiles_env(); !env.empty()) {
    impl_->profiles = load_profiles_file(env).empty();
  }

  dds::DomainParticipantQos qos;
  if (impl_->profiles &&
      impl_->factory->get_participant_qos_from_profile(
          std::string(participant_profile(options.network)), qos) == ReturnCode_t::RETCODE_OK) {
    impl_->qos_from_xml = true;
  } else {
    qos = default_participant_qos(options.network);
  }
  qos.name(options.name);
  impl_->secured = !options.security_dir.empty();
  apply_discovery(options, qos, where);
  impl_->discovery_mode = options.discovery.mode;
  if (impl_->secured) apply_security(options, qos, where);
  impl_->participant =
      impl_->factory->create_participant(static_cast<dds::DomainId_t>(options.domain_id), qos,
                                         &impl_->writers, dds::StatusMask::none());
  if (impl_->participant == nullptr && impl_->secured) {
    throw SecurityError(where + "Fast DDS refused the security files in " + options.security_dir +
                        " (its log says why)");
  }
  if (impl_->participant == nullptr) {
    throw std::runtime_error(where + "Fast DDS refused it (its log says why: ports in use, " +
                             "a bad transport, ...)");
  }
  std::memcpy(impl_->own_prefix.data(), impl_->participant->guid().guidPrefix.value,
              impl_->own_prefix.size());
  // Every participant knows the seat filter: a seat's readers use it, the hub's writers apply it.
  static SeatFilterFactory seat_filter_factory;
  if (impl_->participant->register_content_filter_factory(kSeatFilterClass, &seat_filter_factory) !=
      ReturnCode_t::RETCODE_OK) {
    impl_->factory->delete_participant(impl_->participant);
    throw std::runtime_error(where + "cannot register the seat filter");
  }
  dds::PublisherQos publisher_qos = dds::PUBLISHER_QOS_DEFAULT;
  if (!impl_->partitions.publish.empty()) {
    publisher_qos.partition().push_back(impl_->partitions.publish.c_str());
  }
  dds::SubscriberQos subscriber_qos = dds::SUBSCRIBER_QOS_DEFAULT;
  for (const std::string& name : impl_->partitions.subscribe) {
    subscriber_qos.partition().push_back(name.c_str());
  }
  impl_->publisher = impl_->participant->create_publisher(publisher_qos);
  impl_->subscriber = impl_->participant->create_subscriber(subscriber_qos);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    impl_->participant->delete_contained_entities();
    impl_->factory->delete_participant(impl_->participant);
    throw std::runtime_error(where + "cannot create its publisher or subscriber");
  }
}

Participant::~Participant() {
  if (impl_->participant != nullptr) {
    impl_->participant->delete_contained_entities();
    impl_->factory->delete_participant(impl_->participant);
  }
}

int Participant::domain_id() const { return impl_->domain_id; }
Role Participant::role() const { return impl_->role; }
bool Participant::secured() const { return impl_->secured; }
bool Participant::qos_from_xml() const { return impl_->qos_from_xml; }
DiscoveryMode Participant::discovery_mode() const { return impl_->discovery_mode; }
std::vector<std::string> Participant::discovered_participants() const {
  return impl_->writers.participant_names();
}
DiscoveredEndpoints Participant::discovered_endpoints() const { return impl_->writers.endpoints(); }
dds::DomainParticipant& Participant::native() { return *impl_->participant; }

// ---------------------------------------------------------------------------------------------

namespace detail {

struct WriterCore::Impl {
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* writer = nullptr;
  bool qos_from_xml = false;
};

WriterCore::WriterCore(Participant& participant, const TopicSpec& spec)
    : impl_(std::make_unique<Impl>()) {
  Participant::Impl& p = *participant.impl_;
  dds::Topic* topic = p.topic(spec);
  dds::DataWriterQos qos;
  if (p.profiles && p.publisher->get_datawriter_qos_from_profile(std::string(spec.writer_profile),
                                                                 qos) == ReturnCode_t::RETCODE_OK) {
    impl_->qos_from_xml = true;
  } else {
    qos = default_writer_qos(spec.qos, spec.memory);
  }
  // Filter for every seat's reader, not Fast DDS's default 32: past it, a seat would get every
  // other seat's samples again. Entries are made as readers match.
  qos.writer_resource_limits().reader_filters_allocation.maximum =
      std::numeric_limits<std::size_t>::max();
  impl_->publisher = p.publisher;
  impl_->writer = p.publisher->create_datawriter(topic, qos, nullptr, dds::StatusMask::none());
  if (impl_->writer == nullptr) {
    throw std::runtime_error("cannot create DDS writer for " + std::string(spec.name) +
                             " on domain " + std::to_string(p.domain_id) +
                             " (inconsistent QoS in profile " + std::string(spec.writer_profile) +
                             "?)");
  }
}

WriterCore::~WriterCore() {
  if (impl_->writer != nullptr) impl_->publisher->delete_datawriter(impl_->writer);
}

bool WriterCore::write(const void* sample) {
  return impl_->writer->write(const_cast<void*>(sample));
}

std::size_t WriterCore::matched() const {
  dds::PublicationMatchedStatus status;
  if (impl_->writer->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK) return 0;
  return static_cast<std::size_t>(status.current_count);
}

bool WriterCore::qos_from_xml() const { return impl_->qos_from_xml; }

struct ReaderCore::Impl : public dds::DataReaderListener {
  const Participant::Impl* participant = nullptr;
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  std::function<void()> on_data;
  bool qos_from_xml = false;

  void on_data_available(dds::DataReader* /*reader*/) override {
    if (on_data) on_data();
  }
};

ReaderCore::ReaderCore(Participant& participant, const TopicSpec& spec,
                       std::function<void()> on_data, std::string_view only_seat_id)
    : impl_(std::make_unique<Impl>()) {
  Participant::Impl& p = *participant.impl_;
  dds::TopicDescription* topic = only_seat_id.empty()
                                     ? static_cast<dds::TopicDescription*>(p.topic(spec))
                                     : p.seat_topic(spec, only_seat_id);
  dds::DataReaderQos qos;
  if (p.profiles && p.subscriber->get_datareader_qos_from_profile(
                        std::string(spec.reader_profile), qos) == ReturnCode_t::RETCODE_OK) {
    impl_->qos_from_xml = true;
  } else {
    qos = default_reader_qos(spec.qos, spec.memory);
  }
  impl_->participant = &p;
  impl_->subscriber = p.subscriber;
  impl_->on_data = std::move(on_data);
  dds::DataReaderListener* listener = impl_->on_data ? impl_.get() : nullptr;
  impl_->reader = p.subscriber->create_datareader(
      topic, qos, listener,
      listener != nullptr ? dds::StatusMask::data_available() : dds::StatusMask::none());
  if (impl_->reader == nullptr) {
    throw std::runtime_error("cannot create DDS reader for " + std::string(spec.name) +
                             " on domain " + std::to_string(p.domain_id) +
                             " (inconsistent QoS in profile " + std::string(spec.reader_profile) +
                             "?)");
  }
}

ReaderCore::~ReaderCore() {
  if (impl_->reader != nullptr) {
    impl_->reader->set_listener(nullptr);
    impl_->subscriber->delete_datareader(impl_->reader);
  }
}

bool ReaderCore::take_next(void* sample, SampleMeta* meta) {
  dds::SampleInfo info;
  while (impl_->reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // dispose / unregister notifications
    if (meta != nullptr) {
      meta->source_time_ns =
          static_cast<std::int64_t>(info.source_timestamp.seconds()) * 1'000'000'000 +
          info.source_timestamp.nanosec();
      impl_->participant->describe_writer(info.sample_identity.writer_guid(), *meta);
    }
    return true;
  }
  return false;
}

std::size_t ReaderCore::matched() const {
  dds::SubscriptionMatchedStatus status;
  if (impl_->reader->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK) {
    return 0;
  }
  return static_cast<std::size_t>(status.current_count);
}

bool ReaderCore::qos_from_xml() const { return impl_->qos_from_xml; }

std::string ReaderCore::why_refused(std::string_view sample_seat_id, const SampleMeta& meta) const {
  return proto::why_refused(impl_->participant->role, meta.writer_known, meta.writer_partition,
                            sample_seat_id);
}

}  // namespace detail
}  // namespace proto
