// Stale Fast DDS shared-memory files go; files a live process holds stay.
#include "proto/shm_cleanup.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

void touch(const fs::path& p) { std::ofstream(p) << "x"; }

TEST(ShmCleanup, RemovesSegmentsNobodyHoldsAndKeepsHeldOnes) {
  const fs::path dir = fs::temp_directory_path() / ("shm-cleanup-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  touch(dir / "fastrtps_1a2b3c4d5e6f7a8b");  // a killed process's segment
  touch(dir / "fastrtps_1a2b3c4d5e6f7a8b_el");
  touch(dir / "sem.fastrtps_1a2b3c4d5e6f7a8b_mutex");
  touch(dir / "fastrtps_port7411");  // a live process's port, its lock held below
  touch(dir / "fastrtps_port7411_el");
  touch(dir / "fastrtps_unknown");  // no lock file: not ours to judge
  touch(dir / "other_file");

  const int held = ::open((dir / "fastrtps_port7411_el").c_str(), O_RDONLY);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_SH), 0);
  // flock() locks belong to an open file description: the cleanup opens its own and fails.
  const proto::ShmCleanup r = proto::remove_stale_fastdds_shm(dir.string());
  ::close(held);

  EXPECT_EQ(r.removed, std::vector<std::string>{"fastrtps_1a2b3c4d5e6f7a8b"});
  EXPECT_EQ(r.kept, 1u);
  EXPECT_FALSE(fs::exists(dir / "fastrtps_1a2b3c4d5e6f7a8b"));
  EXPECT_FALSE(fs::exists(dir / "fastrtps_1a2b3c4d5e6f7a8b_el"));
  EXPECT_FALSE(fs::exists(dir / "sem.fastrtps_1a2b3c4d5e6f7a8b_mutex"));
  EXPECT_TRUE(fs::exists(dir / "fastrtps_port7411"));
  EXPECT_TRUE(fs::exists(dir / "fastrtps_unknown"));
  EXPECT_TRUE(fs::exists(dir / "other_file"));
  fs::remove_all(dir);
}

TEST(ShmCleanup, MissingDirectoryIsNothingToDo) {
  const proto::ShmCleanup r = proto::remove_stale_fastdds_shm("/nonexistent/shm");
  EXPECT_TRUE(r.removed.empty());
  EXPECT_EQ(r.kept, 0u);
}

}  // namespace
