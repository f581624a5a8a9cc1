// The seat's own checks of what the hub sends: a lockout_seq replayed below one already applied
// from the same hub run is ignored (and does not count as hearing the hub), and a command
// without an expiry is refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "dds_commands.hpp"
#include "dds_lockout.hpp"
#include "proto/samples.hpp"

namespace {

using namespace seat_agent;
using ::testing::HasSubstr;

// Takes every request, answers ok, keeps what it was asked.
class RecordingAgent : public AgentPort {
 public:
  AgentReply handle(const AgentRequest& request, std::string_view /*origin*/) override {
    requests.push_back(request);
    AgentReply reply;
    reply.result.ok = true;
    return reply;
  }
  AgentStatus current_status() const override { return {}; }
  RecordingInfo recording() const override { return {}; }
  std::vector<AgentRequest> requests;
};

cabin::CabinState lockout(bool active, std::uint32_t seq) {
  cabin::CabinState s = proto::make_cabin_state(proto::wall_clock_ms());
  s.lockout_active(active);
  s.lockout_reason(active ? cabin::LOCKOUT_TAXI : cabin::LOCKOUT_NONE);
  s.lockout_seq(seq);
  return s;
}

dds_link::Arrival from(std::uint8_t writer) {
  dds_link::Arrival a;
  a.writer[0] = writer;
  return a;
}

struct LockoutChecks : ::testing::Test {
  std::vector<std::string> logged;
  int acks = 0;
  dds_link::HubLockout hub_lockout{
      3000, [this] { ++acks; },
      [this](EventLevel, std::string, std::string text) { logged.push_back(std::move(text)); }};
  RecordingAgent agent;
};

TEST_F(LockoutChecks, ALowerSeqFromTheSameHubRunIsIgnored) {
  hub_lockout.on_state(agent, lockout(true, 7), from(1));
  hub_lockout.on_state(agent, lockout(false, 6), from(1));
  ASSERT_EQ(agent.requests.size(), 1U);
  EXPECT_TRUE(agent.requests[0].active);
  EXPECT_EQ(acks, 1);
  ASSERT_FALSE(logged.empty());
  EXPECT_THAT(logged.back(), HasSubstr("lockout seq 6 is below 7"));
}

TEST_F(LockoutChecks, AHigherSeqAndANewHubRunAreApplied) {
  hub_lockout.on_state(agent, lockout(true, 7), from(1));
  hub_lockout.on_state(agent, lockout(false, 8), from(1));
  // A restarted hub is a new writer; its restored seq may be anything.
  hub_lockout.on_state(agent, lockout(true, 2), from(2));
  ASSERT_EQ(agent.requests.size(), 3U);
  EXPECT_FALSE(agent.requests[1].active);
  EXPECT_TRUE(agent.requests[2].active);
}

TEST_F(LockoutChecks, TheHubsDepressurizationReachesTheAgentEvenWithTheSameLockout) {
  cabin::CabinState s = lockout(true, 7);
  hub_lockout.on_state(agent, s, from(1));
  s.depressurized(true);
  hub_lockout.on_state(agent, s, from(1));
  ASSERT_EQ(agent.requests.size(), 2U);
  EXPECT_EQ(agent.requests[0].hub_depressurized, false);
  EXPECT_EQ(agent.requests[1].hub_depressurized, true);
}

TEST(CommandChecks, ACommandWithoutExpiryIsRefused) {
  dds_link::Passenger passenger;
  std::vector<cabin::CommandResult> results;
  dds_link::CommandDispatch commands(
      {"12C", 10, 5.5}, passenger, [&](const cabin::CommandResult& r) { results.push_back(r); },
      [](EventLevel, std::string, std::string) {});
  RecordingAgent agent;
  cabin::SeatCommand c;
  c.seat_id("12C");
  c.command_id("hub-1-1");
  c.kind(cabin::CMD_RESET_FAULT);
  c.issued_ms(proto::wall_clock_ms());
  c.valid_until_ms(0);
  commands.on_command(agent, c);
  ASSERT_EQ(results.size(), 1U);
  EXPECT_FALSE(results[0].ok());
  EXPECT_THAT(results[0].message().to_string(), HasSubstr("no expiry"));
  EXPECT_TRUE(agent.requests.empty());
}

}  // namespace
