#include "quadstep/viz/image.h"

#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadstep::viz {
namespace {

std::uint8_t lerp_byte(std::uint8_t a, std::uint8_t b, double t) {
  return static_cast<std::uint8_t>(std::lround(a + (b - a) * t));
}

// Liang-Barsky: clips the segment to [lo_x, hi_x] x [lo_y, hi_y]; false if nothing is left.
// Keeps Bresenham from walking millions of off-canvas pixels for far-away endpoints.
bool clip_segment(double& x0, double& y0, double& x1, double& y1, double lo_x, double lo_y,
                  double hi_x, double hi_y) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - lo_x, hi_x - x0, y0 - lo_y, hi_y - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
  }
  const double ax = x0 + t0 * dx, ay = y0 + t0 * dy;
  x1 = x0 + t1 * dx;
  y1 = y0 + t1 * dy;
  x0 = ax;
  y0 = ay;
  return true;
}

bool finite(double a, double b) { return std::isfinite(a) && std::isfinite(b); }

}  // namespace

Color mix(Color a, Color b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {lerp_byte(a.r, b.r, t), lerp_byte(a.g, b.g, t), lerp_byte(a.b, b.b, t)};
}

Image::Image(int width, int height, Color background) : width_(width), height_(height) {
  if (width < 0 || height < 0) throw std::invalid_argument("Image: negative size");
  data_.resize(static_cast<std::size_t>(width) * height * 3);
  fill(background);
}

Color Image::at(int x, int y) const {
  if (!contains(x, y)) throw std::out_of_range("Image::at: pixel outside the canvas");
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {data_[i], data_[i + 1], data_[i + 2]};
}

void Image::fill(Color c) {
  for (std::size_t i = 0; i + 2 < data_.size(); i += 3) {
    data_[i] = c.r;
    data_[i + 1] = c.g;
    data_[i + 2] = c.b;
  }
}

void Image::set(int x, int y, Color c) {
  if (!contains(x, y)) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
  data_[i] = c.r;
  data_[i + 1] = c.g;
  data_[i + 2] = c.b;
}

void Image::blend(int x, int y, Color c, double alpha) {
  if (!contains(x, y) || !(alpha > 0.0)) return;
  if (alpha >= 1.0) return set(x, y, c);
  set(x, y, mix(at(x, y), c, alpha));
}

void Image::span(int y, int xa, int xb, Color c, double alpha) {
  if (y < 0 || y >= height_) return;
  xa = std::max(xa, 0);
  xb = std::min(xb, width_ - 1);
  for (int x = xa; x <= xb; ++x) blend(x, y, c, alpha);
}

void Image::line(double x0, double y0, double x1, double y1, Color c) {
  if (!finite(x0, y0) || !finite(x1, y1)) return;
  // Clip to one pixel beyond the canvas so the rounded end pixels inside are unchanged.
  if (!clip_segment(x0, y0, x1, y1, -1.0, -1.0, width_, height_)) return;
  long xa = std::lround(x0), ya = std::lround(y0);
  const long xb = std::lround(x1), yb = std::lround(y1);
  const long dx = std::abs(xb - xa), dy = -std::abs(yb - ya);
  const long sx = xa < xb ? 1 : -1, sy = ya < yb ? 1 : -1;
  long err = dx + dy;
  // Bresenham over all octants.
  for (;;) {
    set(static_cast<int>(xa), static_cast<int>(ya), c);
    if (xa == xb && ya == yb) break;
    const long e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      xa += sx;
    }
    if (e2 <= dx) {
      err += dx;
      ya += sy;
    }
  }
}

void Image::thick_line(double x0, double y0, double x1, double y1, Color c, double width,
                       bool antialias) {
  if (!finite(x0, y0) || !finite(x1, y1) || !(width > 0.0)) return;
  const double half = 0.5 * width;
  const double pad = half + 1.0;
  // Only the canvas part of the segment matters (plus the cap reach).
  if (!clip_segment(x0, y0, x1, y1, -pad, -pad, width_ - 1 + pad, height_ - 1 + pad)) return;
  const int ix0 = std::max(0, static_cast<int>(std::floor(std::min(x0, x1) - pad)));
  const int ix1 = std::min(width_ - 1, static_cast<int>(std::ceil(std::max(x0, x1) + pad)));
  const int iy0 = std::max(0, static_cast<int>(std::floor(std::min(y0, y1) - pad)));
  const int iy1 = std::min(height_ - 1, static_cast<int>(std::ceil(std::max(y0, y1) + pad)));
  const double dx = x1 - x0, dy = y1 - y0;
  const double len2 = dx * dx + dy * dy;
  // A capsule: coverage from the distance of each pixel centre to the segment.
  for (int y = iy0; y <= iy1; ++y) {
    for (int x = ix0; x <= ix1; ++x) {
      double t = len2 > 0 ? ((x - x0) * dx + (y - y0) * dy) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double ex = x - (x0 + t * dx), ey = y - (y0 + t * dy);
      const double d = std::sqrt(ex * ex + ey * ey);
      const double cover = antialias ? std::clamp(half + 0.5 - d, 0.0, 1.0) : (d <= half ? 1 : 0);
      blend(x, y, c, cover);
    }
  }
}

void Image::polyline(const std::vector<Vec2>& pts, Color c, double width, bool antialias) {
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2& a = pts[i - 1];
    const Vec2& b = pts[i];
    if (!a.allFinite() || !b.allFinite()) continue;
    if (width <= 1.0 && !antialias) {
      line(a.x(), a.y(), b.x(), b.y(), c);
    } else {
      thick_line(a.x(), a.y(), b.x(), b.y(), c, width, antialias);
    }
  }
}

void Image::dashed_line(double x0, double y0, double x1, double y1, Color c, double dash) {
  if (!finite(x0, y0) || !finite(x1, y1) || !(dash > 0.0)) return;
  if (!clip_segment(x0, y0, x1, y1, -1.0, -1.0, width_, height_)) return;
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len == 0.0) return line(x0, y0, x1, y1, c);
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  for (double s = 0.0; s < len; s += 2.0 * dash) {
    const double e = std::min(len, s + dash - 1.0);
    line(x0 + ux * s, y0 + uy * s, x0 + ux * e, y0 + uy * e, c);
  }
}

void Image::fill_rect(double x0, double y0, double x1, double y1, Color c, double alpha) {
  if (!finite(x0, y0) || !finite(x1, y1)) return;
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  const double ya = std::max(std::ceil(y0), 0.0), yb = std::min(std::floor(y1), height_ - 1.0);
  const double xa = std::max(std::ceil(x0), 0.0), xb = std::min(std::floor(x1), width_ - 1.0);
  for (int y = static_cast<int>(ya); y <= static_cast<int>(yb); ++y)
    span(y, static_cast<int>(xa), static_cast<int>(xb), c, alpha);
}

void Image::rect(double x0, double y0, double x1, double y1, Color c) {
  line(x0, y0, x1, y0, c);
  line(x1, y0, x1, y1, c);
  line(x1, y1, x0, y1, c);
  line(x0, y1, x0, y0, c);
}

void Image::disc(double cx, double cy, double r, Color c, double alpha) {
  if (!finite(cx, cy) || !(r >= 0.0)) return;
  const int y0 = std::max(0, static_cast<int>(std::ceil(cy - r)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor(cy + r)));
  for (int y = y0; y <= y1; ++y) {
    const double h = std::sqrt(std::max(0.0, r * r - (y - cy) * (y - cy)));
    const double xa = std::ceil(cx - h), xb = std::floor(cx + h);
    if (xb < 0 || xa > width_ - 1) continue;
    span(y, static_cast<int>(std::max(xa, 0.0)), static_cast<int>(std::min(xb, width_ - 1.0)), c,
         alpha);
  }
}

void Image::circle(double cx, double cy, double r, Color c, double width) {
  if (!finite(cx, cy) || !(r >= 0.0) || !(width > 0.0)) return;
  const double outer = r + 0.5 * width, inner = std::max(0.0, r - 0.5 * width);
  const int x0 = std::max(0, static_cast<int>(std::ceil(cx - outer)));
  const int x1 = std::min(width_ - 1, static_cast<int>(std::floor(cx + outer)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(cy - outer)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor(cy + outer)));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double d = std::hypot(x - cx, y - cy);
      if (d >= inner && d <= outer) set(x, y, c);
    }
  }
}

void Image::fill_polygon(const std::vector<Vec2>& pts, Color c, double alpha) {
  if (pts.size() < 3) return;
  for (const Vec2& p : pts)
    if (!p.allFinite()) return;
  double min_y = pts[0].y(), max_y = pts[0].y();
  for (const Vec2& p : pts) {
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  }
  const int y0 = std::max(0, static_cast<int>(std::ceil(min_y)));
  const int y1 = std::min(height_ - 1, static_cast<int>(std::floor(max_y)));
  std::vector<double> xs;
  // Scanline at each pixel-centre row; edges are half-open in y so shared vertices count once.
  for (int y = y0; y <= y1; ++y) {
    xs.clear();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec2& a = pts[i];
      const Vec2& b = pts[(i + 1) % pts.size()];
      if ((a.y() <= y && y < b.y()) || (b.y() <= y && y < a.y()))
        xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
    }
    std::sort(xs.begin(), xs.end());
    // Pixels with centre in [xa, xb) (top-left rule: adjacent polygons do not overlap).
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const double xa = std::ceil(xs[k]), xb = std::ceil(xs[k + 1]) - 1.0;
      if (xb < 0 || xa > width_ - 1 || xb < xa) continue;
      span(y, static_cast<int>(std::max(xa, 0.0)), static_cast<int>(std::min(xb, width_ - 1.0)), c,
           alpha);
    }
  }
}

void Image::polygon(const std::vector<Vec2>& pts, Color c, double width) {
  if (pts.size() < 2) return;
  std::vector<Vec2> closed = pts;
  closed.push_back(pts.front());
  polyline(closed, c, width, width > 1.0);
}

void Image::text(double x, double y, const std::string& s, Color c, double scale) {
  if (s.empty() || !finite(x, y) || !(scale > 0.0)) return;
  // stb_easy_font only knows printable ASCII; anything else would index outside its tables.
  std::string clean = s;
  for (char& ch : clean)
    if (ch != '\n' && (ch < 32 || ch > 126)) ch = '?';
  // 64 bytes per quad (4 vertices of 16 bytes); about 270 bytes per glyph on average.
  std::vector<char> buf(clean.size() * 400 + 64);
  const int quads = stb_easy_font_print(0.0f, 0.0f, clean.data(), nullptr, buf.data(),
                                        static_cast<int>(buf.size()));
  // Each quad is an axis-aligned box in font units: scale it and fill the pixel centres in
  // [x0, x1) x [y0, y1).
  for (int q = 0; q < quads; ++q) {
    const float* v0 = reinterpret_cast<const float*>(buf.data() + q * 64);
    const float* v2 = reinterpret_cast<const float*>(buf.data() + q * 64 + 32);
    const double qx0 = x + std::min(v0[0], v2[0]) * scale, qx1 = x + std::max(v0[0], v2[0]) * scale;
    const double qy0 = y + std::min(v0[1], v2[1]) * scale, qy1 = y + std::max(v0[1], v2[1]) * scale;
    const int xa = static_cast<int>(std::ceil(qx0)), xb = static_cast<int>(std::ceil(qx1)) - 1;
    const int ya = static_cast<int>(std::ceil(qy0)), yb = static_cast<int>(std::ceil(qy1)) - 1;
    for (int py = ya; py <= yb; ++py) span(py, xa, std::max(xa, xb), c, 1.0);
  }
}

TextSize Image::text_size(const std::string& s, double scale) {
  if (s.empty()) return {};
  std::string clean = s;
  for (char& ch : clean)
    if (ch != '\n' && (ch < 32 || ch > 126)) ch = '?';
  const int w = stb_easy_font_width(clean.data());
  // Glyphs are 7 units tall on the last line (plus the 12-unit pitch of earlier lines); the
  // library's own height() counts a full pitch, which leaves a gap under one-line labels.
  const int lines = static_cast<int>(std::count(clean.begin(), clean.end(), '\n'));
  const double h = lines * 12.0 + 7.0;
  return {static_cast<int>(std::ceil(w * scale)), static_cast<int>(std::ceil(h * scale))};
}

void Image::text_up(double cx, double cy, const std::string& s, Color c, double scale) {
  if (s.empty() || !finite(cx, cy) || !(scale > 0.0)) return;
  // Drawn upright on a scratch canvas (room for descenders), then copied turned.
  const TextSize ts = text_size(s, scale);
  Image tmp(ts.width + 2, ts.height + 2 + static_cast<int>(std::ceil(3 * scale)), colors::kWhite);
  tmp.text(1, 1, s, colors::kBlack, scale);
  const int x0 = static_cast<int>(std::lround(cx - tmp.height() / 2.0));
  const int y0 = static_cast<int>(std::lround(cy + tmp.width() / 2.0));
  for (int j = 0; j < tmp.height(); ++j)
    for (int i = 0; i < tmp.width(); ++i)
      if (tmp.at(i, j) == colors::kBlack) set(x0 + j, y0 - i, c);
}

void Image::blit(const Image& src, int x, int y) {
  for (int j = 0; j < src.height(); ++j) {
    const int ty = y + j;
    if (ty < 0 || ty >= height_) continue;
    for (int i = 0; i < src.width(); ++i) {
      const int tx = x + i;
      if (tx < 0 || tx >= width_) continue;
      set(tx, ty, src.at(i, j));
    }
  }
}

}  // namespace quadstep::viz
