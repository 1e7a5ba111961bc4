#include "quadstep/eval/run_pictures.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "quadstep/core/error.h"
#include "quadstep/viz/grid_image.h"
#include "quadstep/viz/plot.h"
#include "quadstep/viz/png.h"

namespace quadstep::eval {
namespace {

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

// One colour and marker per leg, the same in every picture (order LF, RF, LH, RH).
const viz::Color kLegColor[4] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14}};
const viz::Marker kLegMarker[4] = {viz::Marker::kDisc, viz::Marker::kSquare, viz::Marker::kTriangle,
                                   viz::Marker::kCross};

std::string upper(std::string_view s) {
  std::string u(s);
  for (char& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

void tracking_png(const std::filesystem::path& path, const RunLog& log) {
  const auto& t = log.column("t");
  const int w = 1000, panel_h = 300;
  viz::Image img(w, 3 * panel_h, viz::colors::kWhite);
  const char* axes[3] = {"x", "y", "z"};
  // One panel per axis: desired (dashed) over actual (solid).
  for (int i = 0; i < 3; ++i) {
    viz::Plot p(i == 0 ? "CoM tracking: desired vs actual" : "", i == 2 ? "t [s]" : "",
                std::string("com ") + axes[i] + " [m]");
    p.add_series("actual", t, log.column(std::string("com_") + axes[i]), viz::colors::kBlue, 2.0);
    const std::string ref = std::string("com_ref_") + axes[i];
    if (log.has(ref)) p.add_series("desired", t, log.column(ref), viz::colors::kOrange, 2.0, true);
    p.draw(img, 0, i * panel_h, w, panel_h);
  }
  viz::write_png(path, img);
}

void torques_png(const std::filesystem::path& path, const RunLog& log, double limit) {
  const auto& t = log.column("t");
  const int w = 1000, panel_h = 260;
  viz::Image img(w, 4 * panel_h, viz::colors::kWhite);
  const char* joints[3] = {"haa", "hfe", "kfe"};
  // One panel per leg, its three joints against the ±limit band.
  for (Foot f : kFeet) {
    const std::string leg(foot_name(f));
    viz::Plot p(f == Foot::LF ? "joint torques against their limits" : "",
                f == Foot::RH ? "t [s]" : "", upper(leg) + " tau [Nm]");
    for (int j = 0; j < 3; ++j) {
      const std::string col = "tau_" + leg + "_" + joints[j];
      if (log.has(col))
        p.add_series(upper(joints[j]), t, log.column(col), viz::palette_color(j), 1.5);
    }
    p.add_limits(-limit, limit, viz::format_tick(limit, 1.0) + " Nm limit");
    p.draw(img, 0, idx(f) * panel_h, w, panel_h);
  }
  viz::write_png(path, img);
}

// The state estimate against the truth (issue 25): the base's path from above (true solid,
// estimated dashed), then the position errors over time (x, y, z) and the roll/pitch/yaw errors.
void estimation_png(const std::filesystem::path& path, const RunLog& log) {
  const auto& t = log.column("t");
  const int w = 1000, h0 = 380, h = 280;
  viz::Image img(w, h0 + 2 * h, viz::colors::kWhite);
  {
    viz::Plot p("base path: true vs estimated", "x [m]", "y [m]");
    p.add_series("true", log.column("base_x"), log.column("base_y"), viz::colors::kBlue, 2.0);
    p.add_series("estimated", log.column("est_x"), log.column("est_y"), viz::colors::kOrange, 2.0,
                 true);
    p.draw(img, 0, 0, w, h0);
  }
  auto diff = [&](const char* a, const char* b, double scale, bool angle) {
    const auto &x = log.column(a), &y = log.column(b);
    std::vector<double> d(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      double e = x[i] - y[i];
      if (angle) e = std::remainder(e, 2.0 * M_PI);
      d[i] = scale * e;
    }
    return d;
  };
  {
    viz::Plot p("", "", "position error [cm]");
    const char* est[3] = {"est_x", "est_y", "est_z"};
    const char* tru[3] = {"base_x", "base_y", "base_z"};
    const char* name[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i)
      p.add_series(name[i], t, diff(est[i], tru[i], 100.0, false), viz::palette_color(i), 1.5);
    p.draw(img, 0, h0, w, h);
  }
  {
    viz::Plot p("", "t [s]", "attitude error [deg]");
    const char* est[3] = {"est_roll", "est_pitch", "est_yaw"};
    const char* tru[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i)
      p.add_series(tru[i], t, diff(est[i], tru[i], 180.0 / M_PI, true), viz::palette_color(i), 1.5);
    p.draw(img, 0, h0 + h, w, h);
  }
  viz::write_png(path, img);
}

// The part of the terrain's exact cost grid around the run, plus the heights on the same cells.
struct Crop {
  int nx = 0, ny = 0;
  Vec2 origin;
  std::vector<float> cost, height;
};

Crop crop_terrain(const terrain::TerrainSpec& terrain, const std::vector<Vec2>& pts,
                  double margin) {
  const double res = terrain::TerrainSpec::kCostCellSize;
  const int gnx = terrain.cost_grid_nx(), gny = terrain.cost_grid_ny();
  const Vec2 g0 = terrain.cost_grid_origin();
  int ix0 = 0, ix1 = gnx - 1, iy0 = 0, iy1 = gny - 1;
  Vec2 lo = Vec2::Constant(INFINITY), hi = Vec2::Constant(-INFINITY);
  for (const Vec2& p : pts)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (lo.allFinite()) {
    lo -= Vec2::Constant(margin);
    hi += Vec2::Constant(margin);
    ix0 = std::clamp(static_cast<int>(std::floor((lo.x() - g0.x()) / res)), 0, gnx - 1);
    ix1 = std::clamp(static_cast<int>(std::ceil((hi.x() - g0.x()) / res)), ix0, gnx - 1);
    iy0 = std::clamp(static_cast<int>(std::floor((lo.y() - g0.y()) / res)), 0, gny - 1);
    iy1 = std::clamp(static_cast<int>(std::ceil((hi.y() - g0.y()) / res)), iy0, gny - 1);
  }
  Crop c;
  c.nx = ix1 - ix0 + 1;
  c.ny = iy1 - iy0 + 1;
  c.origin = g0 + res * Vec2(ix0, iy0);
  c.cost.resize(static_cast<std::size_t>(c.nx) * c.ny);
  c.height.resize(c.cost.size());
  const auto& grid = terrain.cost_grid();
  for (int iy = 0; iy < c.ny; ++iy)
    for (int ix = 0; ix < c.nx; ++ix) {
      const std::size_t k = static_cast<std::size_t>(iy) * c.nx + ix;
      c.cost[k] = grid[static_cast<std::size_t>(iy + iy0) * gnx + (ix + ix0)];
      const Vec2 p = c.origin + res * Vec2(ix, iy);
      c.height[k] = static_cast<float>(terrain.height(p.x(), p.y()));
    }
  return c;
}

void overlay_run(viz::GridImage& g, const std::vector<Vec2>& com,
                 const std::vector<TouchDown>& tds) {
  // The path in black over a white halo, so it reads on dark and light cells alike.
  g.path(com, viz::colors::kWhite, 5.0);
  g.path(com, viz::colors::kBlack, 2.5);
  for (const TouchDown& td : tds)
    g.marker(td.position.head<2>(), kLegColor[idx(td.foot)], kLegMarker[idx(td.foot)], 10.0);
  std::vector<viz::LegendEntry> legend = {{"CoM path", viz::colors::kBlack}};
  if (!tds.empty())
    for (Foot f : kFeet)
      legend.push_back(
          {upper(foot_name(f)) + " touch-down", kLegColor[idx(f)], true, kLegMarker[idx(f)]});
  g.legend(legend);
}

}  // namespace

RunLog RunLog::parse(const std::string& csv, const std::string& label) {
  RunLog log;
  log.label_ = label;
  std::istringstream in(csv);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> fields = split_fields(line);
    if (log.names_.empty()) {
      log.names_ = fields;
      log.columns_.resize(fields.size());
      for (std::size_t i = 0; i < fields.size(); ++i) log.index_[fields[i]] = i;
      continue;
    }
    if (fields.size() != log.names_.size())
      throw_input_error(label, line_no, "",
                        "row has " + std::to_string(fields.size()) + " fields, the header " +
                            std::to_string(log.names_.size()));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const char* s = fields[i].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s, &end);
      if (end == s || *end != '\0')
        throw_input_error(label, line_no, log.names_[i], "'" + fields[i] + "' is not a number");
      log.columns_[i].push_back(v);
    }
    ++log.rows_;
  }
  if (log.names_.empty()) throw_input_error(label, 0, "", "empty log (no header)");
  return log;
}

const std::vector<double>& RunLog::column(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) throw_input_error(label_, 0, name, "column missing");
  return columns_[it->second];
}

std::vector<TouchDown> touch_downs(const RunLog& log) {
  std::vector<TouchDown> out;
  if (!log.has("t")) return out;
  const auto& t = log.column("t");
  for (Foot f : kFeet) {
    const std::string leg(foot_name(f));
    const std::string cx = "foot_" + leg + "_x", cy = "foot_" + leg + "_y",
                      cz = "foot_" + leg + "_z", cc = "contact_" + leg;
    if (!log.has(cx) || !log.has(cy) || !log.has(cz) || !log.has(cc)) continue;
    const auto &x = log.column(cx), &y = log.column(cy), &z = log.column(cz), &c = log.column(cc);
    bool was = false;
    for (std::size_t r = 0; r < log.rows(); ++r) {
      const bool now = c[r] > 0.5;
      if (now && !was) out.push_back({f, t[r], Vec3(x[r], y[r], z[r])});
      was = now;
    }
  }
  std::sort(out.begin(), out.end(), [](const TouchDown& a, const TouchDown& b) {
    return a.t < b.t || (a.t == b.t && idx(a.foot) < idx(b.foot));
  });
  return out;
}

std::vector<std::filesystem::path> write_run_pictures(const std::filesystem::path& dir,
                                                      const std::string& csv,
                                                      const terrain::TerrainSpec& terrain,
                                                      const RunPictureOptions& options) {
  const RunLog log = RunLog::parse(csv);
  // Check the columns every picture needs before writing anything.
  for (const char* c : {"t", "com_x", "com_y", "com_z"}) log.column(c);
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;

  tracking_png(dir / "tracking.png", log);
  written.push_back(dir / "tracking.png");
  if (log.has("tau_lf_haa")) {
    torques_png(dir / "torques.png", log, options.torque_limit);
    written.push_back(dir / "torques.png");
  }
  if (log.has("est_x")) {
    estimation_png(dir / "estimation.png", log);
    written.push_back(dir / "estimation.png");
  }

  std::vector<Vec2> com;
  const auto &cx = log.column("com_x"), &cy = log.column("com_y");
  for (std::size_t r = 0; r < log.rows(); ++r) com.emplace_back(cx[r], cy[r]);
  const std::vector<TouchDown> tds = touch_downs(log);
  std::vector<Vec2> extent = com;
  for (const TouchDown& td : tds) extent.push_back(td.position.head<2>());
  const Crop crop = crop_terrain(terrain, extent, options.margin);
  const viz::GridLayer cost{crop.nx, crop.ny, crop.origin, terrain::TerrainSpec::kCostCellSize,
                            crop.cost};
  viz::GridImage top(
      cost, {viz::ColorMap::kGreyCost, 0.0, 1.0},
      {"terrain cost (" + terrain.name() + "), touch-downs and CoM path", "cost", 1000, 2.0});
  overlay_run(top, com, tds);
  top.write_png(dir / "top_view.png");
  written.push_back(dir / "top_view.png");
  if (options.height_view) {
    const viz::GridLayer height{crop.nx, crop.ny, crop.origin, terrain::TerrainSpec::kCostCellSize,
                                crop.height};
    viz::GridImage h(
        height, viz::ColorScale::fit(viz::ColorMap::kViridis, crop.height),
        {"terrain height (" + terrain.name() + "), touch-downs and CoM path", "z [m]", 1000, 2.0});
    overlay_run(h, com, tds);
    h.write_png(dir / "top_view_height.png");
    written.push_back(dir / "top_view_height.png");
  }
  if (options.sensed_map) {
    // The sensed map on the same cells, as the planner saw it at the end (unknown: NaN).
    const terrain::TerrainModel& m = *options.sensed_map;
    std::vector<float> sensed(crop.cost.size());
    for (int iy = 0; iy < crop.ny; ++iy)
      for (int ix = 0; ix < crop.nx; ++ix) {
        const Vec2 p = crop.origin + terrain::TerrainSpec::kCostCellSize * Vec2(ix, iy);
        sensed[static_cast<std::size_t>(iy) * crop.nx + ix] =
            m.known(p.x(), p.y()) ? static_cast<float>(m.cost(p.x(), p.y()))
                                  : std::numeric_limits<float>::quiet_NaN();
      }
    const viz::GridLayer layer{crop.nx, crop.ny, crop.origin, terrain::TerrainSpec::kCostCellSize,
                               sensed};
    viz::GridImage g(layer, {viz::ColorMap::kGreyCost, 0.0, 1.0},
                     {"sensed cost at the end (" + terrain.name() +
                          "; unknown magenta), touch-downs and CoM path",
                      "cost", 1000, 2.0});
    overlay_run(g, com, tds);
    g.write_png(dir / "top_view_sensed.png");
    written.push_back(dir / "top_view_sensed.png");
  }
  return written;
}

std::vector<std::filesystem::path> write_run_pictures(const std::filesystem::path& dir,
                                                      const std::string& csv,
                                                      const terrain::TerrainSpec& terrain,
                                                      double torque_limit) {
  RunPictureOptions o;
  o.torque_limit = torque_limit;
  return write_run_pictures(dir, csv, terrain, o);
}

viz::Image course_top_view(const terrain::TerrainSpec& terrain, const std::vector<RunTrace>& runs,
                           const std::string& title, int max_pixels) {
  std::vector<Vec2> extent;
  for (const RunTrace& r : runs) {
    extent.insert(extent.end(), r.com.begin(), r.com.end());
    for (const auto& td : r.touchdowns) extent.push_back(td.second);
  }
  const Crop crop = crop_terrain(terrain, extent, 0.5);
  const viz::GridLayer cost{crop.nx, crop.ny, crop.origin, terrain::TerrainSpec::kCostCellSize,
                            crop.cost};
  viz::GridImage g(cost, {viz::ColorMap::kGreyCost, 0.0, 1.0}, {title, "cost", max_pixels, 2.0});
  // Each run in its palette colour: the path over a white halo, its touch-downs by leg marker.
  std::vector<viz::LegendEntry> legend;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const viz::Color c = viz::palette_color(static_cast<int>(i));
    g.path(runs[i].com, viz::colors::kWhite, runs[i].crossed ? 4.0 : 2.5);
    g.path(runs[i].com, c, runs[i].crossed ? 2.0 : 1.0);
    for (const auto& [foot, p] : runs[i].touchdowns) g.marker(p, c, kLegMarker[idx(foot)], 7.0);
    legend.push_back({runs[i].label + (runs[i].crossed ? "" : " (failed)"), c});
  }
  for (Foot f : kFeet)
    legend.push_back({upper(foot_name(f)), viz::colors::kGrey, true, kLegMarker[idx(f)]});
  g.legend(legend);
  return g.image();
}

}  // namespace quadstep::eval
