#include "lab/heatmap.hpp"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string_view>

#include "sensing/pressure_surface.hpp"

namespace lab {
namespace {

// 3 x 5 glyphs, one 3-bit row per entry, top row first.
struct Glyph {
  char c;
  std::uint8_t rows[5];
};
constexpr Glyph kFont[] = {
    {'0', {7, 5, 5, 5, 7}}, {'1', {2, 6, 2, 2, 7}}, {'2', {7, 1, 7, 4, 7}}, {'3', {7, 1, 7, 1, 7}},
    {'4', {5, 5, 7, 1, 1}}, {'5', {7, 4, 7, 1, 7}}, {'6', {7, 4, 7, 5, 7}}, {'7', {7, 1, 1, 1, 1}},
    {'8', {7, 5, 7, 5, 7}}, {'9', {7, 5, 7, 1, 7}}, {'.', {0, 0, 0, 0, 2}}, {'-', {0, 0, 7, 0, 0}},
    {'k', {4, 5, 6, 5, 5}}, {'P', {7, 5, 7, 4, 4}}, {'a', {0, 3, 5, 5, 3}}, {'A', {2, 5, 7, 5, 5}},
};

void draw_text(Image& img, int x, int y, std::string_view text, int scale, std::uint8_t shade) {
  for (const char ch : text) {
    for (const Glyph& g : kFont) {
      if (g.c != ch) continue;
      for (int row = 0; row < 5; ++row) {
        for (int col = 0; col < 3; ++col) {
          if (g.rows[row] & (4 >> col)) {
            img.fill_rect(x + col * scale, y + row * scale, x + (col + 1) * scale,
                          y + (row + 1) * scale, shade, shade, shade);
          }
        }
      }
    }
    x += 4 * scale;
  }
}

int text_width(std::string_view text, int scale) {
  return static_cast<int>(text.size()) * 4 * scale;
}

std::string tick_label(double v) {
  char buf[32];
  if (v == std::floor(v)) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f", v);
  }
  return buf;
}

}  // namespace

void Image::fill_rect(int x0, int y0, int x1, int y1, std::uint8_t r, std::uint8_t g,
                      std::uint8_t b) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, width), y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      std::uint8_t* p = &rgb[static_cast<std::size_t>((y * width + x) * 3)];
      p[0] = r, p[1] = g, p[2] = b;
    }
  }
}

void heat_colour(double u, std::uint8_t rgb[3]) {
  static constexpr double kStops[5][3] = {
      {0, 0, 140}, {0, 140, 255}, {0, 200, 90}, {255, 220, 0}, {215, 0, 0}};
  u = std::clamp(std::isfinite(u) ? u : 0.0, 0.0, 1.0) * 4.0;
  const int k = std::min(3, static_cast<int>(u));
  const double f = u - k;
  for (int c = 0; c < 3; ++c) {
    rgb[c] = static_cast<std::uint8_t>(
        std::lround(kStops[k][c] + f * (kStops[k + 1][c] - kStops[k][c])));
  }
}

double nice_ceiling(double value) {
  if (!(value > 0)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * p >= value * (1 - 1e-12)) return m * p;
  }
  return 10 * p;
}

Image render_heatmap(const mat::MatSpec& spec, const seat_agent::PressureMap& map,
                     const HeatmapOptions& options) {
  double peak = 0;
  for (std::size_t i = 0; i < map.pressure_kpa.size(); ++i) {
    if (map.valid(i)) peak = std::max(peak, map.pressure_kpa[i]);
  }
  const double top = options.max_kpa > 0 ? options.max_kpa : nice_ceiling(peak);

  // Cell size: the shorter pitch gets cell_px, shrunk until the grid fits max_grid_px.
  const double short_pitch = std::min(spec.pitch_along_m, spec.pitch_across_m);
  double px_per_m = options.cell_px / short_pitch;
  const double grid_w_m = spec.cols * spec.pitch_across_m,
               grid_h_m = spec.rows * spec.pitch_along_m;
  px_per_m = std::min(px_per_m, options.max_grid_px / std::max(grid_w_m, grid_h_m));
  const int cell_w = std::max(2, static_cast<int>(std::lround(spec.pitch_across_m * px_per_m)));
  const int cell_h = std::max(2, static_cast<int>(std::lround(spec.pitch_along_m * px_per_m)));
  const int margin = 16, bar_gap = 24, bar_w = 24, font = 2;
  const int grid_w = cell_w * spec.cols, grid_h = cell_h * spec.rows;
  const std::string top_label = tick_label(top);
  const int label_w = std::max(text_width(top_label, font), text_width("kPa", font));
  Image img;
  img.width = margin + grid_w + bar_gap + bar_w + 8 + label_w + margin;
  img.height = margin + 5 * font + 8 + std::max(grid_h, 100) + margin;
  img.rgb.assign(static_cast<std::size_t>(img.width * img.height * 3), 255);
  const int gx = margin, gy = margin + 5 * font + 8;

  // Cells, row 0 (bottom of the mat) at the bottom of the image.
  auto cell_rect = [&](int row, int col, int& x0, int& y0) {
    x0 = gx + col * cell_w;
    y0 = gy + (spec.rows - 1 - row) * cell_h;
  };
  std::uint8_t colour[3];
  if (options.smooth) {
    const seat_agent::PressureSurface surface(spec, map);
    const double x_max = (spec.cols - 1) * spec.pitch_across_m;
    const double y_max = (spec.rows - 1) * spec.pitch_along_m;
    for (int py = 0; py < grid_h; ++py) {
      for (int px = 0; px < grid_w; ++px) {
        // Pixel centre in metres from the bottom-left sensor, clamped to the node hull.
        const double x = std::clamp(
            (px + 0.5) / cell_w * spec.pitch_across_m - 0.5 * spec.pitch_across_m, 0.0, x_max);
        const double y =
            std::clamp((grid_h - py - 0.5) / cell_h * spec.pitch_along_m - 0.5 * spec.pitch_along_m,
                       0.0, y_max);
        heat_colour(std::max(0.0, surface.at(x, y)) / top, colour);
        img.fill_rect(gx + px, gy + py, gx + px + 1, gy + py + 1, colour[0], colour[1], colour[2]);
      }
    }
  }
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      int x0, y0;
      cell_rect(row, col, x0, y0);
      const int s = map.grid_sensor[static_cast<std::size_t>(row * spec.cols + col)];
      if (s < 0) {
        img.fill_rect(x0, y0, x0 + cell_w, y0 + cell_h, 235, 235, 235);
        continue;
      }
      if (!map.valid(static_cast<std::size_t>(s))) {
        img.fill_rect(x0, y0, x0 + cell_w, y0 + cell_h, 150, 150, 150);
        for (int k = 0; k < std::min(cell_w, cell_h); ++k) {  // a cross
          const int kx = k * cell_w / std::min(cell_w, cell_h),
                    ky = k * cell_h / std::min(cell_w, cell_h);
          img.fill_rect(x0 + kx, y0 + ky, x0 + kx + 2, y0 + ky + 2, 60, 60, 60);
          img.fill_rect(x0 + cell_w - kx - 2, y0 + ky, x0 + cell_w - kx, y0 + ky + 2, 60, 60, 60);
        }
        continue;
      }
      if (!options.smooth) {
        heat_colour(map.pressure_kpa[static_cast<std::size_t>(s)] / top, colour);
        img.fill_rect(x0, y0, x0 + cell_w, y0 + cell_h, colour[0], colour[1], colour[2]);
      }
      if (options.labels && cell_w >= 16 && cell_h >= 10) {
        draw_text(img, x0 + 2, y0 + 2, std::to_string(s + 1), 1, 255);
      }
    }
  }
  // Thin grid lines, then thick region outlines where neighbouring cells' regions differ.
  if (cell_w >= 6 && cell_h >= 6) {
    for (int col = 0; col <= spec.cols; ++col)
      img.fill_rect(gx + col * cell_w, gy, gx + col * cell_w + 1, gy + grid_h, 90, 90, 90);
    for (int row = 0; row <= spec.rows; ++row)
      img.fill_rect(gx, gy + row * cell_h, gx + grid_w, gy + row * cell_h + 1, 90, 90, 90);
  }
  auto region_at = [&](int row, int col) {
    if (row < 0 || row >= spec.rows || col < 0 || col >= spec.cols) return -1;
    const int id = spec.sensor_id_at(row, col);
    return id == 0 ? -2 : static_cast<int>(spec.sensor(id).region);
  };
  for (int row = 0; row < spec.rows; ++row) {
    for (int col = 0; col < spec.cols; ++col) {
      int x0, y0;
      cell_rect(row, col, x0, y0);
      const int here = region_at(row, col);
      if (region_at(row, col + 1) != here)
        img.fill_rect(x0 + cell_w - 1, y0 - 1, x0 + cell_w + 2, y0 + cell_h + 2, 0, 0, 0);
      if (region_at(row, col - 1) != here)
        img.fill_rect(x0 - 1, y0 - 1, x0 + 2, y0 + cell_h + 2, 0, 0, 0);
      if (region_at(row + 1, col) != here)
        img.fill_rect(x0 - 1, y0 - 1, x0 + cell_w + 2, y0 + 2, 0, 0, 0);
      if (region_at(row - 1, col) != here)
        img.fill_rect(x0 - 1, y0 + cell_h - 1, x0 + cell_w + 2, y0 + cell_h + 2, 0, 0, 0);
    }
  }
  // Colour bar with ticks at 0, 1/4 .. 1 of the top, labelled in kPa.
  const int bx = gx + grid_w + bar_gap, bar_h = std::max(grid_h, 100);
  for (int py = 0; py < bar_h; ++py) {
    heat_colour(1.0 - (py + 0.5) / bar_h, colour);
    img.fill_rect(bx, gy + py, bx + bar_w, gy + py + 1, colour[0], colour[1], colour[2]);
  }
  draw_text(img, bx, margin, "kPa", font, 0);
  for (int k = 0; k <= 4; ++k) {
    const int py = gy + bar_h - 1 - k * (bar_h - 1) / 4;
    img.fill_rect(bx + bar_w, py, bx + bar_w + 5, py + 1, 0, 0, 0);
    draw_text(img, bx + bar_w + 8, std::clamp(py - 5 * font / 2, 0, img.height - 5 * font),
              tick_label(top * k / 4.0), font, 0);
  }
  return img;
}

void write_png(const std::string& path, const Image& image) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw std::runtime_error(path + ": cannot create PNG file");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    throw std::runtime_error(path + ": PNG encoding failed");
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y) {
    png_write_row(png, &image.rgb[static_cast<std::size_t>(y * image.width * 3)]);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) throw std::runtime_error(path + ": write failed");
}

}  // namespace lab
