// Whole files in one call. Errors are values: a read that fails gives std::nullopt; a write that
// fails gives the reason, naming the file ("/var/lib/seat/outbox.json.tmp: cannot write: No space
// left on device"), and std::nullopt when it succeeded.
//
//   std::optional<std::string> text = common::read_file("seat.json");
//   if (auto error = common::write_file_atomically("status.json", doc, common::Sync::kYes)) {
//     log(*error);
//   }
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace common {

// The file's bytes, or std::nullopt if it cannot be opened or read.
std::optional<std::string> read_file(const std::string& path);

// kYes: the file's data and the rename are on disk (fsync of the file and of its directory)
// before the call returns, so the new content survives a power loss, not only a crash.
enum class Sync { kNo, kYes };

// Writes `text` to "<path>.tmp" and renames it over `path`: a reader, or a crash at any moment,
// sees the old file or the new one, never a half-written one. The temporary file is removed when
// the write fails.
std::optional<std::string> write_file_atomically(const std::string& path, std::string_view text,
                                                 Sync sync = Sync::kNo);

// A new file (mode 0640) for writing, confined to directory: `requested` is a file name in it, or
// an absolute path whose directory is it. Refused, with the reason: another directory, a
// subdirectory, "." or "..", a name that exists already, a symlink above all (O_EXCL |
// O_NOFOLLOW, opened relative to the directory's own descriptor, so nothing can be swapped in
// between). The file descriptor, or the reason.
struct ConfinedFile {
  int fd = -1;          // owned by the caller
  std::string path{};   // directory + "/" + name
  std::string error{};  // when fd < 0
};
ConfinedFile create_file_in(const std::string& directory, const std::string& requested);

}  // namespace common
