#include "common/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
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

ConfinedFile create_file_in(const std::string& directory, const std::string& requested) {
  ConfinedFile out;
  const auto refuse = [&](std::string why) {
    out.error = "\"" + requested + "\": " + why;
    return out;
  };
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::weakly_canonical(directory, ec);
  if (ec || directory.empty())
    return refuse("the recordings directory '" + directory + "' is unusable");
  std::string name = requested;
  if (!requested.empty() && requested.front() == '/') {
    const std::filesystem::path asked(requested);
    // The directory part may be spelled through symlinks of its own; the file name may not.
    const std::filesystem::path parent = std::filesystem::weakly_canonical(asked.parent_path(), ec);
    if (ec || parent != dir) {
      return refuse("not in the recordings directory " + dir.string() +
                    " (give a file name, or a path directly inside it)");
    }
    name = asked.filename().string();
  }
  if (name.empty() || name == "." || name == ".." || name.find('/') != std::string::npos) {
    return refuse("not a file name in the recordings directory " + dir.string() +
                  " (no '/', '.' or '..')");
  }
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) {
    return refuse("cannot open the recordings directory " + dir.string() + ": " +
                  std::strerror(errno));
  }
  // O_EXCL: a new file only, so nothing already there (a symlink, a hard link to a file
  // elsewhere, a FIFO) is written through.
  const int fd =
      ::openat(dir_fd, name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0640);
  const int err = errno;
  struct stat st {};
  const bool is_link = fd < 0 && ::fstatat(dir_fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 &&
                       S_ISLNK(st.st_mode);
  ::close(dir_fd);
  if (fd < 0) {
    if (is_link) return refuse("a symlink; refusing to follow it out of the recordings directory");
    if (err == EEXIST) return refuse("exists already; a recording is a new file");
    return refuse(std::string("cannot create: ") + std::strerror(err));
  }
  out.fd = fd;
  out.path = (dir / name).string();
  return out;
}

}  // namespace common
