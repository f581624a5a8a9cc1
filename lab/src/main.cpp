// seat-lab: fit, simulate, analyse, render, calibrate and benchmark, in simulated time.
#include <cstdio>
#include <exception>
#include <vector>

#include "commands.hpp"
#include "common/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"seat-lab: the seat engineer's bench tool"};
  common::add_version_flag(app, "seat-lab");
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, lab::Run>> commands;
  // Subcommand registrations (one line each):
  commands.push_back(lab::add_analyze_command(app));
  commands.push_back(lab::add_render_command(app));
  commands.push_back(lab::add_fit_ogden_command(app));
  commands.push_back(lab::add_simulate_command(app));
  commands.push_back(lab::add_alas_bench_command(app));
  commands.push_back(lab::add_rig_command(app));
  commands.push_back(lab::add_calibrate_command(app));
  commands.push_back(lab::add_accuracy_bench_command(app));
  CLI11_PARSE(app, argc, argv);
  try {
    for (auto& [command, run] : commands) {
      if (command->parsed()) return run();
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "seat-lab: %s\n", error.what());
    return 1;
  }
  return 0;
}
