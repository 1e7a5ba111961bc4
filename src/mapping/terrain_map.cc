#include "quadstep/mapping/terrain_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "quadstep/core/error.h"

namespace quadstep::mapping {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

const char* layer_name(Layer l) {
  static constexpr const char* kNames[kNumLayers] = {"height",
                                                     "normal_x",
                                                     "normal_y",
                                                     "normal_z",
                                                     "curvature",
                                                     "slope",
                                                     "height_deviation",
                                                     "cost_height_deviation",
                                                     "cost_slope",
                                                     "cost_curvature",
                                                     "cost"};
  return kNames[static_cast<int>(l)];
}

TerrainMapParams TerrainMapParams::from_config(const Config& cfg) {
  TerrainMapParams p;
  const std::string s = "mapping.terrain.";
  p.resolution = cfg.get_positive(s + "resolution");
  p.length = cfg.get_positive(s + "length");
  p.width = cfg.get_positive(s + "width");
  p.behind = cfg.get<double>(s + "behind");
  p.pca_radius = cfg.get<int>(s + "pca_radius");
  p.min_pca_points = cfg.get<int>(s + "min_pca_points");
  p.planar_curvature = cfg.get<double>(s + "planar_curvature");
  p.min_support = cfg.get<int>(s + "min_support");
  p.top_hit_ratio = cfg.get<double>(s + "top_hit_ratio");
  auto& c = p.cost;
  const std::string f = s + "features.";
  c.height_deviation.cost = {cfg.get<double>(f + "height_deviation.flat"),
                             cfg.get<double>(f + "height_deviation.max"),
                             cfg.get_positive(f + "height_deviation.max_cost")};
  c.height_deviation.window_half = cfg.get_positive(f + "height_deviation.window_half");
  c.height_deviation.resolution = cfg.get_positive(f + "height_deviation.window_resolution");
  c.height_deviation.min_allowed_height = cfg.get<double>(f + "height_deviation.min_allowed_height",
                                                          -std::numeric_limits<double>::infinity());
  c.w_height_deviation = cfg.get<double>(f + "height_deviation.weight");
  c.slope = {cfg.get<double>(f + "slope.flat_deg") * kDeg,
             cfg.get<double>(f + "slope.max_deg") * kDeg, cfg.get_positive(f + "slope.max_cost")};
  c.w_slope = cfg.get<double>(f + "slope.weight");
  c.curvature = {cfg.get<double>(f + "curvature.flat"), cfg.get<double>(f + "curvature.max"),
                 cfg.get_positive(f + "curvature.max_cost")};
  c.w_curvature = cfg.get<double>(f + "curvature.weight");
  c.drop_height = cfg.get_positive(f + "drop.height");
  c.drop_window = cfg.get<double>(f + "drop.window");
  c.drop_lowest_voxel = cfg.get<bool>(f + "drop.lowest_voxel");
  c.shadow_window = cfg.get<double>(f + "drop.shadow_window");
  c.shadow_depth = cfg.get<double>(f + "drop.shadow_depth");
  const std::string file = cfg.file_of(s + "resolution");
  for (const auto* fp : {&c.height_deviation.cost, &c.slope, &c.curvature})
    if (!(fp->flat >= 0 && fp->max > fp->flat))
      throw_input_error(file, 0, f, "every feature needs 0 <= flat < max");
  if (c.w_height_deviation < 0 || c.w_slope < 0 || c.w_curvature < 0)
    throw_input_error(file, 0, f, "weights must be >= 0");
  if (p.pca_radius < 1 || p.pca_radius > 4)
    throw_input_error(file, 0, s + "pca_radius", "must lie in [1, 4]");
  if (p.min_pca_points < 3) throw_input_error(file, 0, s + "min_pca_points", "must be >= 3");
  if (p.min_support < 0) throw_input_error(file, 0, s + "min_support", "must be >= 0");
  if (!(p.top_hit_ratio >= 0 && p.top_hit_ratio <= 1))
    throw_input_error(file, 0, s + "top_hit_ratio", "must lie in [0, 1]");
  if (p.behind < 0 || p.behind > p.length)
    throw_input_error(file, 0, s + "behind", "must lie in [0, length]");
  if (c.drop_window < 0) throw_input_error(file, 0, f + "drop.window", "must be >= 0");
  if (!(c.shadow_window >= 0 && c.shadow_window <= c.drop_window))
    throw_input_error(file, 0, f + "drop.shadow_window", "must lie in [0, drop.window]");
  if (!(c.shadow_depth >= 0)) throw_input_error(file, 0, f + "drop.shadow_depth", "must be >= 0");
  return p;
}

TerrainMap::TerrainMap(const TerrainMapParams& p)
    : p_(p),
      res_(p.resolution),
      nx_(std::max(1, static_cast<int>(std::lround(p.length / p.resolution)))),
      ny_(std::max(1, static_cast<int>(std::lround(p.width / p.resolution)))) {
  const size_t n = static_cast<size_t>(nx_) * ny_;
  for (auto& l : layers_) l.assign(n, kNaN);
  cells_.assign(n, CellVoxels{});
  const auto& hd = p_.cost.height_deviation;
  hd_step_ = std::max(1, static_cast<int>(std::lround(hd.resolution / res_)));
  hd_radius_ = static_cast<int>(std::lround(hd.window_half / res_)) / hd_step_ * hd_step_;
  drop_radius_ = static_cast<int>(std::lround(p_.cost.drop_window / res_));
  shadow_radius_ = static_cast<int>(std::lround(p_.cost.shadow_window / res_));
  for (auto* v : {&dirty_, &pending_, &stage_a_, &stage_b_}) v->reserve(n);
  mark_a_.assign(n, 0);
  mark_b_.assign(n, 0);
  mark_pending_.assign(n, 0);
  const int w = 2 * hd_radius_ / hd_step_ + 1;
  window_.reserve(static_cast<size_t>(w) * w);
}

void TerrainMap::clear_cell(size_t s) {
  for (auto& l : layers_) l[s] = kNaN;
  cells_[s].count = 0;
  cells_[s].top = cells_[s].low = -1;
  cells_[s].pass_kz = OccupancyMap::kNoPass;
}

Eigen::Vector2i TerrainMap::move_to(double x, double y) {
  return shift_to(index_of(x - p_.behind), index_of(y - p_.width / 2));
}

Eigen::Vector2i TerrainMap::shift_to(int nox, int noy) {
  auto reset_all = [&] {
    ox_ = nox;
    oy_ = noy;
    bx_ = by_ = 0;
    pending_.clear();
    for (int iy = oy_; iy < oy_ + ny_; ++iy)
      for (int ix = ox_; ix < ox_ + nx_; ++ix) {
        const size_t s = storage(ix, iy);
        clear_cell(s);
        mark_pending_[s] = 1;
        pending_.emplace_back(ix, iy);
      }
  };
  if (!placed_) {
    placed_ = true;
    reset_all();
    return {0, 0};
  }
  const int dx = nox - ox_, dy = noy - oy_;
  if (dx == 0 && dy == 0) return {0, 0};
  if (std::abs(dx) >= nx_ || std::abs(dy) >= ny_) {
    reset_all();
    return {dx, dy};
  }
  auto enter = [&](int ix, int iy) {
    const size_t s = storage(ix, iy);
    clear_cell(s);
    if (!mark_pending_[s]) {
      mark_pending_[s] = 1;
      pending_.emplace_back(ix, iy);
    }
  };
  // Along one axis (x, then y): the lines that leave hand their storage to the ones that enter;
  // moves the origin and the buffer's start by d and returns the entering lines [a, b).
  auto shift_axis = [](int d, int& origin, int& start, int n) {
    origin += d;
    start = ((start + d) % n + n) % n;
    return std::pair{d > 0 ? origin + n - d : origin, d > 0 ? origin + n : origin - d};
  };
  if (dx != 0) {
    const auto [a, b] = shift_axis(dx, ox_, bx_, nx_);
    for (int ix = a; ix < b; ++ix)
      for (int iy = oy_; iy < oy_ + ny_; ++iy) enter(ix, iy);
  }
  if (dy != 0) {
    const auto [a, b] = shift_axis(dy, oy_, by_, ny_);
    for (int iy = a; iy < b; ++iy)
      for (int ix = ox_; ix < ox_ + nx_; ++ix) enter(ix, iy);
  }
  return {dx, dy};
}

template <typename F>
void TerrainMap::for_each_near(int ix, int iy, int r, F&& f) const {
  for (int dy = -r; dy <= r; ++dy) {
    const int y = iy + dy;
    if (y < oy_ || y >= oy_ + ny_) continue;
    for (int dx = -r; dx <= r; ++dx) {
      const int x = ix + dx;
      if (x < ox_ || x >= ox_ + nx_) continue;
      f(x, y, dx, dy);
    }
  }
}

void TerrainMap::load_column(const OccupancyMap& map, int ix, int iy) {
  CellVoxels& c = cells_[storage(ix, iy)];
  c.count = 0;
  c.top = c.low = -1;
  c.pass_kz = OccupancyMap::kNoPass;
  const OccupancyMap::Column* col = map.column(ix, iy);
  if (col == nullptr) return;
  c.pass_kz = col->pass_kz;
  for (int i = 0; i < col->count && c.count < kCellVoxels; ++i) {
    const OccupancyMap::Voxel& v = col->v[i];
    if (!map.confirmed(v)) continue;
    const Vec3 m = v.mean(map.resolution(), ix, iy);
    c.kz[c.count] = v.kz;
    c.hits[c.count] = v.hits;
    c.n[c.count] = v.n;
    c.p[c.count][0] = static_cast<float>(m.x());
    c.p[c.count][1] = static_cast<float>(m.y());
    c.p[c.count][2] = static_cast<float>(m.z());
    ++c.count;
  }
}

int TerrainMap::support(int ix, int iy, int kz, int enough) const {
  // Occupied voxels within ±pca_radius keys of (ix, iy, kz), the voxel itself excluded; stops
  // counting at `enough`.
  const int r = p_.pca_radius;
  int n = -1;
  for (int dy = -r; dy <= r && n < enough; ++dy) {
    const int y = iy + dy;
    if (y < oy_ || y >= oy_ + ny_) continue;
    for (int dx = -r; dx <= r && n < enough; ++dx) {
      const int x = ix + dx;
      if (x < ox_ || x >= ox_ + nx_) continue;
      const CellVoxels& nb = cells_[storage(x, y)];
      for (int i = 0; i < nb.count; ++i) {
        const int dz = nb.kz[i] - kz;
        if (dz > r) continue;
        if (dz < -r) break;  // sorted highest first
        ++n;
      }
    }
  }
  return n;
}

void TerrainMap::find_surface(int ix, int iy) {
  // The column's surface: the highest voxel with support whose hits are not a tail of the
  // voxels just below it, and the lowest supported voxel (the drop test's second level).
  CellVoxels& c = cells_[storage(ix, iy)];
  c.top = c.low = -1;
  const int need = p_.min_support;
  for (int i = 0; i < c.count && c.top < 0; ++i) {
    int below = 0;
    for (int j = i + 1; j < c.count && c.kz[j] >= c.kz[i] - 2; ++j)
      below = std::max<int>(below, c.hits[j]);
    if (c.hits[i] < p_.top_hit_ratio * below) continue;
    if (need > 0 && support(ix, iy, c.kz[i], need) < need) continue;
    c.top = static_cast<int8_t>(i);
  }
  if (c.top < 0) return;
  for (int i = c.count - 1; i >= c.top && c.low < 0; --i)
    if (need == 0 || i == c.top || support(ix, iy, c.kz[i], need) >= need)
      c.low = static_cast<int8_t>(i);
}

void TerrainMap::compute_pca(int ix, int iy) {
  const size_t s = storage(ix, iy);
  find_surface(ix, iy);
  const CellVoxels& c = cells_[s];
  auto unknown_normal = [&] {
    ref(Layer::kNormalX, s) = ref(Layer::kNormalY, s) = ref(Layer::kNormalZ, s) = kNaN;
    ref(Layer::kCurvature, s) = ref(Layer::kSlope, s) = kNaN;
  };
  if (c.top < 0) {
    ref(Layer::kHeight, s) = kNaN;
    unknown_normal();
    return;
  }
  // Neighbourhood (Sec. III-A): occupied voxels within ±r keys of the top voxel, as mean points
  // relative to the top voxel's (numerically benign sums).
  const int r = p_.pca_radius;
  const int kz0 = c.kz[c.top];
  const Vec3 p0(c.p[c.top][0], c.p[c.top][1], c.p[c.top][2]);
  // The surface's mean z: the points of the top voxel and of the one right below it, weighted by
  // their counts. A surface near a voxel boundary splits its noisy points between the two, and
  // the top voxel alone holds the upper half (with σ = 1 cm, 2.4 cm high on gap25's floor).
  double surface_z = p0.z();
  if (const int b = c.top + 1; b < c.count && c.kz[b] == kz0 - 1 && c.n[c.top] + c.n[b] > 0)
    surface_z =
        (c.n[c.top] * p0.z() + c.n[b] * static_cast<double>(c.p[b][2])) / (c.n[c.top] + c.n[b]);
  Vec3 sum = Vec3::Zero();
  Mat3 sq = Mat3::Zero();
  int n = 0;
  for_each_near(ix, iy, r, [&](int x, int y, int, int) {
    const CellVoxels& nb = cells_[storage(x, y)];
    for (int i = 0; i < nb.count; ++i) {
      const int dz = nb.kz[i] - kz0;
      if (dz > r) continue;
      if (dz < -r) break;  // sorted highest first
      const Vec3 q = Vec3(nb.p[i][0], nb.p[i][1], nb.p[i][2]) - p0;
      sum += q;
      sq += q * q.transpose();
      ++n;
    }
  });
  if (n < p_.min_pca_points) {
    ref(Layer::kHeight, s) = static_cast<float>(surface_z);
    unknown_normal();
    return;
  }
  const Vec3 mu = sum / n;
  const Mat3 cov = sq / n - mu * mu.transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(cov);
  const Vec3 lam = es.eigenvalues().cwiseMax(0.0);  // ascending
  Vec3 nrm = es.eigenvectors().col(0).normalized();
  if (nrm.z() < 0) nrm = -nrm;
  const double total = lam.sum();
  const double sigma = total > 0 ? lam[0] / total : 0.0;  // eq. (1)
  ref(Layer::kNormalX, s) = static_cast<float>(nrm.x());
  ref(Layer::kNormalY, s) = static_cast<float>(nrm.y());
  ref(Layer::kNormalZ, s) = static_cast<float>(nrm.z());
  ref(Layer::kCurvature, s) = static_cast<float>(sigma);
  ref(Layer::kSlope, s) = static_cast<float>(std::acos(std::clamp(nrm.z(), -1.0, 1.0)));
  // Height: on a planar patch the fitted plane at the cell centre (sub-voxel, and free of the
  // in-column offset on slopes); elsewhere (edges) the surface's mean z.
  double h = surface_z;
  if (sigma < p_.planar_curvature && nrm.z() > 0.3) {
    const Vec3 m = p0 + mu;
    const Vec2 cc = cell_center(ix, iy);
    h = m.z() - (nrm.x() * (cc.x() - m.x()) + nrm.y() * (cc.y() - m.y())) / nrm.z();
  }
  ref(Layer::kHeight, s) = static_cast<float>(h);
}

void TerrainMap::compute_cost(int ix, int iy) {
  const size_t s = storage(ix, iy);
  const float h = get(Layer::kHeight, s);
  if (!std::isfinite(h)) {
    for (Layer l : {Layer::kHeightDeviation, Layer::kCostHeightDeviation, Layer::kCostSlope,
                    Layer::kCostCurvature, Layer::kCost})
      ref(l, s) = kNaN;
    return;
  }
  const auto& cp = p_.cost;
  // Height-deviation window (Table I feature), the drop (with each column's lowest voxel) and
  // the shadow tests in one pass. A shadow: an unknown column crossed by a ray at least
  // shadow_depth below h (the top of the crossed voxel, the highest point the ray may have
  // passed at).
  window_.clear();
  float lo = h, hi = h;
  bool shadow = false;
  const float shadow_top = h - static_cast<float>(cp.shadow_depth);
  const int r = std::max(hd_radius_, drop_radius_);
  for_each_near(ix, iy, r, [&](int x, int y, int dx, int dy) {
    const float v = get(Layer::kHeight, storage(x, y));
    if (!std::isfinite(v)) {
      const int16_t pass = cells_[storage(x, y)].pass_kz;
      if (pass != OccupancyMap::kNoPass && std::abs(dx) <= shadow_radius_ &&
          std::abs(dy) <= shadow_radius_ && static_cast<float>((pass + 1) * res_) <= shadow_top)
        shadow = true;
      return;
    }
    if (std::abs(dx) <= drop_radius_ && std::abs(dy) <= drop_radius_) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      // The column's lowest surface too (highest first: the last voxel's mean z).
      const CellVoxels& nb = cells_[storage(x, y)];
      if (cp.drop_lowest_voxel && nb.low >= 0) lo = std::min(lo, nb.p[nb.low][2]);
    }
    if (std::abs(dx) <= hd_radius_ && std::abs(dy) <= hd_radius_ && dx % hd_step_ == 0 &&
        dy % hd_step_ == 0)
      window_.push_back(v);
  });
  const double dev = terrain::height_deviation(std::span<const float>(window_));
  const double t_hd = terrain::height_deviation_cell_cost(h, dev, cp.height_deviation);
  const double t_slope = terrain::slope_cost(get(Layer::kSlope, s), cp.slope);
  const double t_curv = terrain::feature_cost(get(Layer::kCurvature, s), cp.curvature);
  // T = w^T T (Sec. III-A), each feature cost normalized by its T_max, clipped to [0, 1].
  double total = cp.w_height_deviation * t_hd / cp.height_deviation.cost.max_cost +
                 cp.w_slope * t_slope / cp.slope.max_cost +
                 cp.w_curvature * t_curv / cp.curvature.max_cost;
  const bool forbidden = h < cp.height_deviation.min_allowed_height ||
                         terrain::drop_rule_holds(h, lo, hi, cp.drop_height) || shadow;
  if (forbidden) total = 1.0;
  ref(Layer::kHeightDeviation, s) = static_cast<float>(dev);
  ref(Layer::kCostHeightDeviation, s) = static_cast<float>(t_hd);
  ref(Layer::kCostSlope, s) = static_cast<float>(t_slope);
  ref(Layer::kCostCurvature, s) = static_cast<float>(t_curv);
  ref(Layer::kCost, s) = static_cast<float>(std::clamp(total, 0.0, 1.0));
}

void TerrainMap::recompute(std::span<const Eigen::Vector2i> dirty) {
  if (++epoch_ == 0) {
    std::fill(mark_a_.begin(), mark_a_.end(), 0);
    std::fill(mark_b_.begin(), mark_b_.end(), 0);
    epoch_ = 1;
  }
  stage_a_.clear();
  stage_b_.clear();
  // Stage A: a changed column changes the PCA features (and so the height) of every cell whose
  // neighbourhood holds it. Stage B: a changed height changes the height deviation, the drop
  // test and so the cost within their windows.
  const int ra = p_.pca_radius, rb = p_.pca_radius + std::max(hd_radius_, drop_radius_);
  for (const auto& d : dirty) {
    for_each_near(d.x(), d.y(), rb, [&](int x, int y, int dx, int dy) {
      const size_t s = storage(x, y);
      if (std::abs(dx) <= ra && std::abs(dy) <= ra && mark_a_[s] != epoch_) {
        mark_a_[s] = epoch_;
        stage_a_.emplace_back(x, y);
      }
      if (mark_b_[s] != epoch_) {
        mark_b_[s] = epoch_;
        stage_b_.emplace_back(x, y);
      }
    });
  }
  for (const auto& a : stage_a_) compute_pca(a.x(), a.y());
  for (const auto& b : stage_b_) compute_cost(b.x(), b.y());
  last_pca_ = static_cast<int>(stage_a_.size());
  last_cost_ = static_cast<int>(stage_b_.size());
}

void TerrainMap::recompute_area() {
  for (int iy = oy_; iy < oy_ + ny_; ++iy)
    for (int ix = ox_; ix < ox_ + nx_; ++ix) compute_pca(ix, iy);
  for (int iy = oy_; iy < oy_ + ny_; ++iy)
    for (int ix = ox_; ix < ox_ + nx_; ++ix) compute_cost(ix, iy);
  last_pca_ = last_cost_ = nx_ * ny_;
}

void TerrainMap::update(OccupancyMap& map) {
  dirty_.clear();
  for (const auto& c : pending_) {
    if (!contains(c.x(), c.y())) continue;
    const size_t s = storage(c.x(), c.y());
    if (!mark_pending_[s]) continue;
    mark_pending_[s] = 0;
    load_column(map, c.x(), c.y());
    if (cells_[s].count > 0 || cells_[s].pass_kz != OccupancyMap::kNoPass) dirty_.push_back(c);
  }
  pending_.clear();
  for (uint32_t key : map.changed_columns()) {
    const int ix = OccupancyMap::column_ix(key), iy = OccupancyMap::column_iy(key);
    if (!contains(ix, iy)) continue;
    load_column(map, ix, iy);
    dirty_.emplace_back(ix, iy);
  }
  map.clear_changes();
  recompute(dirty_);
}

void TerrainMap::recompute_all(const OccupancyMap& map) {
  for (int iy = oy_; iy < oy_ + ny_; ++iy)
    for (int ix = ox_; ix < ox_ + nx_; ++ix) {
      load_column(map, ix, iy);
      mark_pending_[storage(ix, iy)] = 0;
    }
  pending_.clear();
  recompute_area();
}

void TerrainMap::fill_from_model(const terrain::TerrainModel& model) {
  // Exact heights at the cell centres first (kept in the height layer until the PCA pass).
  for (int iy = oy_; iy < oy_ + ny_; ++iy)
    for (int ix = ox_; ix < ox_ + nx_; ++ix) {
      const Vec2 c = cell_center(ix, iy);
      const double h = model.height(c.x(), c.y());
      ref(Layer::kHeight, storage(ix, iy)) = std::isfinite(h) ? static_cast<float>(h) : kNaN;
    }
  // Synthetic columns: the surface voxel at the exact height, and a riser down to the lowest
  // known 4-neighbour, as the sensor would see the face of a step.
  for (int iy = oy_; iy < oy_ + ny_; ++iy)
    for (int ix = ox_; ix < ox_ + nx_; ++ix) {
      const size_t s = storage(ix, iy);
      CellVoxels& c = cells_[s];
      mark_pending_[s] = 0;
      c.count = 0;
      const float h = get(Layer::kHeight, s);
      if (!std::isfinite(h)) continue;
      float low = h;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        if (!contains(ix + dx, iy + dy)) continue;
        const float v = get(Layer::kHeight, storage(ix + dx, iy + dy));
        if (std::isfinite(v)) low = std::min(low, v);
      }
      const Vec2 cc = cell_center(ix, iy);
      const int top = index_of(h);
      const int bottom = h - low > res_ ? index_of(low) : top;
      for (int kz = top; kz >= bottom && c.count < kCellVoxels; --kz) {
        const float z = kz == top ? h : std::clamp(static_cast<float>((kz + 0.5) * res_), low, h);
        c.kz[c.count] = static_cast<int16_t>(kz);
        c.hits[c.count] = UINT16_MAX;
        c.n[c.count] = kz == top ? 1 : 0;  // the riser's voxels do not move the surface
        c.p[c.count][0] = static_cast<float>(cc.x());
        c.p[c.count][1] = static_cast<float>(cc.y());
        c.p[c.count][2] = z;
        ++c.count;
      }
    }
  pending_.clear();
  recompute_area();
}

float TerrainMap::at(Layer l, int ix, int iy) const {
  if (!contains(ix, iy)) return kNaN;
  return get(l, storage(ix, iy));
}

float TerrainMap::interpolate(Layer l, double x, double y) const {
  // Bilinear between the four cell centres around (x, y) where all four are known (smooth on
  // slopes, as TerrainSpec's cost); the nearest cell otherwise (edges, the rim of the seen area).
  // The cell under (x, y): NaN if it is unknown or outside.
  const double qx = x / res_, qy = y / res_;
  const int cx = static_cast<int>(std::floor(qx)), cy = static_cast<int>(std::floor(qy));
  if (!contains(cx, cy)) return kNaN;
  const float* layer = layers_[static_cast<int>(l)].data();
  const float vc = layer[storage(cx, cy)];
  if (!std::isfinite(vc)) return kNaN;
  // The four cell centres around it; one storage computation when all four are in the area.
  const double fx = qx - 0.5, fy = qy - 0.5;
  const int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  float v00, v10, v01, v11;
  if (ix >= ox_ && ix + 1 < ox_ + nx_ && iy >= oy_ && iy + 1 < oy_ + ny_) {
    // Storage column and row of (ix, iy) and of their successors (the buffer wraps).
    int sx = (ix - ox_) + bx_, sy = (iy - oy_) + by_;
    if (sx >= nx_) sx -= nx_;
    if (sy >= ny_) sy -= ny_;
    const int sx1 = sx + 1 == nx_ ? 0 : sx + 1, sy1 = sy + 1 == ny_ ? 0 : sy + 1;
    const float* row0 = layer + static_cast<size_t>(sy) * nx_;
    const float* row1 = layer + static_cast<size_t>(sy1) * nx_;
    v00 = row0[sx];
    v10 = row0[sx1];
    v01 = row1[sx];
    v11 = row1[sx1];
  } else {
    v00 = at(l, ix, iy);
    v10 = at(l, ix + 1, iy);
    v01 = at(l, ix, iy + 1);
    v11 = at(l, ix + 1, iy + 1);
  }
  if (!(std::isfinite(v00) && std::isfinite(v10) && std::isfinite(v01) && std::isfinite(v11)))
    return vc;
  const double tx = fx - ix, ty = fy - iy;
  return static_cast<float>((1 - ty) * ((1 - tx) * v00 + tx * v10) +
                            ty * ((1 - tx) * v01 + tx * v11));
}

void TerrainMap::export_layer(Layer l, std::vector<float>& out) const {
  out.resize(static_cast<size_t>(nx_) * ny_);
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix)
      out[static_cast<size_t>(iy) * nx_ + ix] = get(l, storage(ox_ + ix, oy_ + iy));
}

double TerrainMap::height(double x, double y) const {
  // Known means the cell itself was seen; its value may blend in the neighbours.
  return interpolate(Layer::kHeight, x, y);
}

Vec3 TerrainMap::normal(double x, double y) const {
  const int ix = index_of(x), iy = index_of(y);
  const float nz = at(Layer::kNormalZ, ix, iy);
  if (!std::isfinite(nz)) return Vec3::UnitZ();
  return Vec3(at(Layer::kNormalX, ix, iy), at(Layer::kNormalY, ix, iy), nz);
}

double TerrainMap::cost(double x, double y) const {
  const float c = interpolate(Layer::kCost, x, y);
  return std::isfinite(c) ? c : 1.0;
}

bool TerrainMap::known(double x, double y) const {
  return std::isfinite(value(Layer::kHeight, x, y));
}

MapAccuracy height_errors(std::vector<double> err, double tol) {
  MapAccuracy a;
  a.seen = static_cast<int>(err.size());
  if (err.empty()) return a;
  a.within_tol =
      static_cast<int>(std::count_if(err.begin(), err.end(), [tol](double e) { return e <= tol; }));
  a.fraction = static_cast<double>(a.within_tol) / a.seen;
  std::sort(err.begin(), err.end());
  a.median_error = err[err.size() / 2];
  a.p95_error = err[std::min(err.size() - 1, static_cast<size_t>(0.95 * err.size()))];
  return a;
}

MapAccuracy height_accuracy(const TerrainMap& sensed, const terrain::TerrainModel& exact,
                            double tol) {
  std::vector<double> err;
  for (int iy = sensed.origin_iy(); iy < sensed.origin_iy() + sensed.ny(); ++iy)
    for (int ix = sensed.origin_ix(); ix < sensed.origin_ix() + sensed.nx(); ++ix) {
      const float h = sensed.at(Layer::kHeight, ix, iy);
      if (!std::isfinite(h)) continue;
      const Vec2 c = sensed.cell_center(ix, iy);
      const double e = exact.height(c.x(), c.y());
      if (!std::isfinite(e)) continue;
      err.push_back(std::abs(h - e));
    }
  return height_errors(std::move(err), tol);
}

}  // namespace quadstep::mapping
