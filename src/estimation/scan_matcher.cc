#include "quadstep/estimation/scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadstep::estimation {

ScanMatcherParams ScanMatcherParams::from_config(const Config& cfg) {
  ScanMatcherParams p;
  const std::string k = "estimation.scan_correction.";
  p.enabled = cfg.get<bool>(k + "enabled");
  p.max_points = static_cast<int>(cfg.get_int_in(k + "max_points", 10, 1000000));
  p.min_points = static_cast<int>(cfg.get_int_in(k + "min_points", 3, p.max_points));
  p.max_residual = cfg.get_in(k + "max_residual", 1e-4, 1.0);
  p.min_normal_z = cfg.get_in(k + "min_normal_z", 0.0, 1.0);
  p.point_sigma = cfg.get_in(k + "point_sigma", 1e-5, 1.0);
  p.max_correction = cfg.get_in(k + "max_correction", 1e-4, 1.0);
  p.min_sigma = cfg.get_in(k + "min_sigma", 0.0, 1.0);
  p.ref_cell = cfg.get_in(k + "ref_cell", 0.001, 1.0);
  p.ref_points = static_cast<int>(cfg.get_int_in(k + "ref_points", 1, 100000));
  p.ref_spread = cfg.get_in(k + "ref_spread", 0.0, 1.0);
  p.ref_size = static_cast<int>(cfg.get_int_in(k + "ref_size", 16, 8192));
  p.max_range = cfg.get_in(k + "max_range", 0.01, 100.0);
  return p;
}

ScanMatcher::ScanMatcher(const ScanMatcherParams& params)
    : p_(params), ref_(static_cast<size_t>(params.ref_size) * params.ref_size) {
  for (Cell& c : ref_) c.ix = c.iy = std::numeric_limits<long>::min();
}

namespace {
long cell_index(double v, double cell) { return static_cast<long>(std::floor(v / cell)); }
size_t slot(long ix, long iy, int size) {
  const long m = size;
  return static_cast<size_t>(((ix % m) + m) % m) * static_cast<size_t>(size) +
         static_cast<size_t>(((iy % m) + m) % m);
}
}  // namespace

const ScanMatcher::Cell* ScanMatcher::frozen(double x, double y) const {
  const long ix = cell_index(x, p_.ref_cell), iy = cell_index(y, p_.ref_cell);
  const Cell& c = ref_[slot(ix, iy, p_.ref_size)];
  if (c.ix != ix || c.iy != iy || c.n < p_.ref_points) return nullptr;
  return &c;
}

void ScanMatcher::add_to_reference(const std::vector<Vec3>& points, const Vec3& origin) {
  const double r2 = p_.max_range * p_.max_range;
  for (const Vec3& p : points) {
    if (!p.allFinite() || (p - origin).squaredNorm() > r2) continue;
    const long ix = cell_index(p.x(), p_.ref_cell), iy = cell_index(p.y(), p_.ref_cell);
    Cell& c = ref_[slot(ix, iy, p_.ref_size)];
    if (c.ix != ix || c.iy != iy) c = Cell{ix, iy, 0, 0.0, 0.0};
    if (c.n >= p_.ref_points) continue;  // frozen
    ++c.n;
    c.sum += p.z();
    c.sum_sq += p.z() * p.z();
  }
}

ScanMatch ScanMatcher::match(const std::vector<Vec3>& points, const Vec3& origin, const Vec3& base,
                             const terrain::TerrainModel& map) const {
  const double r2 = p_.max_range * p_.max_range;
  ScanMatch out;
  if (points.empty()) return out;
  const size_t stride = std::max<size_t>(1, points.size() / static_cast<size_t>(p_.max_points));
  // The residuals of the matched points: their mean is the height correction.
  double sum = 0.0, sq = 0.0;
  int n = 0;
  for (size_t i = 0; i < points.size(); i += stride) {
    const Vec3& p = points[i];
    if ((p - origin).squaredNorm() > r2) continue;
    const Cell* c = frozen(p.x(), p.y());
    if (!c) continue;
    const double mean = c->sum / c->n;
    const double spread = std::sqrt(std::max(0.0, c->sum_sq / c->n - mean * mean));
    if (spread > p_.ref_spread) continue;
    if (!map.known(p.x(), p.y()) || map.normal(p.x(), p.y()).z() < p_.min_normal_z) continue;
    const double r = p.z() - mean;
    if (!(std::abs(r) <= p_.max_residual)) continue;
    sum += r;
    sq += r * r;
    ++n;
  }
  out.points = n;
  if (n < p_.min_points) return out;
  out.residual_rms = std::sqrt(sq / n);
  // The base is −mean(r) higher than estimated; the mean's variance σ²/n, at least min_sigma².
  const double dz = -sum / n;
  if (!std::isfinite(dz) || std::abs(dz) > p_.max_correction) return out;
  out.dz = dz;
  out.variance = std::max(p_.point_sigma * p_.point_sigma / n, p_.min_sigma * p_.min_sigma);
  out.ok = true;
  return out;
}

}  // namespace quadstep::estimation
