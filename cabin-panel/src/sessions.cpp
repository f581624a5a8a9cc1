#include "cabin_panel/sessions.hpp"

#include <openssl/crypto.h>
#include <openssl/rand.h>

#include <algorithm>
#include <stdexcept>

#include "common/hex.hpp"

namespace cabin_panel {

std::string openssl_random(std::size_t n) {
  std::string out(n, '\0');
  if (RAND_bytes(reinterpret_cast<unsigned char*>(out.data()), static_cast<int>(n)) != 1) {
    throw std::runtime_error("RAND_bytes failed (OpenSSL)");
  }
  return out;
}

SessionStore::SessionStore(SessionLimits limits, RandomSource random)
    : limits_(limits), random_(std::move(random)) {}

const Session& SessionStore::create(std::string user, Role role, std::int64_t now_ms) {
  remove_expired(now_ms);
  while (!sessions_.empty() && sessions_.size() >= limits_.max_sessions) {
    const auto oldest = std::min_element(sessions_.begin(), sessions_.end(), [](auto& a, auto& b) {
      return a.second.last_used_ms < b.second.last_used_ms;
    });
    sessions_.erase(oldest);
  }
  Session s;
  s.token = common::to_hex(random_(kTokenBytes));
  s.csrf = common::to_hex(random_(kTokenBytes));
  if (s.token.size() != 2 * kTokenBytes || s.csrf.size() != 2 * kTokenBytes) {
    throw std::runtime_error("the random source gave too few bytes");
  }
  s.user = std::move(user);
  s.role = role;
  s.created_ms = now_ms;
  s.last_used_ms = now_ms;
  const std::string key = s.token;
  return sessions_.insert_or_assign(key, std::move(s)).first->second;
}

bool SessionStore::expired(const Session& s, std::int64_t now_ms) const {
  return now_ms - s.last_used_ms >= limits_.idle_ms || now_ms - s.created_ms >= limits_.absolute_ms;
}

std::optional<Session> SessionStore::find(std::string_view token, std::int64_t now_ms) {
  const auto it = sessions_.find(token);
  if (it == sessions_.end()) return std::nullopt;
  if (expired(it->second, now_ms)) {
    sessions_.erase(it);
    return std::nullopt;
  }
  it->second.last_used_ms = now_ms;
  return it->second;
}

bool SessionStore::alive(std::string_view token, std::int64_t now_ms) const {
  const auto it = sessions_.find(token);
  return it != sessions_.end() && !expired(it->second, now_ms);
}

void SessionStore::remove(std::string_view token) {
  if (const auto it = sessions_.find(token); it != sessions_.end()) sessions_.erase(it);
}

void SessionStore::remove_expired(std::int64_t now_ms) {
  std::erase_if(sessions_, [&](const auto& entry) { return expired(entry.second, now_ms); });
}

bool csrf_matches(const Session& session, std::string_view presented) {
  if (presented.size() != session.csrf.size() || session.csrf.empty()) return false;
  return CRYPTO_memcmp(presented.data(), session.csrf.data(), presented.size()) == 0;
}

}  // namespace cabin_panel
