// Logged-in sessions: a random token in a cookie (HttpOnly, Secure, SameSite=Strict) names the
// session; each session has its own CSRF token, which every state-changing request must carry
// in the X-CSRF-Token header. Sessions end after an idle time and at an absolute age; the store
// holds a bounded number (the oldest goes first). Fed by a clock and a random source, no I/O.
//
//   cabin_panel::SessionStore sessions({}, cabin_panel::openssl_random);
//   const cabin_panel::Session& s = sessions.create("fa2", Role::kCrew, now_ms);
//   std::optional<Session> found = sessions.find(cookie_token, now_ms);   // touches it
//   if (!found || !cabin_panel::csrf_matches(*found, header)) -> 403
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "cabin_panel/accounts.hpp"

namespace cabin_panel {

inline constexpr std::size_t kTokenBytes = 32;  // 256 bits, hex in the cookie and header

struct SessionLimits {
  std::int64_t idle_ms = 30 * 60 * 1000;           // no request this long: logged out
  std::int64_t absolute_ms = 12 * 60 * 60 * 1000;  // a duty day at most
  std::size_t max_sessions = 256;
};

struct Session {
  std::string token;  // hex, the cookie's value
  std::string csrf;   // hex, the X-CSRF-Token value
  std::string user;
  Role role = Role::kViewer;
  std::int64_t created_ms = 0;
  std::int64_t last_used_ms = 0;
};

// n random bytes; throws if the source fails.
using RandomSource = std::function<std::string(std::size_t n)>;
std::string openssl_random(std::size_t n);  // RAND_bytes
std::string hex(std::string_view bytes);

class SessionStore {
 public:
  SessionStore(SessionLimits limits, RandomSource random);

  const Session& create(std::string user, Role role, std::int64_t now_ms);
  // The live session with this token, its last use set to now; an expired one is removed.
  std::optional<Session> find(std::string_view token, std::int64_t now_ms);
  // Whether the session lives, without counting as a use (a live stream's check).
  bool alive(std::string_view token, std::int64_t now_ms) const;
  void remove(std::string_view token);
  void remove_expired(std::int64_t now_ms);
  std::size_t size() const { return sessions_.size(); }

 private:
  bool expired(const Session& s, std::int64_t now_ms) const;
  SessionLimits limits_;
  RandomSource random_;
  std::map<std::string, Session, std::less<>> sessions_;
};

// Constant-time comparison of the presented token with the session's.
bool csrf_matches(const Session& session, std::string_view presented);

}  // namespace cabin_panel
