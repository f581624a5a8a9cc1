// Sessions and CSRF tokens, fed by a clock and a counting random source.
#include "cabin_panel/sessions.hpp"

#include <gtest/gtest.h>

#include <set>

namespace cabin_panel {
namespace {

// Distinct bytes on every call, so each token differs and the test can predict none of them.
RandomSource counting_source() {
  auto n = std::make_shared<unsigned>(0);
  return [n](std::size_t bytes) {
    std::string out(bytes, '\0');
    for (std::size_t i = 0; i < bytes; ++i) out[i] = static_cast<char>((*n + i * 7) & 0xff);
    ++*n;
    return out;
  };
}

SessionLimits limits() { return {.idle_ms = 1000, .absolute_ms = 5000, .max_sessions = 3}; }

TEST(Sessions, ACreatedSessionIsFoundByItsTokenWithItsUserAndRole) {
  SessionStore store(limits(), counting_source());
  const Session s = store.create("fa2", Role::kCrew, 0);
  EXPECT_EQ(s.token.size(), 2 * kTokenBytes);
  EXPECT_EQ(s.csrf.size(), 2 * kTokenBytes);
  EXPECT_NE(s.token, s.csrf);
  const std::optional<Session> found = store.find(s.token, 10);
  ASSERT_TRUE(found);
  EXPECT_EQ(found->user, "fa2");
  EXPECT_EQ(found->role, Role::kCrew);
  EXPECT_FALSE(store.find("not-a-token", 10));
}

TEST(Sessions, IdleTooLongTheSessionEnds_UseKeepsItAlive) {
  SessionStore store(limits(), counting_source());
  const std::string token = store.create("fa2", Role::kCrew, 0).token;
  EXPECT_TRUE(store.find(token, 900));    // used at 900
  EXPECT_TRUE(store.find(token, 1800));   // 900 ms idle: still alive
  EXPECT_TRUE(store.alive(token, 2700));  // alive() is no use...
  EXPECT_FALSE(store.find(token, 2800));  // ...so 1000 ms idle: gone
  EXPECT_EQ(store.size(), 0u);
}

TEST(Sessions, AnAbsoluteAgeEndsEvenAnActiveSession) {
  SessionStore store(limits(), counting_source());
  const std::string token = store.create("fa2", Role::kCrew, 0).token;
  for (std::int64_t t = 500; t < 5000; t += 500) ASSERT_TRUE(store.find(token, t)) << t;
  EXPECT_FALSE(store.find(token, 5000));
}

TEST(Sessions, BeyondTheLimitTheLeastRecentlyUsedGoes) {
  SessionStore store(limits(), counting_source());
  const std::string a = store.create("a", Role::kViewer, 0).token;
  const std::string b = store.create("b", Role::kViewer, 10).token;
  const std::string c = store.create("c", Role::kViewer, 20).token;
  ASSERT_TRUE(store.find(a, 30));  // a used again: b is now the oldest
  store.create("d", Role::kViewer, 40);
  EXPECT_EQ(store.size(), 3u);
  EXPECT_TRUE(store.find(a, 50));
  EXPECT_FALSE(store.find(b, 50));
  EXPECT_TRUE(store.find(c, 50));
}

TEST(Sessions, RemoveEndsASession) {
  SessionStore store(limits(), counting_source());
  const std::string token = store.create("fa2", Role::kCrew, 0).token;
  store.remove(token);
  EXPECT_FALSE(store.find(token, 1));
}

TEST(Csrf, OnlyTheSessionsOwnTokenMatches) {
  SessionStore store(limits(), counting_source());
  const Session a = store.create("a", Role::kCrew, 0);
  const Session b = store.create("b", Role::kCrew, 0);
  EXPECT_TRUE(csrf_matches(a, a.csrf));
  EXPECT_FALSE(csrf_matches(a, b.csrf));
  EXPECT_FALSE(csrf_matches(a, ""));
  EXPECT_FALSE(csrf_matches(a, a.csrf.substr(1)));
  EXPECT_FALSE(csrf_matches(a, a.token));
}

TEST(Sessions, OpensslTokensDiffer) {
  SessionStore store(limits(), openssl_random);
  std::set<std::string> tokens;
  for (int i = 0; i < 3; ++i) tokens.insert(store.create("u", Role::kViewer, i).token);
  EXPECT_EQ(tokens.size(), 3u);
}

}  // namespace
}  // namespace cabin_panel
