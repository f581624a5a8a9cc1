// Heat map of one pressure map as a PNG: one cell per sensor place (or a natural-spline surface,
// Eq. 3-7), thin grid lines, thick region outlines (A1..A5), excluded sensors crossed out in grey,
// optional sensor-ID labels, and a colour bar with kPa ticks. A tiny built-in 3x5 font draws the
// numbers, so it needs nothing but libpng. Reusable for documentation figures.
//
//   lab::HeatmapOptions options;            // options.max_kpa = 20 for a fixed scale
//   lab::Image image = lab::render_heatmap(spec, map, options);
//   lab::write_png("frame.png", image);     // throws std::runtime_error
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_map.hpp"

namespace lab {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major from the top, 3 bytes a pixel
  void fill_rect(int x0, int y0, int x1, int y1, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

struct HeatmapOptions {
  int cell_px = 40;        // pixels for the shorter pitch; the longer scales with the mat
  int max_grid_px = 1200;  // shrink cells so the grid's longer side fits
  double max_kpa = 0;      // colour-bar top; 0: the frame's peak rounded up to a nice number
  bool labels = false;     // sensor IDs in the cells
  bool smooth = false;     // colour the natural-spline surface instead of flat cells
};

Image render_heatmap(const mat::MatSpec& spec, const seat_agent::PressureMap& map,
                     const HeatmapOptions& options);
void write_png(const std::string& path, const Image& image);

// Colour of pressure fraction u in [0, 1] (blue -> cyan -> green -> yellow -> red).
void heat_colour(double u, std::uint8_t rgb[3]);
// A "nice" scale top >= value: 1, 2, 2.5 or 5 times a power of ten.
double nice_ceiling(double value);

}  // namespace lab
