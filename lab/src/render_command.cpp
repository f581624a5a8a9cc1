// seat-lab render FILE --frame N --png OUT: a heat map of one frame (grid, regions, kPa bar).
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lab/heatmap.hpp"
#include "sensing_input.hpp"

namespace lab {
namespace {

struct RenderOptions {
  std::vector<std::string> files;
  SensingInputOptions input;
  std::size_t frame = 0;
  std::string png;
  HeatmapOptions heatmap;
};

int run_render(const RenderOptions& o) {
  std::optional<Image> image;
  std::size_t index = 0;
  const InputSummary input =
      for_each_map(o.files, o.input,
                   [&](const mat::MatSpec& spec, const seat_agent::PressureMap& map,
                       const seat_agent::SensingConfig&, const GridReading*) {
                     if (index++ < o.frame) return true;  // the pipeline still sees every frame
                     image = render_heatmap(spec, map, o.heatmap);
                     return false;
                   });
  for (const std::string& problem : input.problems) std::fprintf(stderr, "%s\n", problem.c_str());
  if (!image) {
    throw std::runtime_error("frame " + std::to_string(o.frame) + " not found: the input has " +
                             std::to_string(input.frames) + " frames");
  }
  write_png(o.png, *image);
  std::printf("%s: %d x %d px, frame %zu\n", o.png.c_str(), image->width, image->height, o.frame);
  return 0;
}

}  // namespace

std::pair<CLI::App*, Run> add_render_command(CLI::App& app) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* command =
      app.add_subcommand("render", "draw a heat map of one frame as a PNG (kPa colour bar)");
  command->add_option("files", options->files, "recording (.jsonl) or CSV files")
      ->required()
      ->check(CLI::ExistingFile);
  add_sensing_input_options(*command, options->input);
  command->add_option("--frame", options->frame, "frame index, 0-based")->required();
  command->add_option("--png", options->png, "output PNG file")->required();
  command->add_option("--max-kpa", options->heatmap.max_kpa,
                      "colour-bar top in kPa (default: the frame's peak, rounded up)");
  command->add_option("--cell-px", options->heatmap.cell_px, "pixels for the shorter pitch");
  command->add_flag("--labels", options->heatmap.labels, "print sensor IDs in the cells");
  command->add_flag("--smooth", options->heatmap.smooth,
                    "colour the natural-spline surface (Eq. 3-7) instead of flat cells");
  return {command, [options] { return run_render(*options); }};
}

}  // namespace lab
