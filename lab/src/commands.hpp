// Each seat-lab subcommand adds itself to the CLI11 app and returns the function that runs it
// once parsed. Errors: a subcommand throws; main prints "seat-lab: <what>" and exits 1.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace lab {

using Run = std::function<int()>;

// Sensing (analyze_command.cpp, render_command.cpp).
std::pair<CLI::App*, Run> add_analyze_command(CLI::App& app);
std::pair<CLI::App*, Run> add_render_command(CLI::App& app);

// Maintenance and accuracy (rig_command.cpp, calibrate_command.cpp, accuracy_bench_command.cpp).
std::pair<CLI::App*, Run> add_rig_command(CLI::App& app);
std::pair<CLI::App*, Run> add_calibrate_command(CLI::App& app);
std::pair<CLI::App*, Run> add_accuracy_bench_command(CLI::App& app);

// Simulator (fit_ogden_command.cpp, simulate_command.cpp).
std::pair<CLI::App*, Run> add_fit_ogden_command(CLI::App& app);
std::pair<CLI::App*, Run> add_simulate_command(CLI::App& app);

// Control (alas_bench_command.cpp, closed_loop.cpp).
std::pair<CLI::App*, Run> add_alas_bench_command(CLI::App& app);

}  // namespace lab
