#include "proto/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string_view>
#include <system_error>

namespace proto {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kPrefix = "fastrtps_";
constexpr std::string_view kLockSuffixes[] = {"_el", "_sl"};

bool is_lock_file(std::string_view name) {
  for (std::string_view suffix : kLockSuffixes) {
    if (name.size() > suffix.size() && name.substr(name.size() - suffix.size()) == suffix) {
      return true;
    }
  }
  return false;
}

// True when the lock file exists, is ours, and nobody holds a lock on it.
bool lock_is_free(const fs::path& lock) {
  const int fd = ::open(lock.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  bool free_lock = false;
  if (::fstat(fd, &st) == 0 && st.st_uid == ::getuid()) {
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      free_lock = true;
      ::flock(fd, LOCK_UN);
    }
  }
  ::close(fd);
  return free_lock;
}

}  // namespace

ShmCleanup remove_stale_fastdds_shm(const std::string& dir) {
  ShmCleanup result;
  std::error_code ec;
  std::vector<std::string> segments;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kPrefix, 0) == 0 && !is_lock_file(name)) segments.push_back(name);
  }
  for (const std::string& name : segments) {
    std::vector<fs::path> locks;
    for (std::string_view suffix : kLockSuffixes) {
      const fs::path lock = fs::path(dir) / (name + std::string(suffix));
      if (fs::exists(lock, ec)) locks.push_back(lock);
    }
    if (locks.empty()) continue;  // not a layout we know: leave it
    bool stale = true;
    for (const fs::path& lock : locks) stale = stale && lock_is_free(lock);
    if (!stale) {
      ++result.kept;
      continue;
    }
    fs::remove(fs::path(dir) / name, ec);
    for (const fs::path& lock : locks) fs::remove(lock, ec);
    fs::remove(fs::path(dir) / ("sem." + name + "_mutex"), ec);
    result.removed.push_back(name);
  }
  return result;
}

}  // namespace proto
