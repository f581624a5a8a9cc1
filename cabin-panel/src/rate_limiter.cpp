#include "cabin_panel/rate_limiter.hpp"

#include <algorithm>

namespace cabin_panel {

std::optional<std::int64_t> LoginRateLimiter::blocked_for_ms(std::string_view key,
                                                             std::int64_t now_ms) const {
  const auto it = keys_.find(key);
  if (it == keys_.end() || it->second.blocked_until_ms <= now_ms) return std::nullopt;
  return it->second.blocked_until_ms - now_ms;
}

void LoginRateLimiter::record_failure(const std::string& key, std::int64_t now_ms) {
  if (!keys_.contains(key) && keys_.size() >= limit_.max_keys) {
    const auto oldest = std::min_element(keys_.begin(), keys_.end(), [](auto& a, auto& b) {
      return a.second.last_ms < b.second.last_ms;
    });
    keys_.erase(oldest);
  }
  Entry& e = keys_[key];
  e.last_ms = now_ms;
  while (!e.failures_ms.empty() && now_ms - e.failures_ms.front() >= limit_.window_ms) {
    e.failures_ms.pop_front();
  }
  e.failures_ms.push_back(now_ms);
  if (static_cast<int>(e.failures_ms.size()) >= limit_.max_failures) {
    e.blocked_until_ms = now_ms + limit_.block_ms;
    e.failures_ms.clear();
  }
}

void LoginRateLimiter::record_success(std::string_view key) {
  if (const auto it = keys_.find(key); it != keys_.end()) keys_.erase(it);
}

}  // namespace cabin_panel
