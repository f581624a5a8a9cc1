#include "common/version.hpp"

#include <CLI/CLI.hpp>

namespace common {

std::string version_text(std::string_view program) {
  std::string text(program);
  text += ' ';
  text += project_version();
  text += " (commit ";
  text += build_commit();
  text += ')';
  return text;
}

void add_version_flag(CLI::App& app, std::string_view program) {
  app.set_version_flag("--version", version_text(program), "print the version and commit, exit");
}

}  // namespace common
