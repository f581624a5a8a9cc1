// Which build a binary is: the project's version (CMake's project VERSION) and the git commit it
// was built from, for every executable's --version. A technician reads it on a seat computer to
// match a binary with a package and a commit (docs/deployment.md).
//
//   CLI::App app{"seat-agent: ..."};
//   common::add_version_flag(app, "seat-agent");  // seat-agent --version
#pragma once

#include <string>
#include <string_view>

namespace CLI {
class App;
}

namespace common {

std::string_view project_version();  // "0.1.0"
// The commit's 12-digit hash, "-dirty" appended when the tree had uncommitted edits; "unknown"
// when built outside git.
std::string_view build_commit();

// "seat-agent 0.1.0 (commit 1a2b3c4d5e6f)".
std::string version_text(std::string_view program);

// --version: prints version_text(program) on stdout and exits 0, before any required option or
// subcommand is checked.
void add_version_flag(CLI::App& app, std::string_view program);

}  // namespace common
