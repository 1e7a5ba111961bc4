#pragma once
// Image: an RGB canvas with the few drawing primitives the run pictures need (lines, discs,
// polygons, rectangles, text, alpha blending). Everything is clipped to the canvas, so callers
// draw in pixel coordinates without bounds checks.
//
// Coordinates: x to the right, y down, pixel (i, j) is centred at (i, j). A shape covers the
// pixels whose centres fall inside it, so results are exact and testable pixel by pixel.
#include <cstdint>
#include <string>
#include <vector>

#include "quadstep/core/types.h"

namespace quadstep::viz {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(const Color&, const Color&) = default;
};

// A few named colours used throughout the pictures.
namespace colors {
inline constexpr Color kWhite{255, 255, 255};
inline constexpr Color kBlack{0, 0, 0};
inline constexpr Color kGrey{128, 128, 128};
inline constexpr Color kLightGrey{220, 220, 220};
inline constexpr Color kRed{214, 39, 40};
inline constexpr Color kGreen{44, 160, 44};
inline constexpr Color kBlue{31, 119, 180};
inline constexpr Color kOrange{255, 127, 14};
inline constexpr Color kPurple{148, 103, 189};
}  // namespace colors

// `t` = 0 gives a, 1 gives b (clamped).
Color mix(Color a, Color b, double t);

// Pixel size of a text drawn by Image::text.
struct TextSize {
  int width = 0, height = 0;
};

class Image {
 public:
  Image() = default;
  // Throws std::invalid_argument for a negative size.
  Image(int width, int height, Color background = colors::kWhite);

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  // Row-major RGB bytes, row 0 at the top (3 * width * height).
  const std::vector<std::uint8_t>& data() const { return data_; }
  std::uint8_t* mutable_data() { return data_.data(); }

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  // Throws std::out_of_range outside the canvas.
  Color at(int x, int y) const;

  // ---- pixels ----
  void fill(Color c);
  void set(int x, int y, Color c);
  // c over the pixel with opacity alpha in [0, 1].
  void blend(int x, int y, Color c, double alpha);

  // ---- lines ----
  // One pixel wide (Bresenham), both end pixels set; endpoints are rounded.
  void line(double x0, double y0, double x1, double y1, Color c);
  // A segment `width` pixels wide with round caps; anti-aliased edges when `antialias`.
  void thick_line(double x0, double y0, double x1, double y1, Color c, double width,
                  bool antialias = true);
  // Consecutive points joined (width <= 1 and no antialias: Bresenham). A non-finite point
  // breaks the line.
  void polyline(const std::vector<Vec2>& pts, Color c, double width = 1.0, bool antialias = true);
  // Dashed one-pixel-wide line, `dash` pixels on then `dash` off.
  void dashed_line(double x0, double y0, double x1, double y1, Color c, double dash = 6.0);

  // ---- shapes ----
  // Axis-aligned rectangle covering pixel centres in [x0, x1] x [y0, y1] (inclusive).
  void fill_rect(double x0, double y0, double x1, double y1, Color c, double alpha = 1.0);
  // Its one-pixel border.
  void rect(double x0, double y0, double x1, double y1, Color c);
  // Pixels whose centres are within r of (cx, cy).
  void disc(double cx, double cy, double r, Color c, double alpha = 1.0);
  // A ring of `width` pixels centred on radius r.
  void circle(double cx, double cy, double r, Color c, double width = 1.0);
  // Even-odd scanline fill of pixel centres inside the polygon (any simple or self-crossing
  // polygon; fewer than 3 points draws nothing).
  void fill_polygon(const std::vector<Vec2>& pts, Color c, double alpha = 1.0);
  // The closed outline.
  void polygon(const std::vector<Vec2>& pts, Color c, double width = 1.0);

  // ---- text ----
  // stb_easy_font glyphs (ASCII 32..126; others drawn as '?') with their top-left at (x, y),
  // each font unit `scale` pixels; '\n' starts a new line. Font cap height is 7 units, line
  // pitch 12.
  void text(double x, double y, const std::string& s, Color c, double scale = 1.0);
  static TextSize text_size(const std::string& s, double scale = 1.0);
  // The same text turned 90 degrees counter-clockwise (reading upwards), centred on (cx, cy):
  // for vertical axis labels.
  void text_up(double cx, double cy, const std::string& s, Color c, double scale = 1.0);

  // ---- composition ----
  // Copies `src` with its top-left at (x, y), clipped.
  void blit(const Image& src, int x, int y);

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> data_;
  // Fills the horizontal run [xa, xb] of row y (clipped).
  void span(int y, int xa, int xb, Color c, double alpha);
};

}  // namespace quadstep::viz
