// When the service tells systemd what: the watchdog period from the environment's text, and the
// policy's READY, keep-alive and STOPPING decisions on a clock the test moves.
#include "common/service_notify.hpp"

#include <gtest/gtest.h>

namespace {

using namespace std::chrono_literals;
using common::NotifyPolicy;
using common::watchdog_period;

TEST(WatchdogPeriod, ReadFromUsecForThisProcessOnly) {
  EXPECT_EQ(watchdog_period("2000000", nullptr, 42), 2s);
  EXPECT_EQ(watchdog_period("2000000", "", 42), 2s);
  EXPECT_EQ(watchdog_period("2000000", "42", 42), 2s);
  EXPECT_EQ(watchdog_period("2000000", "43", 42), std::nullopt);  // meant for another process
  EXPECT_EQ(watchdog_period(nullptr, "42", 42), std::nullopt);
  EXPECT_EQ(watchdog_period("0", nullptr, 42), std::nullopt);
  EXPECT_EQ(watchdog_period("2s", nullptr, 42), std::nullopt);
  EXPECT_EQ(watchdog_period("-5", nullptr, 42), std::nullopt);
  EXPECT_EQ(watchdog_period("2000000", "x", 42), std::nullopt);
}

TEST(NotifyPolicy, KeepAlivesAtHalfThePeriodNeverFaster) {
  NotifyPolicy policy(1s);
  ASSERT_EQ(policy.keepalive_interval(), NotifyPolicy::Clock::duration(500ms));
  const NotifyPolicy::Clock::time_point t0{};
  EXPECT_EQ(policy.tick(t0), "WATCHDOG=1");  // the first at once
  EXPECT_EQ(policy.tick(t0 + 40ms), std::nullopt);
  EXPECT_EQ(policy.tick(t0 + 499ms), std::nullopt);
  EXPECT_EQ(policy.tick(t0 + 500ms), "WATCHDOG=1");
  EXPECT_EQ(policy.tick(t0 + 510ms), std::nullopt);
  // A stalled loop: one keep-alive when it turns again, not the ones it missed.
  EXPECT_EQ(policy.tick(t0 + 3s), "WATCHDOG=1");
  EXPECT_EQ(policy.tick(t0 + 3s + 100ms), std::nullopt);
  EXPECT_EQ(policy.tick(t0 + 3s + 500ms), "WATCHDOG=1");
}

TEST(NotifyPolicy, ReadyAndStoppingOnceAndNoKeepAlivesAfterStopping) {
  NotifyPolicy policy(1s);
  const NotifyPolicy::Clock::time_point t0{};
  EXPECT_EQ(policy.ready(), "READY=1");
  EXPECT_EQ(policy.ready(), std::nullopt);
  EXPECT_EQ(policy.tick(t0), "WATCHDOG=1");
  EXPECT_EQ(policy.stopping(), "STOPPING=1");
  EXPECT_EQ(policy.stopping(), std::nullopt);
  EXPECT_EQ(policy.tick(t0 + 10s), std::nullopt);
}

TEST(NotifyPolicy, NoWatchdogNoKeepAlives) {
  NotifyPolicy policy(std::nullopt);
  EXPECT_EQ(policy.keepalive_interval(), std::nullopt);
  EXPECT_EQ(policy.tick(NotifyPolicy::Clock::time_point{}), std::nullopt);
  EXPECT_EQ(policy.ready(), "READY=1");
}

TEST(NotifySocket, WithoutAnAddressNothingIsSent) {
  common::NotifySocket socket("");
  EXPECT_FALSE(socket.enabled());
  EXPECT_EQ(socket.send("READY=1"), std::nullopt);
}

}  // namespace
