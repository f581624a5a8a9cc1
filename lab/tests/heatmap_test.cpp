// The heat-map renderer writes a PNG that libpng reads back at the expected size and colours.
#include "lab/heatmap.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_map.hpp"

namespace fs = std::filesystem;

namespace {

struct ReadPng {
  bool ok = false;
  png_uint_32 width = 0, height = 0;
  int colour_type = 0;
};

ReadPng read_png(const std::string& path) {
  ReadPng out;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  unsigned char sig[8];
  if (std::fread(sig, 1, 8, f) != 8 || png_sig_cmp(sig, 0, 8) != 0) {
    std::fclose(f);
    return out;
  }
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return out;
  }
  png_init_io(png, f);
  png_set_sig_bytes(png, 8);
  png_read_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);  // decodes every row (CRC checked)
  out.width = png_get_image_width(png, info);
  out.height = png_get_image_height(png, info);
  out.colour_type = png_get_color_type(png, info);
  out.ok = true;
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return out;
}

}  // namespace

TEST(Heatmap, WritesAValidPngOfTheExpectedSize) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  seat_agent::PressureMap map = seat_agent::make_pressure_map(spec);
  std::vector<double> p(72);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<double>(i % 12);
  seat_agent::set_pressures(spec, p, 0.0, map);
  lab::HeatmapOptions options;
  options.labels = true;
  const lab::Image image = lab::render_heatmap(spec, map, options);
  // Cells: 40 px for the 4 cm pitch, 80 px for 8 cm: grid 6 x 80 = 480 wide, 12 x 40 = 480 high.
  // Width = 16 margin + 480 + 24 gap + 24 bar + 8 + label (max of "20" and "kPa" at 2x: 3 * 8 =
  // 24) + 16 = 592; height = 16 + 10 (text) + 8 + 480 + 16 = 530.
  EXPECT_EQ(image.width, 592);
  EXPECT_EQ(image.height, 530);
  const std::string path = (fs::temp_directory_path() / "seat_heatmap_test.png").string();
  lab::write_png(path, image);
  const ReadPng back = read_png(path);
  ASSERT_TRUE(back.ok);
  EXPECT_EQ(back.width, 592u);
  EXPECT_EQ(back.height, 530u);
  EXPECT_EQ(back.colour_type, PNG_COLOR_TYPE_RGB);
  fs::remove(path);
}

TEST(Heatmap, ColourScaleRunsBlueToRedAndNiceCeilingRoundsUp) {
  std::uint8_t low[3], high[3];
  lab::heat_colour(0.0, low);
  lab::heat_colour(1.0, high);
  EXPECT_GT(low[2], low[0]);    // blue end
  EXPECT_GT(high[0], high[2]);  // red end
  EXPECT_DOUBLE_EQ(lab::nice_ceiling(17.99), 20.0);
  EXPECT_DOUBLE_EQ(lab::nice_ceiling(2.1), 2.5);
  EXPECT_DOUBLE_EQ(lab::nice_ceiling(0.3), 0.5);
}

TEST(Heatmap, SmoothRenderingKeepsTheSizeAndShowsAnExcludedCellInGrey) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  seat_agent::PressureMap map = seat_agent::make_pressure_map(spec);
  std::vector<double> p(72, 5.0);
  p[59] = -1.0;  // excluded (no reading): sensor 60 at row 3, col 3
  seat_agent::set_pressures(spec, p, 0.0, map);
  lab::HeatmapOptions options;
  options.smooth = true;
  const lab::Image image = lab::render_heatmap(spec, map, options);
  EXPECT_EQ(image.width, 592);
  // Cell (row 3, col 3): x from 16 + 3 * 80, y from 34 + (11 - 3) * 40; sample an off-cross pixel.
  const int x = 16 + 3 * 80 + 60, y = 34 + 8 * 40 + 5;
  const std::uint8_t* px = &image.rgb[static_cast<std::size_t>((y * image.width + x) * 3)];
  EXPECT_EQ(px[0], 150);
  EXPECT_EQ(px[1], 150);
  EXPECT_EQ(px[2], 150);
}
