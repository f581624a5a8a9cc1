// The thin Fast DDS adapter of the cabin network: a participant (RAII) and typed publishers and
// subscribers for the IDL types of proto/idl/cabin.idl.
//
// QoS comes from config/cabin-dds.xml (Fast DDS 2.9 profiles): an explicit file, else the file
// named by FASTRTPS_DEFAULT_PROFILES_FILE (the 2.x name; 3.x renamed it), else code defaults that
// equal the file. The domain id is always the caller's, never the file's.
//
// Security: with security_dir set (a node directory made by cabin-pki), the participant joins
// with DDS Security's builtin plugins (PKI-DH authentication, signed governance and permissions,
// AES-GCM): it talks only to nodes of the same cabin authority, and the permissions say which
// topics and partitions it may use (roles.hpp, docs/security.md).
//
// Errors: constructors throw std::runtime_error saying what failed ("cannot create DDS
// participant on domain 42: ..."), SecurityError when the node's security files are unusable
// (missing, expired, foreign, another node's); write(), take() and the callbacks never throw and
// report with bools and counters. Every received sample is checked with proto::validate() and
// against the writer's partition for the reader's role (why_refused); a bad one is dropped,
// counted and its reason kept (rejected(), last_rejection()). So is a sample whose bytes do not
// decode (checked_type.hpp): Fast DDS drops it, the Subscriber counts it.
//
// Callbacks run on a Fast DDS thread (the transport's receive thread, for the lowest latency):
// keep them short and thread-safe, and destroy the Subscriber before what its callback uses.
// Delivery is not "acknowledged": DataWriter::wait_for_acknowledgments can return seconds after a
// sample was delivered, so an application-level answer (acked_lockout_seq, CommandResult) is the
// only delivery signal the cabin uses.
//
//   proto::Participant participant({.domain_id = 42, .network = proto::Network::kLoopback,
//                                    .name = "cabin-hub"});
//   proto::Publisher<cabin::CabinState> state(participant);
//   state.write(sample);                                   // false if DDS refused it
//   proto::Subscriber<cabin::SeatStatus> statuses(participant,
//       [&](const cabin::SeatStatus& s, const proto::SampleMeta&) { on_status(s); });
//   statuses.matched();                                    // writers matched so far
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "proto/checked_type.hpp"
#include "proto/discovery.hpp"
#include "proto/roles.hpp"
#include "proto/topics.hpp"
#include "proto/validate.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class TopicDataType;
}  // namespace eprosima::fastdds::dds

namespace proto {

// Which participant profile: "cabin_loopback" (UDPv4 on 127.0.0.1 only, no shared memory: tests
// and many processes on one machine) or "cabin_network" (UDPv4 on the cabin network plus shared
// memory between processes of one host).
enum class Network : std::uint8_t { kLoopback, kCabin };
std::string_view participant_profile(Network network);

struct ParticipantOptions {
  int domain_id = 0;  // 0..232 (the RTPS port formula's limit)
  Network network = Network::kLoopback;
  std::string name = "cabin";  // participant name, shown by DDS tools
  // XML profiles to load; empty: FASTRTPS_DEFAULT_PROFILES_FILE if set, else code defaults.
  std::string profiles_file;
  Role role = Role::kOpen;  // which partitions it writes and reads (roles.hpp)
  std::string seat_id;      // Role::kSeat: the seat it speaks for
  // A node directory made by cabin-pki (cert, key, CAs, governance, permissions); empty: no DDS
  // Security (the --insecure comparison and tests off the cabin's roles).
  std::string security_dir;
  Discovery discovery;  // simple unless configured
};

// The node's security files are unusable, or Fast DDS refused them: the process must not join.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads an XML profiles file into Fast DDS (once per process and file). Empty string when
// loaded, else why not.
std::string load_profiles_file(const std::string& path);

struct SampleMeta {
  std::int64_t source_time_ns = 0;  // writer's timestamp, ns since epoch
  // The writer: its GUID (a restarted process is a new writer) and the partition it writes in,
  // as discovery announced it (the permissions bound it to the writer's identity).
  std::array<std::uint8_t, 16> writer_guid{};
  bool writer_known = false;
  std::string writer_partition;
};

namespace detail {
struct TopicSpec {
  std::string_view name;
  QosClass qos;
  PayloadMemory memory;
  std::string_view writer_profile;
  std::string_view reader_profile;
  eprosima::fastdds::dds::TopicDataType* (*make_type)();
};
template <typename T>
TopicSpec spec_of() {
  using Traits = TopicTraits<T>;
  return {
      Traits::kName,
      Traits::kQos,
      Traits::kMemory,
      Traits::kWriterProfile,
      Traits::kReaderProfile,
      []() -> eprosima::fastdds::dds::TopicDataType* { return new typename Traits::PubSubType(); }};
}
class WriterCore;
class ReaderCore;
}  // namespace detail

// Remote endpoints a participant's discovery has told it of and not yet removed, of every topic,
// matched or not (simple discovery tells every participant of every endpoint of the domain).
struct DiscoveredEndpoints {
  std::size_t writers = 0;
  std::size_t readers = 0;
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);  // throws std::runtime_error
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain_id() const;
  Role role() const;
  bool secured() const;  // joined with DDS Security
  // True when the participant's QoS came from the XML profile, false for code defaults.
  bool qos_from_xml() const;
  DiscoveryMode discovery_mode() const;
  // The names of the remote participants discovered and not yet gone, sorted (with DDS Security:
  // the authenticated ones). Fast DDS 2.9's get_discovered_participants is not implemented.
  std::vector<std::string> discovered_participants() const;
  DiscoveredEndpoints discovered_endpoints() const;
  eprosima::fastdds::dds::DomainParticipant& native();

 private:
  friend class detail::WriterCore;
  friend class detail::ReaderCore;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

namespace detail {

class WriterCore {
 public:
  WriterCore(Participant& participant, const TopicSpec& spec);  // throws
  ~WriterCore();
  WriterCore(const WriterCore&) = delete;
  WriterCore& operator=(const WriterCore&) = delete;
  bool write(const void* sample);
  std::size_t matched() const;
  bool qos_from_xml() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class ReaderCore {
 public:
  // on_data runs on a Fast DDS thread whenever samples arrive (may be empty: poll with take).
  // only_seat_id, when not empty, reads the topic through a content filter `seat_id = '<id>'`.
  ReaderCore(Participant& participant, const TopicSpec& spec, std::function<void()> on_data,
             std::string_view only_seat_id = {});
  ~ReaderCore();
  ReaderCore(const ReaderCore&) = delete;
  ReaderCore& operator=(const ReaderCore&) = delete;
  // Takes the next sample with data into *sample (a T of the topic's type); false when none.
  bool take_next(void* sample, SampleMeta* meta);
  // Why this participant's role refuses a sample of sample_seat_id from meta's writer ("" = ok).
  std::string why_refused(std::string_view sample_seat_id, const SampleMeta& meta) const;
  std::size_t matched() const;
  bool qos_from_xml() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace detail

template <typename T>
class Publisher {
 public:
  explicit Publisher(Participant& participant) : core_(participant, detail::spec_of<T>()) {}
  // False when DDS refused the sample (never throws). No delivery guarantee beyond the QoS.
  bool write(const T& sample) { return core_.write(&sample); }
  std::size_t matched() const { return core_.matched(); }
  bool qos_from_xml() const { return core_.qos_from_xml(); }

 private:
  detail::WriterCore core_;
};

// A seat's reader of a per-seat topic (one with a `seat_id` field the hub addresses: commands,
// acknowledgements, restored sets). The filter travels to the writer in discovery and the
// writer applies it, so the hub's answer to one seat goes to that seat only, not to all 30:
// 30 seats' fault records at a decompression made 900 deliveries of acknowledgements, and the
// seats' work on them delayed their vents (docs/cabin-network.md "Per-seat topics").
struct OnlySeat {
  std::string seat_id;  // must pass is_valid_seat_id(), or the constructor throws
};

template <typename T>
class Subscriber {
 public:
  using Callback = std::function<void(const T&, const SampleMeta&)>;
  using RejectCallback = std::function<void(const std::string&)>;

  // Poll mode: call take().
  explicit Subscriber(Participant& participant)
      : core_(participant, detail::spec_of<T>(), nullptr) {}
  // Listener mode: on_sample for each valid sample, on_reject (optional) for each dropped one.
  Subscriber(Participant& participant, Callback on_sample, RejectCallback on_reject = nullptr)
      : on_sample_(std::move(on_sample)),
        on_reject_(std::move(on_reject)),
        core_(participant, detail::spec_of<T>(), [this] { drain(); }) {}
  // Listener mode, this seat's samples only (OnlySeat).
  Subscriber(Participant& participant, const OnlySeat& seat, Callback on_sample,
             RejectCallback on_reject = nullptr)
      : on_sample_(std::move(on_sample)),
        on_reject_(std::move(on_reject)),
        core_(
            participant, detail::spec_of<T>(), [this] { drain(); }, seat.seat_id) {}
  ~Subscriber() = default;

  // Poll mode: the valid samples waiting (at most max); invalid ones are dropped and counted.
  std::vector<T> take(std::size_t max = 64) {
    std::vector<T> out;
    T sample;
    SampleMeta meta;
    while (out.size() < max && take_next(sample, meta)) {
      if (accept(sample, meta)) out.push_back(sample);
    }
    return out;
  }
  std::size_t matched() const { return core_.matched(); }
  bool qos_from_xml() const { return core_.qos_from_xml(); }
  std::uint64_t received() const { return received_.load(); }
  std::uint64_t rejected() const { return rejected_.load(); }
  std::string last_rejection() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_rejection_;
  }

 private:
  static std::string seat_id_of(const T& sample) {
    if constexpr (requires { sample.seat_id(); }) {
      return sample.seat_id().to_string();
    } else {
      return {};
    }
  }
  // core_.take_next, counting the samples Fast DDS dropped on the way because their bytes do not
  // decode (the type's deserialize runs on this thread, in the take).
  bool take_next(T& sample, SampleMeta& meta) {
    take_malformed_samples();  // not ours: a key computed on this thread before the take
    const bool taken = core_.take_next(&sample, &meta);
    const MalformedSamples malformed = take_malformed_samples();
    if (malformed.count > 0) {
      received_ += malformed.count;
      rejected_ += malformed.count;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_rejection_ = malformed.last_reason;
      }
      if (on_reject_) {
        for (std::uint64_t i = 0; i < malformed.count; ++i) on_reject_(malformed.last_reason);
      }
    }
    return taken;
  }
  bool accept(const T& sample, const SampleMeta& meta) {
    ++received_;
    std::string why = validate(sample);
    if (why.empty()) why = core_.why_refused(seat_id_of(sample), meta);
    if (why.empty()) return true;
    ++rejected_;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_rejection_ = why;
    }
    if (on_reject_) on_reject_(why);
    return false;
  }
  void drain() {
    T sample;
    SampleMeta meta;
    while (take_next(sample, meta)) {
      if (accept(sample, meta)) on_sample_(sample, meta);
    }
  }

  Callback on_sample_;
  RejectCallback on_reject_;
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> rejected_{0};
  mutable std::mutex mutex_;
  std::string last_rejection_;
  detail::ReaderCore core_;  // last: destroyed first, so no callback outlives the members
};

}  // namespace proto
