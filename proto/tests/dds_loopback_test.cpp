// The cabin network on loopback with real processes: this test process plays the hub and
// dds-probe processes play seats and displays. Each test on its own domain id
// (test_domain.hpp); every wait is bounded; every child is stopped by its PID.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "proto/dds.hpp"
#include "proto/samples.hpp"
#include "proto/seat_filter.hpp"
#include "test_support/child_process.hpp"
#include "test_support/test_domain.hpp"

namespace {

using test_support::read_file;

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;
using test_support::ChildProcess;

constexpr milliseconds kDiscoveryLimit{15'000};

// Polls every 5 ms: DDS delivery is what is measured.
template <typename Pred>
bool wait_until(Pred pred, std::chrono::milliseconds limit) {
  return test_support::wait_until(pred, limit, std::chrono::milliseconds(5));
}

// The value of "key": N in the probe's one-line JSON, or -1.
long json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1;
  return std::stol(json.substr(at + key.size() + 4));
}

class DdsLoopback : public ::testing::Test {
 protected:
  void SetUp() override { proto_test::ignore_profiles_from_environment(); }

  proto::ParticipantOptions hub_options(int offset) {
    domain_ = proto_test::test_domain(offset);
    return {.domain_id = domain_,
            .network = proto::Network::kLoopback,
            .name = "test-hub",
            .profiles_file = CABIN_DDS_PROFILES,
            .role = proto::Role::kHub,
            .seat_id = {},
            .security_dir = {},
            .discovery = {}};
  }
  std::vector<std::string> probe(std::vector<std::string> args) const {
    std::vector<std::string> argv = {DDS_PROBE, "--domain", std::to_string(domain_), "--profiles",
                                     CABIN_DDS_PROFILES};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  std::unique_ptr<ChildProcess> listener(const std::string& out, std::uint32_t seq) const {
    return std::make_unique<ChildProcess>(probe(
        {"listen", "--lockout-seq", std::to_string(seq), "--out", out, "--timeout-ms", "20000"}));
  }
  std::unique_ptr<ChildProcess> seat(const std::string& id, const std::string& ready) const {
    return std::make_unique<ChildProcess>(probe({"seat", "--seat", id, "--ready", ready}));
  }

  int domain_ = 0;
};

cabin::CabinState lockout(std::uint32_t seq) {
  cabin::CabinState s = proto::make_cabin_state(proto::wall_clock_ms());
  s.phase(cabin::PHASE_TAKEOFF);
  s.lockout_active(true);
  s.lockout_reason(cabin::LOCKOUT_TAKEOFF);
  s.lockout_seq(seq);
  return s;
}

TEST_F(DdsLoopback, ThreeListenerProcessesReceiveTheCabinState) {
  proto::Participant hub(hub_options(10));
  proto::Publisher<cabin::CabinState> state(hub);
  std::vector<std::string> outs;
  std::vector<std::unique_ptr<ChildProcess>> children;
  for (int i = 0; i < 3; ++i) {
    outs.push_back(test_support::unique_tmp_path("dds-listen") + ".json");
    children.push_back(listener(outs.back(), 5));
  }
  ASSERT_TRUE(wait_until([&] { return state.matched() == 3; }, kDiscoveryLimit))
      << "matched " << state.matched() << " of 3 listeners";
  ASSERT_TRUE(state.write(lockout(5)));
  for (std::size_t i = 0; i < outs.size(); ++i) {
    ASSERT_TRUE(test_support::wait_for_path(outs[i], milliseconds(10'000)))
        << "listener " << i << " output:\n"
        << children[i]->output();
    const std::string json = read_file(outs[i]);
    EXPECT_EQ(json_number(json, "lockout_seq"), 5) << json;
    EXPECT_EQ(json_number(json, "lockout_reason"), static_cast<long>(cabin::LOCKOUT_TAKEOFF));
    EXPECT_EQ(json_number(json, "phase"), static_cast<long>(cabin::PHASE_TAKEOFF));
    std::remove(outs[i].c_str());
  }
  for (auto& child : children) {
    // Each listener exits by itself once its file is written; a SIGTERM during its teardown
    // (slow under the sanitizers) would be a false failure.
    test_support::wait_until([&] { return !child->running(); }, milliseconds(10'000));
    const int status = child->stop();
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << child->output();
  }
}

TEST_F(DdsLoopback, LateJoinerGetsTheCurrentStateAtOnce) {
  proto::Participant hub(hub_options(11));
  proto::Publisher<cabin::CabinState> state(hub);
  ASSERT_TRUE(state.write(lockout(6)));
  ASSERT_TRUE(state.write(lockout(7)));  // KEEP_LAST 1: only the newest is kept for late joiners
  std::this_thread::sleep_for(milliseconds(300));

  const std::string out = test_support::unique_tmp_path("dds-late") + ".json";
  const auto spawned = Clock::now();
  auto late = listener(out, 0);  // accepts the first state it gets
  ASSERT_TRUE(test_support::wait_for_path(out, milliseconds(10'000))) << late->output();
  const auto took_ms = std::chrono::duration_cast<milliseconds>(Clock::now() - spawned).count();
  const std::string json = read_file(out);
  EXPECT_EQ(json_number(json, "lockout_seq"), 7) << json;
  // "At once": as soon as discovery matched it, without the hub publishing again. Discovery on
  // loopback takes tens of milliseconds; the bound leaves room for a loaded two-core machine.
  EXPECT_LT(json_number(json, "received_after_start_ms"), 3000) << json;
  RecordProperty("late_joiner_ms", static_cast<int>(took_ms));
  std::remove(out.c_str());
}

TEST_F(DdsLoopback, SeatProcessesAcknowledgeTheLockoutAndARestartedSeatCatchesUp) {
  proto::Participant hub(hub_options(12));
  proto::Publisher<cabin::CabinState> state(hub);
  std::mutex mutex;
  std::map<std::string, std::uint32_t> acked;  // seat -> acked_lockout_seq
  proto::Subscriber<cabin::SeatStatus> statuses(
      hub, [&](const cabin::SeatStatus& s, const proto::SampleMeta&) {
        std::lock_guard<std::mutex> lock(mutex);
        acked[s.seat_id().to_string()] = s.acked_lockout_seq();
      });
  auto all_acked = [&](std::uint32_t seq, std::size_t n) {
    std::lock_guard<std::mutex> lock(mutex);
    std::size_t count = 0;
    for (const auto& [seat_id, s] : acked) count += s >= seq ? 1 : 0;
    return count >= n;
  };

  const std::vector<std::string> ids = {"1A", "1B", "1C"};
  std::vector<std::unique_ptr<ChildProcess>> seats;
  std::vector<std::string> ready;
  for (const auto& id : ids) {
    ready.push_back(test_support::unique_tmp_path("dds-seat-ready-" + id));
    seats.push_back(seat(id, ready.back()));
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ASSERT_TRUE(test_support::wait_for_path(ready[i], kDiscoveryLimit)) << seats[i]->output();
  }
  ASSERT_TRUE(wait_until([&] { return statuses.matched() == 3; }, kDiscoveryLimit));

  const auto sent = Clock::now();
  ASSERT_TRUE(state.write(lockout(9)));
  ASSERT_TRUE(wait_until([&] { return all_acked(9, 3); }, milliseconds(5000)));
  RecordProperty(
      "three_seat_ack_ms",
      static_cast<int>(std::chrono::duration_cast<milliseconds>(Clock::now() - sent).count()));

  // 1B is killed and comes back: it gets lockout 10, published while it was down, at once.
  seats[1]->stop();
  std::remove(ready[1].c_str());
  ASSERT_TRUE(state.write(lockout(10)));
  ASSERT_TRUE(wait_until([&] { return all_acked(10, 2); }, milliseconds(5000)));
  {
    std::lock_guard<std::mutex> lock(mutex);
    EXPECT_EQ(acked["1B"], 9u);
  }
  seats[1] = seat("1B", ready[1]);
  ASSERT_TRUE(wait_until([&] { return all_acked(10, 3); }, kDiscoveryLimit)) << seats[1]->output();

  for (auto& s : seats) s->stop();
  for (const auto& r : ready) std::remove(r.c_str());
}

// The hub's answer to one seat reaches that seat only, and the hub's writer is what filters
// (proto::OnlySeat): at a decompression 30 fault records once made 900 deliveries of
// acknowledgements, and the seats' work on them delayed their vents.
TEST_F(DdsLoopback, TheHubsAnswerToOneSeatGoesToThatSeatOnlyFilteredByTheWriter) {
  proto::Participant hub(hub_options(13));
  proto::Publisher<cabin::MaintenanceAck> acks(hub);
  const std::vector<std::string> ids = {"1A", "1B"};
  std::vector<std::unique_ptr<ChildProcess>> seats;
  std::vector<std::string> ready, out;
  for (const auto& id : ids) {
    ready.push_back(test_support::unique_tmp_path("dds-acks-ready-" + id));
    out.push_back(test_support::unique_tmp_path("dds-acks-" + id));
    seats.push_back(std::make_unique<ChildProcess>(
        probe({"acks", "--seat", id, "--last", id + "-last", "--ready", ready.back(), "--out",
               out.back(), "--timeout-ms", "20000"})));
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ASSERT_TRUE(test_support::wait_for_path(ready[i], kDiscoveryLimit)) << seats[i]->output();
  }
  ASSERT_TRUE(wait_until([&] { return acks.matched() == 2; }, kDiscoveryLimit));

  const std::uint64_t evaluations_before = proto::seat_filter_evaluations();
  for (const std::string record : {"1B-r1", "1A-r1", "1B-last", "1A-last"}) {
    cabin::MaintenanceAck a;
    a.seat_id(record.substr(0, 2));
    a.record_id(record);
    a.stored(true);
    a.message("stored");
    a.hub_time_ms(proto::wall_clock_ms());
    ASSERT_TRUE(acks.write(a));
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    ASSERT_TRUE(wait_until([&] { return !seats[i]->running(); }, milliseconds(20'000)))
        << seats[i]->output();
  }
  EXPECT_EQ(read_file(out[0]), "{\"records\": [\"1A:1A-r1\", \"1A:1A-last\"]}\n");
  EXPECT_EQ(read_file(out[1]), "{\"records\": [\"1B:1B-r1\", \"1B:1B-last\"]}\n");
  // The seats' filters ran in this process, the writer's: each sample for each seat's reader.
  EXPECT_GE(proto::seat_filter_evaluations() - evaluations_before, 8u);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    std::remove(ready[i].c_str());
    std::remove(out[i].c_str());
  }
}

}  // namespace
