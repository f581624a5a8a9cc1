#include "common/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace common {
namespace {

std::string failure(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

// fsync of a path opened read-only: for a file its data, for a directory the names in it.
bool sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

std::optional<std::string> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return std::move(text).str();
}

std::optional<std::string> write_file_atomically(const std::string& path, std::string_view text,
                                                 Sync sync) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return failure(tmp, "cannot open");
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      const std::string error = failure(tmp, "cannot write");
      std::remove(tmp.c_str());
      return error;
    }
  }
  if (sync == Sync::kYes && !sync_path(tmp)) {
    const std::string error = failure(tmp, "cannot sync");
    std::remove(tmp.c_str());
    return error;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string error = failure(path, "cannot replace");
    std::remove(tmp.c_str());
    return error;
  }
  if (sync == Sync::kYes) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!sync_path(parent.empty() ? std::string(".") : parent.string())) {
      return failure(path, "cannot sync its directory");
    }
  }
  return std::nullopt;
}

}  // namespace common
