#include "common/files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

class Files : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("common-files-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(Files, AWrittenFileReadsBackByteForByte) {
  const std::string text("line one\nline two\0with a NUL\n", 29);
  EXPECT_EQ(common::write_file_atomically(path("a.txt"), text), std::nullopt);
  EXPECT_EQ(common::read_file(path("a.txt")), text);
  EXPECT_FALSE(fs::exists(path("a.txt.tmp")));
}

TEST_F(Files, ASyncedWriteReplacesTheOldContentWhole) {
  ASSERT_EQ(common::write_file_atomically(path("b.json"), "old"), std::nullopt);
  EXPECT_EQ(common::write_file_atomically(path("b.json"), "new", common::Sync::kYes), std::nullopt);
  EXPECT_EQ(common::read_file(path("b.json")), "new");
}

TEST_F(Files, AMissingFileReadsAsNothing) {
  EXPECT_EQ(common::read_file(path("absent")), std::nullopt);
}

TEST_F(Files, AWriteThatCannotHappenSaysWhichFileAndWhyAndKeepsTheOld) {
  ASSERT_EQ(common::write_file_atomically(path("c.txt"), "kept"), std::nullopt);
  const std::string missing_dir = path("no-such-dir/c.txt");
  const auto error = common::write_file_atomically(missing_dir, "x");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find(missing_dir + ".tmp: cannot open: No such file or directory"),
            std::string::npos)
      << *error;
  EXPECT_EQ(common::read_file(path("c.txt")), "kept");
}

TEST_F(Files, AFailedRenameLeavesNoTemporaryFileBehind) {
  fs::create_directories(path("d-is-a-directory/inner"));
  const auto error = common::write_file_atomically(path("d-is-a-directory"), "x");
  ASSERT_TRUE(error.has_value());
  EXPECT_NE(error->find("cannot replace"), std::string::npos) << *error;
  EXPECT_FALSE(fs::exists(path("d-is-a-directory.tmp")));
}

TEST_F(Files, AConfinedFileIsANewFileDirectlyInItsDirectory) {
  common::ConfinedFile f = common::create_file_in(dir_.string(), "run.jsonl");
  ASSERT_GE(f.fd, 0) << f.error;
  ::close(f.fd);
  EXPECT_EQ(f.path, path("run.jsonl"));
  f = common::create_file_in(dir_.string(), path("second.jsonl"));  // absolute, inside
  ASSERT_GE(f.fd, 0) << f.error;
  ::close(f.fd);
}

TEST_F(Files, AConfinedFileRefusesEveryWayOut) {
  const fs::path outside = dir_ / "outside";
  const fs::path inside = dir_ / "recordings";
  fs::create_directories(outside);
  fs::create_directories(inside);
  fs::create_symlink(outside / "victim", inside / "link");
  fs::create_directory_symlink(outside, inside / "sub");
  { std::ofstream(inside / "existing") << "keep"; }
  for (const std::string& asked :
       {(outside / "abs").string(), std::string("../up"), std::string("sub/x"),
        (inside / ".." / "up2").string(), (inside / "sub" / "x").string(), std::string("link"),
        std::string(".."), std::string("."), std::string(""), std::string("existing")}) {
    const common::ConfinedFile f = common::create_file_in(inside.string(), asked);
    EXPECT_LT(f.fd, 0) << asked;
    EXPECT_FALSE(f.error.empty()) << asked;
    if (f.fd >= 0) ::close(f.fd);
  }
  EXPECT_TRUE(fs::is_empty(outside));
  EXPECT_FALSE(fs::exists(dir_ / "up"));
  EXPECT_EQ(common::read_file((inside / "existing").string()), "keep");
  EXPECT_NE(common::create_file_in(inside.string(), "link").error.find("symlink"),
            std::string::npos);
}

}  // namespace
