// The login rate limiter as a timeline, time passed in.
#include "cabin_panel/rate_limiter.hpp"

#include <gtest/gtest.h>

namespace cabin_panel {
namespace {

RateLimit limit() {
  return {.max_failures = 3, .window_ms = 10'000, .block_ms = 30'000, .max_keys = 2};
}

TEST(RateLimiter, ThreeFailuresInTheWindowBlockTheKeyForTheBlockTime) {
  LoginRateLimiter l(limit());
  l.record_failure("ip:a", 0);
  l.record_failure("ip:a", 1000);
  EXPECT_FALSE(l.blocked_for_ms("ip:a", 1500));  // two: may try again
  l.record_failure("ip:a", 2000);                // three: blocked until 32,000
  EXPECT_EQ(l.blocked_for_ms("ip:a", 2000), 30'000);
  EXPECT_EQ(l.blocked_for_ms("ip:a", 31'999), 1);
  EXPECT_FALSE(l.blocked_for_ms("ip:a", 32'000));
  EXPECT_FALSE(l.blocked_for_ms("ip:b", 2000));  // other keys are not affected
}

TEST(RateLimiter, FailuresOlderThanTheWindowDoNotCount) {
  LoginRateLimiter l(limit());
  l.record_failure("user:fa2", 0);
  l.record_failure("user:fa2", 5000);
  l.record_failure("user:fa2", 10'000);  // the one at 0 has left the window: two count
  EXPECT_FALSE(l.blocked_for_ms("user:fa2", 10'000));
  l.record_failure("user:fa2", 12'000);
  EXPECT_TRUE(l.blocked_for_ms("user:fa2", 12'000));
}

TEST(RateLimiter, ASuccessForgetsTheFailures) {
  LoginRateLimiter l(limit());
  l.record_failure("ip:a", 0);
  l.record_failure("ip:a", 1);
  l.record_success("ip:a");
  l.record_failure("ip:a", 2);
  EXPECT_FALSE(l.blocked_for_ms("ip:a", 3));
}

TEST(RateLimiter, TheKeysAreBoundedTheLeastRecentGoesFirst) {
  LoginRateLimiter l(limit());
  l.record_failure("ip:a", 0);
  l.record_failure("ip:b", 1);
  l.record_failure("ip:c", 2);  // a is forgotten
  EXPECT_EQ(l.keys(), 2u);
}

}  // namespace
}  // namespace cabin_panel
