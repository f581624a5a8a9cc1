#include "common/files.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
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

}  // namespace
