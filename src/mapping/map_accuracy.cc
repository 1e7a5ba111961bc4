#include "quadstep/mapping/map_accuracy.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace quadstep::mapping {

void MapComparison::add(const MapComparison& o) {
  height.seen += o.height.seen;
  height.within_tol += o.height.within_tol;
  height.fraction = height.seen > 0 ? static_cast<double>(height.within_tol) / height.seen : 0.0;
  height.median_error = std::max(height.median_error, o.height.median_error);
  height.p95_error = std::max(height.p95_error, o.height.p95_error);
  cost_cells += o.cost_cells;
  cost_close += o.cost_close;
  cost_fraction = cost_cells > 0 ? static_cast<double>(cost_close) / cost_cells : 0.0;
  edge_cells += o.edge_cells;
  cheaper.edge += o.cheaper.edge;
  cheaper.near_edge += o.cheaper.near_edge;
  cheaper.other += o.cheaper.other;
}

nlohmann::json to_json(const MapComparison& c) {
  return {{"seen_cells", c.height.seen},
          {"height_within_1cm", c.height.fraction},
          {"cost_within_0_1", c.cost_fraction},
          {"edge_cells", c.edge_cells},
          {"cheaper_by_0_2",
           {{"edge_or_gap", c.cheaper.edge},
            {"next_to_edge", c.cheaper.near_edge},
            {"other", c.cheaper.other}}}};
}

MapComparison compare_maps(const TerrainMap& sensed, const terrain::TerrainModel& exact,
                           const terrain::TerrainModel* planning, const MapAccuracyParams& p) {
  MapComparison r;
  const double res = sensed.resolution();
  std::vector<double> err;
  auto exact_edge = [&](const Vec2& c) { return exact.cost(c.x(), c.y()) >= p.edge_cost; };
  for (int iy = sensed.origin_iy(); iy < sensed.origin_iy() + sensed.ny(); ++iy)
    for (int ix = sensed.origin_ix(); ix < sensed.origin_ix() + sensed.nx(); ++ix) {
      const float h = sensed.at(Layer::kHeight, ix, iy);
      if (!std::isfinite(h)) continue;
      const Vec2 c = sensed.cell_center(ix, iy);
      if ((c - p.center).norm() > p.range) continue;
      const double he = exact.height(c.x(), c.y());
      if (std::isfinite(he)) err.push_back(std::abs(h - he));
      const double e = exact.cost(c.x(), c.y());
      const double s = planning ? planning->cost(c.x(), c.y()) : sensed.at(Layer::kCost, ix, iy);
      ++r.cost_cells;
      r.cost_close += std::abs(s - e) <= p.cost_tol;
      const bool edge = e >= p.edge_cost;
      r.edge_cells += edge;
      if (!(s < e - p.cheaper)) continue;
      if (edge) {
        ++r.cheaper.edge;
        continue;
      }
      bool near = false;
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dx = -1; dx <= 1 && !near; ++dx)
          near = (dx || dy) && exact_edge(c + Vec2(dx * res, dy * res));
      ++(near ? r.cheaper.near_edge : r.cheaper.other);
    }
  r.cost_fraction = r.cost_cells > 0 ? static_cast<double>(r.cost_close) / r.cost_cells : 0.0;
  r.height = height_errors(err, p.height_tol);
  return r;
}

int scan_approach(TerrainPipeline& pipe, const mjModel* m, const mjData* d,
                  const terrain::TerrainModel& exact, const Pose& start, double stand_height,
                  double goal_x, double speed, double period, double t0) {
  const Vec3 heading = start.orientation * Vec3::UnitX();
  const Vec2 dir = Vec2(heading.x(), heading.y()).normalized();
  const Vec2 side(-dir.y(), dir.x());
  // The trunk's height above the highest ground under its footprint (gaps: the platforms).
  auto ground = [&](const Vec2& c) {
    double top = -1e9;
    for (double a = -0.4; a <= 0.4 + 1e-9; a += 0.1)
      for (double b = -0.2; b <= 0.2 + 1e-9; b += 0.1) {
        const Vec2 q = c + a * dir + b * side;
        const double h = exact.height(q.x(), q.y());
        if (std::isfinite(h)) top = std::max(top, h);
      }
    return top > -1e8 ? top : 0.0;
  };
  Pose base = start;
  int scans = 0;
  for (double t = t0 + period;; t += period) {
    const Vec2 xy = start.position.head<2>() + speed * (t - t0) * dir;
    if (xy.x() > goal_x) break;
    base.position = Vec3(xy.x(), xy.y(), ground(xy) + stand_height);
    pipe.scan(m, d, base, t);
    ++scans;
  }
  return scans;
}

TerrainMap course_map(const OccupancyMap& occ, TerrainMapParams p, double x0, double x1, double y0,
                      double y1) {
  p.length = std::max(p.length, x1 - x0);
  p.width = std::max(p.width, y1 - y0);
  TerrainMap map(p);
  map.shift_to(map.index_of(x0), map.index_of(y0));
  map.recompute_all(occ);
  return map;
}

}  // namespace quadstep::mapping
