// Each seat-lab subcommand adds itself to the CLI11 app and returns the function that runs it
// once parsed. Errors: a subcommand throws; main prints "seat-lab: <what>" and exits 1.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace lab {

using Run = std::function<int()>;

}  // namespace lab
