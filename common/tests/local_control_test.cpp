// The shared parts of the local control sockets without a socket: the permission levels, the
// deadline of a request, the socket directory's checks.
#include "common/local_control.hpp"

#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "common/config_table.hpp"

namespace {

using common::PeerCredentials;
using common::Permission;
using common::PermissionPolicy;

constexpr uid_t kService = 990;
constexpr uid_t kNobody = 65534;

gid_t gid_of(const char* name) {
  const group* g = ::getgrnam(name);
  return g == nullptr ? 0 : g->gr_gid;
}

TEST(PermissionPolicy, RootAndTheServicesOwnUserMayDoEverything) {
  const PermissionPolicy policy(kService);
  EXPECT_EQ(policy.level(PeerCredentials{1, 0, 0, {}}), Permission::kMaintenance);
  EXPECT_EQ(policy.level(PeerCredentials{1, kService, 5, {}}), Permission::kMaintenance);
}

TEST(PermissionPolicy, WithoutGroupsAnyoneElseMayOnlyRead) {
  const PermissionPolicy policy(kService);
  const PeerCredentials nobody{1, kNobody, kNobody, {kNobody}};
  EXPECT_EQ(policy.level(nobody), Permission::kRead);
  const auto why = policy.refusal(nobody, Permission::kCrew, "lockout");
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("lockout needs the crew level"), std::string::npos) << *why;
  EXPECT_NE(why->find("uid 65534"), std::string::npos) << *why;
}

TEST(PermissionPolicy, AGroupGrantsItsLevelAndTheLevelsBelow) {
  ASSERT_NE(gid_of("nogroup"), 0u) << "the test needs the group nogroup";
  const PermissionPolicy crew =
      PermissionPolicy::resolve({{}, {"nogroup"}, {}}, "control.", kService);
  const PeerCredentials member{1, kNobody, 4242, {gid_of("nogroup")}};
  EXPECT_EQ(crew.level(member), Permission::kCrew);
  EXPECT_EQ(crew.refusal(member, Permission::kRead, "status"), std::nullopt);
  EXPECT_TRUE(crew.refusal(member, Permission::kMaintenance, "maintain").has_value());
  const PermissionPolicy maintenance =
      PermissionPolicy::resolve({{}, {}, {"nogroup"}}, "control.", kService);
  EXPECT_EQ(maintenance.level(member), Permission::kMaintenance);
}

TEST(PermissionPolicy, AConfiguredReadGroupShutsOutEveryoneElse) {
  const PermissionPolicy policy =
      PermissionPolicy::resolve({{"nogroup"}, {}, {}}, "control.", kService);
  EXPECT_EQ(policy.level(PeerCredentials{1, 1234, 1234, {1234}}), Permission::kNone);
  EXPECT_EQ(policy.level(PeerCredentials{1, kNobody, gid_of("nogroup"), {}}), Permission::kRead);
  EXPECT_TRUE(policy.refusal(std::nullopt, Permission::kRead, "status").has_value());
}

TEST(PermissionPolicy, AnUnknownGroupNameIsAConfigurationErrorNamingTheKey) {
  try {
    (void)PermissionPolicy::resolve({{}, {"root", "no-such-group-xyz"}, {}}, "control.", kService);
    FAIL() << "no error";
  } catch (const common::ParameterError& e) {
    EXPECT_EQ(e.path(), "control.crew_groups[1]");
    EXPECT_NE(e.problem().find("no-such-group-xyz"), std::string::npos) << e.problem();
  }
}

TEST(Deadline, APassedDeadlineIsPassedAndAbsentIsNone) {
  const nlohmann::json late = {{"cmd", "x"}, {"deadline_ms", 1000}, {"id", 7}};
  EXPECT_EQ(common::deadline_state(late, 2000), common::DeadlineState::kPassed);
  EXPECT_EQ(common::deadline_state(late, 1000), common::DeadlineState::kPending);
  EXPECT_EQ(common::deadline_state({{"cmd", "x"}}, 2000), common::DeadlineState::kNone);
  EXPECT_EQ(common::deadline_state({{"deadline_ms", "soon"}}, 2000),
            common::DeadlineState::kInvalid);
  const auto line = nlohmann::json::parse(common::deadline_exceeded_line(late, 2000));
  EXPECT_EQ(line["error"], "deadline_exceeded");
  EXPECT_EQ(line["id"], 7);
  nlohmann::json request = {{"cmd", "x"}};
  common::set_deadline(request, 5000);
  EXPECT_EQ(common::deadline_state(request, common::wall_clock_ms()),
            common::DeadlineState::kPending);
}

TEST(Deadline, DeadlinesAtTheEndsOfTheirRangeNeitherWrapNorOverflow) {
  // Beyond int64_t, read as int64_t, it wrapped to -1: passed long ago.
  const nlohmann::json never = nlohmann::json::parse(R"({"deadline_ms":18446744073709551615})");
  EXPECT_EQ(common::deadline_state(never, 2000), common::DeadlineState::kPending);
  // How late it is, now - deadline, overflowed int64_t.
  const nlohmann::json ancient =
      nlohmann::json::parse(R"({"deadline_ms":-9223372036854775808,"id":1})");
  ASSERT_EQ(common::deadline_state(ancient, 1700000000000), common::DeadlineState::kPassed);
  const auto line = nlohmann::json::parse(common::deadline_exceeded_line(ancient, 1700000000000));
  EXPECT_EQ(line["message"],
            "the request's deadline passed 9223373736854775808 ms before it could run; not "
            "executed");
}

class SocketDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("common-sockdir-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(SocketDirectory, AMissingDirectoryIsMadeMode0750) {
  EXPECT_EQ(common::ensure_private_directory(dir_.string()), std::nullopt);
  struct stat st {};
  ASSERT_EQ(::stat(dir_.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0750u);
  EXPECT_EQ(common::ensure_private_directory(dir_.string()), std::nullopt);  // again: fine
}

TEST_F(SocketDirectory, ADirectoryOthersMayEnterIsRefused) {
  std::filesystem::create_directory(dir_);
  ::chmod(dir_.c_str(), 0755);
  const auto error = common::ensure_private_directory(dir_.string());
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("mode 0755"), std::string::npos) << *error;
}

TEST_F(SocketDirectory, ADirectoryOfAnotherUserIsRefused) {
  std::filesystem::create_directory(dir_);
  ::chmod(dir_.c_str(), 0750);
  if (::geteuid() != 0) GTEST_SKIP() << "chown needs root";
  ASSERT_EQ(::chown(dir_.c_str(), kNobody, kNobody), 0);
  const auto error = common::ensure_private_directory(dir_.string());
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("owned by uid 65534"), std::string::npos) << *error;
}

}  // namespace
