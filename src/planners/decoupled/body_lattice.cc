#include "quadstep/planners/decoupled/body_lattice.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "planners/decoupled/samples.h"
#include "quadstep/planners/preview/preview_model.h"

namespace quadstep::planners::decoupled {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vec2 side_sign(Foot l) { return {is_front(l) ? 1.0 : -1.0, is_left(l) ? 1.0 : -1.0}; }

// The lattice displacement (cells) of a primitive's world displacement (ex, ey) (m): of the four
// cells around the exact target, the nearest one that moves the body no farther than the
// primitive does (rounding to the nearest cell alone lengthens a 20 cm step at 45° to 22.6 cm,
// and the least cost per metre of the admissible heuristic with it; ours).
void lattice_step(double ex, double ey, double res, int& ix, int& iy) {
  const double tx = ex / res, ty = ey / res;
  const double len2 = tx * tx + ty * ty + 1e-9;
  const int fx = static_cast<int>(std::floor(tx)), fy = static_cast<int>(std::floor(ty));
  double best = std::numeric_limits<double>::infinity();
  ix = 0;
  iy = 0;
  for (int ax = fx; ax <= fx + 1; ++ax)
    for (int ay = fy; ay <= fy + 1; ++ay) {
      if (static_cast<double>(ax) * ax + static_cast<double>(ay) * ay > len2) continue;
      const double d = (ax - tx) * (ax - tx) + (ay - ty) * (ay - ty);
      if (d < best) {
        best = d;
        ix = ax;
        iy = ay;
      }
    }
}

}  // namespace

// ---------------------------------------------------------------- raster

TerrainRaster::TerrainRaster(const terrain::TerrainModel& terrain, double resolution)
    : terrain_(terrain), res_(resolution), inv_res_(1.0 / resolution), off_(0.0) {
  const terrain::TerrainModel::Grid g = terrain.grid();
  if (g.spacing > 0.0 && std::abs(g.spacing - resolution) < 1e-9 * resolution) off_ = g.offset;
}

void TerrainRaster::reset(double x0, double y0, double x1, double y1) {
  ix0_ = static_cast<int>(std::floor((x0 - off_) / res_));
  iy0_ = static_cast<int>(std::floor((y0 - off_) / res_));
  nx_ = static_cast<int>(std::ceil((x1 - off_) / res_)) - ix0_ + 1;
  ny_ = static_cast<int>(std::ceil((y1 - off_) / res_)) - iy0_ + 1;
  const size_t n = static_cast<size_t>(nx_) * ny_;
  cost_.assign(n, 0.0f);
  height_.assign(n, 0.0f);
  state_.assign(n, 0);
}

void TerrainRaster::invalidate() { std::fill(state_.begin(), state_.end(), 0); }

TerrainRaster::Sample TerrainRaster::at(double x, double y) {
  // The nearest cell (floor(· + ½): lround's libm call showed in the search's profile).
  const int ix = static_cast<int>(std::floor((x - off_) * inv_res_ + 0.5)) - ix0_;
  const int iy = static_cast<int>(std::floor((y - off_) * inv_res_ + 0.5)) - iy0_;
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) {
    const bool known = terrain_.known(x, y);
    return {terrain_.cost(x, y), known ? terrain_.height(x, y) : kNaN, known};
  }
  const size_t k = static_cast<size_t>(iy) * nx_ + ix;
  if (state_[k] == 0) {
    // The cell centre, so a cell reads the same whichever window sample hit it first.
    const double cx = (ix + ix0_) * res_ + off_, cy = (iy + iy0_) * res_ + off_;
    const bool known = terrain_.known(cx, cy);
    const double h = known ? terrain_.height(cx, cy) : kNaN;
    cost_[k] = static_cast<float>(terrain_.cost(cx, cy));
    height_[k] = static_cast<float>(std::isfinite(h) ? h : kNaN);
    state_[k] = known && std::isfinite(h) ? 1 : 2;
  }
  return {cost_[k], state_[k] == 1 ? static_cast<double>(height_[k]) : kNaN, state_[k] == 1};
}

double TerrainRaster::mean_cost() {
  double sum = 0.0;
  long n = 0;
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      const Sample s = at((ix + ix0_) * res_ + off_, (iy + iy0_) * res_ + off_);
      if (s.known) {
        sum += s.cost;
        ++n;
      }
    }
  return n > 0 ? sum / n : 1.0;
}

// ---------------------------------------------------------------- lattice

BodyLattice::BodyLattice(const LatticeParams& params, const terrain::TerrainModel& terrain)
    : p_(params), raster_(terrain, params.raster_resolution),
      unseen_ground_(terrain.unknown_may_be_ground()) {
  n_yaw_ = std::max(1, static_cast<int>(std::lround(2.0 * std::numbers::pi / p_.resolution_yaw)));
  // Admissible slopes: every edge costs at least its primitive's cost, and moves the body by its
  // lattice step (never longer than the primitive, lattice_step) and turns it by its rounded yaw
  // steps; the least cost per metre of those steps over every yaw (below) and per radian bounds
  // every path's cost from below: h is admissible and consistent.
  c_xy_ = c_yaw_ = std::numeric_limits<double>::infinity();
  for (const Primitive& a : p_.primitives) {
    const double d = std::hypot(a.dx, a.dy);
    if (d > 0.0) c_xy_ = std::min(c_xy_, a.cost / d);
    cost_min_ = std::min(cost_min_, a.cost);
    const double turn = std::abs(std::lround(a.dyaw / p_.resolution_yaw)) * p_.resolution_yaw;
    if (turn > 0.0) c_yaw_ = std::min(c_yaw_, a.cost / turn);
  }
  if (!std::isfinite(c_xy_)) c_xy_ = 0.0;
  if (!std::isfinite(c_yaw_)) c_yaw_ = 0.0;
  // Every primitive's lattice step from every yaw of the lattice, once (the action in the body
  // frame rotated by the yaw, onto the lattice by lattice_step): successors() only adds them.
  steps_.resize(static_cast<size_t>(n_yaw_) * p_.primitives.size());
  double c_xy_lattice = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n_yaw_; ++k) {
    const double yaw = wrap(k * p_.resolution_yaw), c = std::cos(yaw), s = std::sin(yaw);
    for (size_t j = 0; j < p_.primitives.size(); ++j) {
      const Primitive& a = p_.primitives[j];
      Step& st = steps_[k * p_.primitives.size() + j];
      lattice_step(c * a.dx - s * a.dy, s * a.dx + c * a.dy, p_.resolution_xy, st.dx, st.dy);
      st.dyaw = static_cast<int>(std::lround(a.dyaw / p_.resolution_yaw)) % n_yaw_;
      // The slope from the exact lattice steps (never longer than the primitive): tighter.
      const double d = p_.resolution_xy * std::hypot(st.dx, st.dy);
      if (d > 0.0) c_xy_lattice = std::min(c_xy_lattice, a.cost / d);
      step_max_ = std::max(step_max_, d);
      turn_max_ = std::max(turn_max_, std::abs(st.dyaw) * p_.resolution_yaw);
    }
  }
  if (std::isfinite(c_xy_lattice)) c_xy_ = std::max(c_xy_, c_xy_lattice);
  // Window offsets around the stance foot (the outward side away from the body: +y for the
  // left legs, −y for the right ones) and the leg workspace, in the base frame.
  const auto wx = centred_samples(p_.window_x[0], p_.window_x[1], p_.window_resolution);
  const auto wy = centred_samples(p_.window_y[0], p_.window_y[1], p_.window_resolution);
  const auto lx =
      centred_samples(-p_.leg_workspace.x(), p_.leg_workspace.x(), p_.leg_workspace_resolution);
  const auto ly =
      centred_samples(-p_.leg_workspace.y(), p_.leg_workspace.y(), p_.leg_workspace_resolution);
  for (double x : wx)
    for (double y : wy) {
      window_left_.emplace_back(x, y);
      window_right_.emplace_back(x, -y);
    }
  for (double x : lx)
    for (double y : ly) workspace_.emplace_back(x, y);
  window_cost_.resize(window_left_.size());
  order_.resize(window_left_.size());
  states_.reserve(1 << 12);
}

std::uint64_t BodyLattice::key(int ix, int iy, int iyaw) {
  constexpr std::int64_t kOff = 1 << 20;
  return (static_cast<std::uint64_t>(ix + kOff) << 36) |
         (static_cast<std::uint64_t>(iy + kOff) << 12) | static_cast<std::uint64_t>(iyaw);
}

int BodyLattice::find_or_add(int ix, int iy, int iyaw) {
  bool added = false;
  const int id = index_.find_or_insert(key(ix, iy, iyaw), num_states(), added);
  if (added) states_.push_back({ix, iy, iyaw, -1.0});
  return id;
}

double BodyLattice::wrap(double a) const { return std::remainder(a, 2.0 * std::numbers::pi); }

int BodyLattice::reset(const Pose& start, const Pose& goal) {
  goal_ = goal;
  states_.clear();
  index_.clear();
  leg_cache_.clear();
  const double m = p_.raster_margin;
  raster_.reset(std::min(start.x, goal.x) - m, std::min(start.y, goal.y) - m,
                std::max(start.x, goal.x) + m, std::max(start.y, goal.y) + m);
  if (p_.authors_heuristic) mean_cost_ = raster_.mean_cost();
  int iyaw = static_cast<int>(std::lround(start.yaw / p_.resolution_yaw)) % n_yaw_;
  if (iyaw < 0) iyaw += n_yaw_;
  return find_or_add(static_cast<int>(std::lround(start.x / p_.resolution_xy)),
                     static_cast<int>(std::lround(start.y / p_.resolution_xy)), iyaw);
}

Pose BodyLattice::pose(int state) const {
  const Node& n = states_[state];
  return {n.ix * p_.resolution_xy, n.iy * p_.resolution_xy, wrap(n.iyaw * p_.resolution_yaw)};
}

Vec2 BodyLattice::stance_foot(const Pose& pose, Foot l) const {
  const Vec2 sg = side_sign(l);
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double x = sg.x() * p_.nominal_stance.x(), y = sg.y() * p_.nominal_stance.y();
  return {pose.x + c * x - s * y, pose.y + s * x + c * y};
}

BodyLattice::LegWindow BodyLattice::leg_window(bool left, const Vec2& foot, double yaw) {
  // Keyed by the foot's cell (window resolution) and the yaw bucket: the windows of a left
  // front and a left hind foot on the same cell are the same, and so are those of the many
  // lattice states that put a foot there.
  const int fx = static_cast<int>(std::lround(foot.x() / p_.window_resolution));
  const int fy = static_cast<int>(std::lround(foot.y() / p_.window_resolution));
  int ib = static_cast<int>(std::lround(wrap(yaw) / p_.window_yaw_bucket));
  const std::uint64_t k = (key(fx, fy, ib + 512) << 1) | (left ? 1u : 0u);
  if (const LegWindow* hit = leg_cache_.find(k)) return *hit;
  const double by = ib * p_.window_yaw_bucket;
  const double c = std::cos(by), s = std::sin(by);
  const Vec2 f(fx * p_.window_resolution, fy * p_.window_resolution);
  const auto& win = left ? window_left_ : window_right_;
  const int n = static_cast<int>(win.size());
  // Terrain: the mean of the k cheapest cells of the window (unknown cells at unknown_cost).
  int footholds = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2& o = win[i];
    const TerrainRaster::Sample t =
        raster_.at(f.x() + c * o.x() - s * o.y(), f.y() + s * o.x() + c * o.y());
    window_cost_[i] = t.known ? t.cost : p_.unknown_cost;
    // A foothold may be there: a cheap known cell, or on a sensed map an unknown one (ground not
    // seen yet, priced at unknown_cost above; counting it as no foothold put +10 on every leg
    // beyond the sensor's reach and the search on the sensed stones ran out of its budget). The
    // exact terrain's unknown is outside its extent: no ground.
    footholds += t.known ? t.cost < p_.foothold_threshold : unseen_ground_;
    order_[i] = i;
  }
  const int kk = std::min(p_.cheapest, n);
  std::nth_element(order_.begin(), order_.begin() + (kk - 1), order_.begin() + n,
                   [&](int a, int b) { return window_cost_[a] < window_cost_[b]; });
  double sum = 0.0;
  Vec3 g = Vec3::Zero();
  int known = 0;
  for (int j = 0; j < kk; ++j) {
    const int i = order_[j];
    sum += window_cost_[i];
    const Vec2& o = win[i];
    const double wx = f.x() + c * o.x() - s * o.y(), wy = f.y() + s * o.x() + c * o.y();
    const TerrainRaster::Sample t = raster_.at(wx, wy);
    if (t.known) {
      g += Vec3(wx, wy, t.height);
      ++known;
    }
  }
  LegWindow out;
  out.cost = sum / kk;
  out.no_foothold = footholds == 0;
  // The leg's ground point for the support plane: the cheapest cells' centroid (the foot at
  // height 0 if none is known: a level plane, no orientation cost).
  out.ground = known > 0 ? Vec3(g / known) : Vec3(f.x(), f.y(), 0.0);
  out.known = known > 0;
  // Potential leg collision: (max − mean) height in the leg workspace around the foot.
  double hmax = -std::numeric_limits<double>::infinity(), hsum = 0.0;
  int hn = 0;
  for (const Vec2& o : workspace_) {
    const TerrainRaster::Sample t =
        raster_.at(f.x() + c * o.x() - s * o.y(), f.y() + s * o.x() + c * o.y());
    if (!t.known) continue;
    hmax = std::max(hmax, t.height);
    hsum += t.height;
    ++hn;
  }
  out.collision = hn > 0 ? std::clamp((hmax - hsum / hn - p_.leg_collision_clearance) /
                                          (p_.leg_collision_max - p_.leg_collision_clearance),
                                      0.0, 1.0)
                         : 0.0;
  bool added;
  leg_cache_.find_or_insert(k, out, added);
  return out;
}

StanceCost BodyLattice::stance_cost(const Pose& pose) {
  StanceCost out;
  FootArray<Vec3> ground;
  bool any_unknown = false;
  for (Foot l : kFeet) {
    const LegWindow w = leg_window(is_left(l), stance_foot(pose, l), pose.yaw);
    out.leg[idx(l)] = w.cost;
    out.terrain += 0.25 * w.cost;
    out.leg_collision += 0.25 * w.collision;
    if (w.no_foothold) out.no_foothold += 1.0;
    ground[idx(l)] = w.ground;
    any_unknown = any_unknown || !w.known;
  }
  // Body orientation: the support plane under the four legs against the roll/pitch limits.
  if (!any_unknown) {
    const Vec2 rp = preview::plane_roll_pitch(preview::fit_plane(ground), pose.yaw);
    const double tilt = std::max(std::abs(rp.x()), std::abs(rp.y()));
    out.orientation = std::clamp(
        (tilt - p_.orientation_flat) / (p_.orientation_max - p_.orientation_flat), 0.0, 1.0);
  }
  out.total = p_.terrain_weight * out.terrain + p_.leg_collision_weight * out.leg_collision +
              p_.orientation_weight * out.orientation + p_.no_foothold_cost * out.no_foothold;
  return out;
}

double BodyLattice::stance_total(int state) {
  if (states_[state].stance < 0.0) states_[state].stance = stance_cost(pose(state)).total;
  return states_[state].stance;
}

void BodyLattice::successors(int state, std::vector<optim::SearchEdge>& out) {
  const Node n = states_[state];
  const Step* step = &steps_[static_cast<size_t>(n.iyaw) * p_.primitives.size()];
  for (size_t k = 0; k < p_.primitives.size(); ++k) {
    const Step& d = step[k];
    if (d.dx == 0 && d.dy == 0 && d.dyaw == 0) continue;
    int iyaw = n.iyaw + d.dyaw;
    if (iyaw >= n_yaw_) iyaw -= n_yaw_;
    if (iyaw < 0) iyaw += n_yaw_;
    const int to = find_or_add(n.ix + d.dx, n.iy + d.dy, iyaw);
    out.push_back({to, p_.primitives[k].cost + stance_total(to)});
  }
}

double BodyLattice::heuristic(int state) {
  const Pose q = pose(state);
  const double d = std::hypot(goal_.x - q.x, goal_.y - q.y);
  const double dyaw = std::abs(wrap(goal_.yaw - q.yaw));
  if (p_.authors_heuristic)
    return (p_.authors_xy * d + p_.authors_yaw * dyaw) * p_.authors_uncertainty *
           (mean_cost_ + p_.authors_offset);
  // Distance to the goal region, per metre and per radian at the least primitive cost, and the
  // least number of edges that can cover it (each edge moves at most step_max_ and turns at most
  // turn_max_, and costs at least cost_min_; the goal test is strict, so covering d − tol needs
  // more than (d − tol)/step_max_ of them). Each term is consistent, and so is their maximum; on
  // cheap ground the count is the exact cost, where the slope alone left about one action of
  // slack and a plateau of equal-cost yaws to expand (measured: docs/decoupled-planner.md).
  const double rest_xy = d - p_.goal_xy_tolerance, rest_yaw = dyaw - p_.goal_yaw_tolerance;
  double h = std::max(c_xy_ * std::max(0.0, rest_xy), c_yaw_ * std::max(0.0, rest_yaw));
  if (rest_xy >= 0.0 && step_max_ > 0.0)
    h = std::max(h, cost_min_ * (std::floor(rest_xy / step_max_) + 1.0));
  if (rest_yaw >= 0.0 && turn_max_ > 0.0)
    h = std::max(h, cost_min_ * (std::floor(rest_yaw / turn_max_) + 1.0));
  return h;
}

bool BodyLattice::is_goal(int state) {
  const Pose q = pose(state);
  return std::hypot(goal_.x - q.x, goal_.y - q.y) < p_.goal_xy_tolerance &&
         std::abs(wrap(goal_.yaw - q.yaw)) < p_.goal_yaw_tolerance;
}

}  // namespace quadstep::planners::decoupled
