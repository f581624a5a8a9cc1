// dds-fanout-bench: the raw Fast DDS fan-out latency of the cabin's lockout path on this machine,
// the floor the system benchmark compares against. One writer publishes a CabinState with a new
// lockout_seq; N reader processes (this executable re-run with --role reader) each answer with a
// SeatStatus acknowledging it; a round's latency is the time from write() until all N answers
// arrived. Same topics, QoS and profile as the cabin, no seat logic in between.
//
//   dds-fanout-bench --readers 30 --rounds 100        # prints one JSON object
//
// Bounded: discovery waits at most --discovery-timeout-ms, each round at most --round-timeout-ms
// (a round that times out is counted, not measured), and every reader is stopped by its PID.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/exit_status.hpp"
#include "common/version.hpp"
#include "proto/dds.hpp"
#include "proto/samples.hpp"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::atomic<bool> g_stop{false};
void on_signal(int /*sig*/) { g_stop = true; }

struct Options {
  int readers = 30;
  int rounds = 100;
  int warmup = 5;
  int domain = -1;
  std::string profiles = CABIN_DDS_PROFILES;
  std::string network = "loopback";
  int discovery_timeout_ms = 30'000;
  int round_timeout_ms = 1000;
  int gap_ms = 10;
  std::string role = "writer";
  std::string seat;
  // Who answers: the DDS callback itself, or a second thread the callback hands the sample to
  // (as a seat agent hands it to its loop thread): the cost of that one thread wake-up.
  std::string reply_from = "callback";
};

// The writer plays the hub, each reader a seat: the partitions the cabin really uses.
proto::ParticipantOptions participant_options(const Options& o, const std::string& name,
                                              proto::Role role, const std::string& seat = {}) {
  return {.domain_id = o.domain,
          .network = o.network == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback,
          .name = name,
          .profiles_file = o.profiles,
          .role = role,
          .seat_id = seat,
          .security_dir = {},
          .discovery = {}};
}

std::string seat_name(int i) { return std::to_string(1 + i / 6) + static_cast<char>('A' + i % 6); }

int run_reader(const Options& o) {
  proto::Participant participant(
      participant_options(o, "fanout-reader-" + o.seat, proto::Role::kSeat, o.seat));
  proto::Publisher<cabin::SeatStatus> status(participant);
  std::mutex mutex;
  std::uint64_t sample_seq = 0;
  cabin::SeatStatus reply = proto::make_seat_status(o.seat, 0);
  auto answer = [&](std::uint32_t lockout_seq) {
    std::lock_guard<std::mutex> lock(mutex);
    reply.sample_seq(++sample_seq);
    reply.acked_lockout_seq(lockout_seq);
    reply.agent_time_ms(proto::wall_clock_ms());
    status.write(reply);
  };
  // --reply-from thread: a one-slot hand-off to a second thread.
  std::mutex handoff_mutex;
  std::condition_variable handoff;
  std::vector<std::uint32_t> pending;
  bool done = false;
  std::thread worker;
  const bool via_thread = o.reply_from == "thread";
  if (via_thread) {
    worker = std::thread([&] {
      std::unique_lock<std::mutex> lock(handoff_mutex);
      while (true) {
        handoff.wait(lock, [&] { return done || !pending.empty(); });
        if (done) return;
        std::vector<std::uint32_t> seqs;
        seqs.swap(pending);
        lock.unlock();
        for (std::uint32_t seq : seqs) answer(seq);
        lock.lock();
      }
    });
  }
  proto::Subscriber<cabin::CabinState> state(
      participant, [&](const cabin::CabinState& s, const proto::SampleMeta&) {
        if (!via_thread) {
          answer(s.lockout_seq());
          return;
        }
        {
          std::lock_guard<std::mutex> lock(handoff_mutex);
          pending.push_back(s.lockout_seq());
        }
        handoff.notify_one();
      });
  while (!g_stop) std::this_thread::sleep_for(milliseconds(20));
  if (via_thread) {
    {
      std::lock_guard<std::mutex> lock(handoff_mutex);
      done = true;
    }
    handoff.notify_one();
    worker.join();
  }
  return 0;
}

class Readers {
 public:
  Readers(const Options& o, const std::string& self) {
    for (int i = 0; i < o.readers; ++i) {
      std::vector<std::string> argv = {self,
                                       "--role",
                                       "reader",
                                       "--seat",
                                       seat_name(i),
                                       "--domain",
                                       std::to_string(o.domain),
                                       "--profiles",
                                       o.profiles,
                                       "--network",
                                       o.network,
                                       "--reply-from",
                                       o.reply_from};
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
      pid_t pid = -1;
      const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0) throw std::runtime_error("cannot start reader " + std::to_string(i));
      pids_.push_back(pid);
      names_.push_back(seat_name(i));
    }
  }
  ~Readers() { stop(); }
  const std::vector<pid_t>& pids() const { return pids_; }
  Readers(const Readers&) = delete;
  Readers& operator=(const Readers&) = delete;

  // The readers that have ended, each with how ("reader seat-3 (pid 812) killed by signal 9
  // (SIGKILL)"); a reader's own log lines went to this process's stderr before it.
  std::vector<std::string> ended() {
    std::vector<std::string> out;
    for (std::size_t i = 0; i < pids_.size(); ++i) {
      int status = 0;
      if (pids_[i] > 0 && ::waitpid(pids_[i], &status, WNOHANG) == pids_[i]) {
        out.push_back("reader " + names_[i] + " (pid " + std::to_string(pids_[i]) + ") " +
                      common::describe_wait_status(status));
        pids_[i] = -1;  // reaped: stop() must not signal a pid the kernel may reuse
      }
    }
    return out;
  }

  void stop() {
    std::erase(pids_, pid_t{-1});
    for (pid_t pid : pids_) ::kill(pid, SIGTERM);
    const auto deadline = Clock::now() + milliseconds(5000);
    for (pid_t pid : pids_) {
      int status = 0;
      while (::waitpid(pid, &status, WNOHANG) == 0) {
        if (Clock::now() > deadline) {
          ::kill(pid, SIGKILL);
          ::waitpid(pid, &status, 0);
          break;
        }
        std::this_thread::sleep_for(milliseconds(10));
      }
    }
    pids_.clear();
    names_.clear();
  }

 private:
  std::vector<pid_t> pids_;
  std::vector<std::string> names_;
};

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

// The CPU every thread of these processes has had, ns (the first field of
// /proc/PID/task/TID/schedstat): what a round costs the machine, to set beside what a lockout
// toggle costs the simulated cabin (cabin-sim's benchmark.cpu_per_toggle_ms, which reads the
// same files through cabin_sim::ThreadCpuClock; proto's tools do not depend on cabin-sim).
std::int64_t cpu_ns(const std::vector<pid_t>& pids) {
  std::int64_t total = 0;
  for (pid_t pid : pids) {
    std::error_code ec;
    for (const auto& task :
         std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
      std::ifstream in(task.path() / "schedstat");
      std::int64_t ns = 0;
      if (in >> ns) total += ns;
    }
  }
  return total;
}

std::int64_t this_thread_cpu_ns() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

nlohmann::json cpu_summary(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {{"what",
           "CPU ms the writer's and every reader's threads had in a round, from just before the "
           "write until after every reader had answered"},
          {"p50", percentile(v, 0.50)},
          {"p99", percentile(v, 0.99)},
          {"count", v.size()}};
}

// Which readers have acknowledged the current round's lockout_seq; fed by the DDS callback.
class AckTracker {
 public:
  explicit AckTracker(std::size_t expected) : expected_(expected) {}

  void on_status(const cabin::SeatStatus& s) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.acked_lockout_seq() != current_ || acked_.size() == expected_) return;
    acked_.insert(s.seat_id().to_string());
    if (acked_.size() == expected_) {
      all_acked_at_ = now;
      cv_.notify_all();
    }
  }
  void start_round(std::uint32_t lockout_seq) {
    std::lock_guard<std::mutex> lock(mutex_);
    current_ = lockout_seq;
    acked_.clear();
  }
  std::unique_lock<std::mutex> lock() { return std::unique_lock<std::mutex>(mutex_); }
  // With lock() held: true once every reader answered, false after timeout.
  bool wait_all(std::unique_lock<std::mutex>& lock, milliseconds timeout) {
    return cv_.wait_for(lock, timeout, [&] { return acked_.size() == expected_; });
  }
  Clock::time_point all_acked_at() const { return all_acked_at_; }  // with lock() held

 private:
  const std::size_t expected_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint32_t current_ = 0;
  std::set<std::string> acked_;
  Clock::time_point all_acked_at_;
};

// Until the writer and every reader have matched both topics; false (and why, on stderr) once
// the discovery timeout has passed or the bench is stopped.
bool wait_for_discovery(const Options& o, const proto::Publisher<cabin::CabinState>& state,
                        const proto::Subscriber<cabin::SeatStatus>& statuses, Readers& readers) {
  const auto expected = static_cast<std::size_t>(o.readers);
  const auto discovery_deadline = Clock::now() + milliseconds(o.discovery_timeout_ms);
  while (!(state.matched() == expected && statuses.matched() == expected)) {
    if (Clock::now() > discovery_deadline || g_stop) {
      std::cerr << "dds-fanout-bench: discovery incomplete after " << o.discovery_timeout_ms
                << " ms: state matched " << state.matched() << ", status matched "
                << statuses.matched() << " of " << expected << "\n";
      for (const std::string& end : readers.ended()) std::cerr << "  " << end << "\n";
      return false;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  return true;
}

// cpu_ns(pids), adding to reading_ns what the reading cost this thread (taken off again).
std::int64_t read_cpu_ns(const std::vector<pid_t>& pids, std::int64_t& reading_ns) {
  const std::int64_t from_ns = this_thread_cpu_ns();
  const std::int64_t total_ns = cpu_ns(pids);
  reading_ns += this_thread_cpu_ns() - from_ns;
  return total_ns;
}

// Round lockout_seq's CabinState: the lockout toggles every round.
void set_round(cabin::CabinState& sample, std::uint32_t lockout_seq) {
  sample.sample_seq(static_cast<std::uint64_t>(lockout_seq));
  sample.lockout_seq(lockout_seq);
  sample.lockout_active(lockout_seq % 2 == 1);
  sample.lockout_reason(lockout_seq % 2 == 1 ? cabin::LOCKOUT_TURBULENCE : cabin::LOCKOUT_NONE);
  sample.hub_time_ms(proto::wall_clock_ms());
}

struct RoundStats {
  std::vector<double> latencies_ms;
  std::vector<double> cpu_ms;  // per measured round: the writer's and every reader's threads
  int timeouts = 0;
};

// The warm-up and measured rounds. A round that times out because a reader died ends the run.
RoundStats run_rounds(const Options& o, proto::Publisher<cabin::CabinState>& state,
                      AckTracker& acks, Readers& readers) {
  RoundStats stats;
  std::vector<pid_t> everyone = readers.pids();
  everyone.push_back(::getpid());
  cabin::CabinState sample = proto::make_cabin_state(0);
  sample.phase(cabin::PHASE_CRUISE);
  for (int round = 0; round < o.warmup + o.rounds && !g_stop; ++round) {
    const auto lockout_seq = static_cast<std::uint32_t>(round + 1);
    acks.start_round(lockout_seq);
    set_round(sample, lockout_seq);
    std::int64_t reading_ns = 0;
    const std::int64_t cpu_before_ns = read_cpu_ns(everyone, reading_ns);
    const auto t0 = Clock::now();
    if (!state.write(sample)) {
      ++stats.timeouts;
      continue;
    }
    std::unique_lock<std::mutex> lock = acks.lock();
    const bool done = acks.wait_all(lock, milliseconds(o.round_timeout_ms));
    if (round >= o.warmup) {
      if (done) {
        stats.latencies_ms.push_back(
            std::chrono::duration<double, std::milli>(acks.all_acked_at() - t0).count());
        const std::int64_t cpu_after_ns = read_cpu_ns(everyone, reading_ns);
        stats.cpu_ms.push_back(static_cast<double>(cpu_after_ns - cpu_before_ns - reading_ns) /
                               1e6);
      } else {
        ++stats.timeouts;
      }
    }
    lock.unlock();
    if (!done) {  // a reader that died is the usual reason: say which and how, and stop there
      const std::vector<std::string> ended = readers.ended();
      for (const std::string& end : ended) std::cerr << "dds-fanout-bench: " << end << "\n";
      if (!ended.empty()) break;
    }
    std::this_thread::sleep_for(milliseconds(o.gap_ms));
  }
  return stats;
}

nlohmann::json latency_summary(std::vector<double> sorted) {
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (double v : sorted) sum += v;
  return {{"min", sorted.empty() ? 0.0 : sorted.front()},
          {"p50", percentile(sorted, 0.50)},
          {"p90", percentile(sorted, 0.90)},
          {"p99", percentile(sorted, 0.99)},
          {"max", sorted.empty() ? 0.0 : sorted.back()},
          {"mean", sorted.empty() ? 0.0 : sum / static_cast<double>(sorted.size())}};
}

nlohmann::json report(const Options& o, const proto::Participant& participant,
                      std::int64_t discovery_ms, const RoundStats& stats) {
  return {
      {"benchmark", "dds_fanout"},
      {"readers", o.readers},
      {"rounds", o.rounds},
      {"completed", stats.latencies_ms.size()},
      {"timeouts", stats.timeouts},
      {"profile", std::string(participant_profile(
                      o.network == "cabin" ? proto::Network::kCabin : proto::Network::kLoopback))},
      {"qos_from_xml", participant.qos_from_xml()},
      {"domain", o.domain},
      {"reply_from", o.reply_from},
      {"discovery_ms", discovery_ms},
      {"cpu_per_round_ms", cpu_summary(stats.cpu_ms)},
      {"latency_ms", latency_summary(stats.latencies_ms)},
  };
}

int run_writer(const Options& o, const std::string& self) {
  const auto started = Clock::now();
  proto::Participant participant(participant_options(o, "fanout-writer", proto::Role::kHub));
  proto::Publisher<cabin::CabinState> state(participant);
  AckTracker acks(static_cast<std::size_t>(o.readers));
  proto::Subscriber<cabin::SeatStatus> statuses(
      participant,
      [&](const cabin::SeatStatus& s, const proto::SampleMeta&) { acks.on_status(s); });
  Readers readers(o, self);
  if (!wait_for_discovery(o, state, statuses, readers)) return 3;
  const std::int64_t discovery_ms =
      std::chrono::duration_cast<milliseconds>(Clock::now() - started).count();
  const RoundStats stats = run_rounds(o, state, acks, readers);
  readers.stop();
  std::cout << report(o, participant, discovery_ms, stats).dump() << "\n";
  return stats.timeouts == 0 ? 0 : 4;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dds-fanout-bench: one writer to N reader processes, until all acknowledged"};
  common::add_version_flag(app, "dds-fanout-bench");
  Options o;
  app.add_option("--readers", o.readers, "reader processes")->check(CLI::Range(1, 200));
  app.add_option("--rounds", o.rounds, "measured rounds")->check(CLI::Range(1, 100'000));
  app.add_option("--warmup", o.warmup, "rounds before measuring")->check(CLI::Range(0, 1000));
  app.add_option("--domain", o.domain, "DDS domain id (default: pid % 200 + 1)")
      ->check(CLI::Range(0, 232));
  app.add_option("--profiles", o.profiles, "Fast DDS XML profiles file");
  app.add_option("--network", o.network, "participant profile")
      ->check(CLI::IsMember({"loopback", "cabin"}));
  app.add_option("--discovery-timeout-ms", o.discovery_timeout_ms)->check(CLI::Range(100, 600'000));
  app.add_option("--round-timeout-ms", o.round_timeout_ms)->check(CLI::Range(1, 60'000));
  app.add_option("--gap-ms", o.gap_ms, "pause between rounds")->check(CLI::Range(0, 10'000));
  app.add_option("--reply-from", o.reply_from,
                 "readers answer from the DDS callback, or from a second thread it hands to")
      ->check(CLI::IsMember({"callback", "thread"}));
  app.add_option("--role", o.role)->check(CLI::IsMember({"writer", "reader"}))->group("");
  app.add_option("--seat", o.seat)->group("");
  CLI11_PARSE(app, argc, argv);
  if (o.domain < 0) o.domain = static_cast<int>(::getpid() % 200) + 1;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  try {
    if (o.role == "reader") return run_reader(o);
    return run_writer(o, "/proc/self/exe");
  } catch (const std::exception& e) {
    std::cerr << "dds-fanout-bench: " << e.what() << "\n";
    return 1;
  }
}
