// Accounts: salted PBKDF2 hashes, the file's format and its errors.
#include "cabin_panel/accounts.hpp"

#include <gtest/gtest.h>

#include <string>

namespace cabin_panel {
namespace {

constexpr int kFastIterations = kMinIterations;  // the format's floor: quick tests
const std::string kSalt(kSaltBytes, 's');

TEST(Accounts, TheRightPasswordVerifiesAndAnyOtherDoesNot) {
  const Account a = make_account("fa2", Role::kCrew, "correct horse", kSalt, kFastIterations);
  EXPECT_TRUE(verify_password(a, "correct horse"));
  EXPECT_FALSE(verify_password(a, "correct hors"));
  EXPECT_FALSE(verify_password(a, "correct horse "));
  EXPECT_FALSE(verify_password(a, ""));
}

TEST(Accounts, TheSamePasswordWithAnotherSaltGivesAnotherHash) {
  const Account a = make_account("a", Role::kViewer, "password1", kSalt, kFastIterations);
  const Account b =
      make_account("b", Role::kViewer, "password1", std::string(kSaltBytes, 't'), kFastIterations);
  EXPECT_NE(a.hash, b.hash);
  EXPECT_EQ(a.hash.size(), kHashBytes);
}

TEST(Accounts, AKnownPbkdf2Sha256VectorVerifies) {
  // PBKDF2-HMAC-SHA256, P = "password", S = "salt", c = 4096, dkLen = 32 (the published vector).
  const unsigned char dk[] = {0xc5, 0xe4, 0x78, 0xd5, 0x92, 0x88, 0xc8, 0x41, 0xaa, 0x53, 0x0d,
                              0xb6, 0x84, 0x5c, 0x4c, 0x8d, 0x96, 0x28, 0x93, 0xa0, 0x01, 0xce,
                              0x4e, 0x11, 0xa4, 0x96, 0x38, 0x73, 0xaa, 0x98, 0x13, 0x4a};
  const Account a{"x", Role::kViewer, 4096, "salt",
                  std::string(reinterpret_cast<const char*>(dk), sizeof dk)};
  EXPECT_TRUE(verify_password(a, "password"));
  EXPECT_FALSE(verify_password(a, "Password"));
  Account weak = a;
  weak.iterations = 1;  // below the floor: never verifies
  EXPECT_FALSE(verify_password(weak, "password"));
}

TEST(Accounts, AFileRoundTripsAndKeepsEachAccountsIterations) {
  Accounts accounts;
  accounts.put(make_account("fa2", Role::kCrew, "password-fa2", kSalt, kFastIterations));
  accounts.put(make_account("tech.1", Role::kMaintenance, "password-tech", kSalt, 2000));
  const Accounts back = Accounts::parse(accounts.serialize(), "users");
  ASSERT_EQ(back.all().size(), 2u);
  const Account* tech = back.find("tech.1");
  ASSERT_NE(tech, nullptr);
  EXPECT_EQ(tech->role, Role::kMaintenance);
  EXPECT_EQ(tech->iterations, 2000);
  EXPECT_TRUE(verify_password(*tech, "password-tech"));
  EXPECT_FALSE(verify_password(*back.find("fa2"), "password-tech"));
  EXPECT_EQ(back.find("nobody"), nullptr);
}

TEST(Accounts, PutReplacesTheSameUsersAccount) {
  Accounts accounts;
  accounts.put(make_account("fa2", Role::kCrew, "first-password", kSalt, kFastIterations));
  accounts.put(make_account("fa2", Role::kViewer, "second-password", kSalt, kFastIterations));
  ASSERT_EQ(accounts.all().size(), 1u);
  EXPECT_EQ(accounts.find("fa2")->role, Role::kViewer);
  EXPECT_TRUE(verify_password(*accounts.find("fa2"), "second-password"));
}

TEST(Accounts, BadLinesAreRefusedNamingTheLine) {
  const std::string salt(32, 'a');
  const std::string hash(64, 'b');
  const auto error_of = [](const std::string& text) {
    try {
      Accounts::parse(text, "users");
    } catch (const AccountsError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("# comment\n\nfa2 pilot pbkdf2-sha256 1000 " + salt + " " + hash),
            "users:3: unknown role 'pilot' (viewer, crew, maintenance)");
  EXPECT_EQ(error_of("fa2 crew md5 1000 " + salt + " " + hash),
            "users:1: unknown scheme 'md5' (pbkdf2-sha256)");
  EXPECT_EQ(error_of("fa2 crew pbkdf2-sha256 10 " + salt + " " + hash),
            "users:1: iterations '10' must be 1000..100000000");
  EXPECT_EQ(error_of("fa2 crew pbkdf2-sha256 1000 zz " + hash),
            "users:1: the salt must be at least 16 bytes in hex");
  EXPECT_EQ(error_of("fa2 crew pbkdf2-sha256 1000 " + salt + " abcd"),
            "users:1: the hash must be 32 bytes in hex");
  EXPECT_EQ(error_of("Fa2 crew pbkdf2-sha256 1000 " + salt + " " + hash),
            "users:1: user name 'Fa2' must be 1..32 of [a-z0-9._-]");
  EXPECT_EQ(error_of("fa2 crew\n"),
            "users:1: expected 'user role pbkdf2-sha256 iterations salt "
            "hash', found 2 fields");
  const std::string line = "fa2 crew pbkdf2-sha256 1000 " + salt + " " + hash + "\n";
  EXPECT_EQ(error_of(line + line), "users:2: user 'fa2' is listed twice");
}

TEST(Accounts, AShortPasswordOrABadNameIsNotMadeIntoAnAccount) {
  EXPECT_THROW(make_account("fa2", Role::kCrew, "short", kSalt, kFastIterations), AccountsError);
  EXPECT_THROW(make_account("FA 2", Role::kCrew, "long enough", kSalt, kFastIterations),
               AccountsError);
  EXPECT_THROW(make_account("fa2", Role::kCrew, "long enough", "salt", kFastIterations),
               AccountsError);
}

TEST(Accounts, RolesAreOrderedAndNamed) {
  EXPECT_LT(Role::kViewer, Role::kCrew);
  EXPECT_LT(Role::kCrew, Role::kMaintenance);
  EXPECT_EQ(parse_role("maintenance"), Role::kMaintenance);
  EXPECT_EQ(parse_role("admin"), std::nullopt);
  EXPECT_EQ(to_string(Role::kCrew), "crew");
}

}  // namespace
}  // namespace cabin_panel
