// Failed logins, counted per key (the client's address and the user name, each its own key):
// `max_failures` within `window_ms` block the key for `block_ms`, so guessing a password
// from one place, or one account's password from many, is slowed to a few tries a minute. Fed by
// a clock, no I/O; the number of keys is bounded (the oldest forgotten first).
//
//   cabin_panel::LoginRateLimiter limiter({});
//   if (auto wait = limiter.blocked_for_ms("ip:10.0.0.7", now_ms)) -> 429, Retry-After
//   limiter.record_failure("ip:10.0.0.7", now_ms);
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace cabin_panel {

struct RateLimit {
  int max_failures = 5;
  std::int64_t window_ms = 60'000;
  std::int64_t block_ms = 60'000;
  std::size_t max_keys = 4096;
};

class LoginRateLimiter {
 public:
  explicit LoginRateLimiter(RateLimit limit) : limit_(limit) {}

  // How long the key is still blocked; nullopt when it may try.
  std::optional<std::int64_t> blocked_for_ms(std::string_view key, std::int64_t now_ms) const;
  void record_failure(const std::string& key, std::int64_t now_ms);
  void record_success(std::string_view key);  // forgets the key's failures
  std::size_t keys() const { return keys_.size(); }

 private:
  struct Entry {
    std::deque<std::int64_t> failures_ms;
    std::int64_t blocked_until_ms = 0;
    std::int64_t last_ms = 0;
  };
  RateLimit limit_;
  std::map<std::string, Entry, std::less<>> keys_;
};

}  // namespace cabin_panel
