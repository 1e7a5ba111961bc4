#pragma once
// The decoupled planner's body-state graph (paper Sec. II-A; refs [1, 2]; the authors'
// LatticeBasedBodyAdjacency): states (x, y, yaw) on a lattice, numbered densely as the search
// discovers them, successors from the motion primitives, an edge cost from the terrain under the
// four legs' foothold windows and two body features, an admissible heuristic (or the authors'),
// and a goal region. An optim::SearchProblem for optim::AraStar.
//
// Constant parameters, preallocated workspace: the terrain is sampled into a lazily filled raster
// (one TerrainModel query per cell), a leg window's cost is computed once per foot cell and yaw
// bucket and a state's stance cost once when it is first reached (both cached), and the window
// buffers are sized at construction.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "quadstep/optim/ara_star.h"
#include "quadstep/planners/decoupled/params.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::planners::decoupled {

// A body pose in the plane (the base; world frame).
struct Pose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

// Cost, height and whether known, of the terrain on a grid of `resolution`, each cell queried
// from the TerrainModel the first time it is read, at the cell's centre: offset() + k · resolution,
// the terrain's own cell centres where its grid has this spacing (TerrainModel::grid: a sensed
// map's centres are half a cell off the exact terrain's), multiples of the resolution otherwise.
// Outside the box given to reset() every read queries the terrain directly.
class TerrainRaster {
 public:
  TerrainRaster(const terrain::TerrainModel& terrain, double resolution);
  // Covers [x0, x1] × [y0, y1] (allocates; forgets what was read).
  void reset(double x0, double y0, double x1, double y1);
  // Forgets every cell read (the map changed), keeping the box.
  void invalidate();
  struct Sample {
    double cost;    // TerrainModel::cost (1 where unknown)
    double height;  // NaN where unknown
    bool known;
  };
  Sample at(double x, double y);
  const terrain::TerrainModel& terrain() const { return terrain_; }
  double resolution() const { return res_; }
  double offset() const { return off_; }
  // The nearest cell centre to c (either axis).
  double snap(double c) const { return off_ + std::round((c - off_) * inv_res_) * res_; }
  // Mean cost of the known cells in the box, each queried (the authors' heuristic).
  double mean_cost();

 private:
  const terrain::TerrainModel& terrain_;
  double res_, inv_res_, off_;
  int ix0_ = 0, iy0_ = 0, nx_ = 0, ny_ = 0;
  std::vector<float> cost_, height_;
  std::vector<std::uint8_t> state_;  // 0 unread, 1 known, 2 unknown
};

// An open-addressing hash map from a 64-bit key to a value (linear probing, power-of-two
// capacity, grown at half load): the lattice's cell → id index and its leg-window cache are
// looked up ~100 times per expansion, and std::unordered_map's node allocations and pointer
// chasing dominated the search (measured with perf on the flat course).
template <typename V>
class FlatMap {
 public:
  explicit FlatMap(int log2_capacity = 16) { rehash(size_t{1} << log2_capacity); }
  void clear() {
    std::fill(used_.begin(), used_.end(), 0);
    size_ = 0;
  }
  // The value of `key`, inserting `fresh` if absent; `added` says which.
  V& find_or_insert(std::uint64_t key, const V& fresh, bool& added) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    size_t i = slot(key);
    while (used_[i]) {
      if (keys_[i] == key) {
        added = false;
        return values_[i];
      }
      i = (i + 1) & mask_;
    }
    used_[i] = 1;
    keys_[i] = key;
    values_[i] = fresh;
    ++size_;
    added = true;
    return values_[i];
  }
  const V* find(std::uint64_t key) const {
    for (size_t i = slot(key); used_[i]; i = (i + 1) & mask_)
      if (keys_[i] == key) return &values_[i];
    return nullptr;
  }
  size_t size() const { return size_; }

 private:
  size_t slot(std::uint64_t k) const {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return static_cast<size_t>(k) & mask_;
  }
  void rehash(size_t cap) {
    keys_.assign(cap, 0);
    values_.assign(cap, V{});
    used_.assign(cap, 0);
    mask_ = cap - 1;
    size_ = 0;
  }
  void grow() {
    std::vector<std::uint64_t> k = std::move(keys_);
    std::vector<V> v = std::move(values_);
    std::vector<std::uint8_t> u = std::move(used_);
    rehash(2 * k.size());
    bool added;
    for (size_t i = 0; i < k.size(); ++i)
      if (u[i]) find_or_insert(k[i], v[i], added);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<V> values_;
  std::vector<std::uint8_t> used_;
  size_t mask_ = 0, size_ = 0;
};

// The cost of standing at a body pose: terrain under the four foothold windows and the body
// features (the part of an edge cost that depends on the state reached, not on the action).
struct StanceCost {
  double terrain = 0.0;        // mean over the legs of the mean of the k cheapest window cells
  double leg_collision = 0.0;  // [0, 1]
  double orientation = 0.0;    // [0, 1]
  double no_foothold = 0.0;    // legs whose window has no cell below the foothold threshold
  double total = 0.0;          // weighted sum (LatticeParams weights)
  // Per leg: the mean of its window's k cheapest cells (unknown cells at unknown_cost).
  FootArray<double> leg{0.0, 0.0, 0.0, 0.0};
};

class BodyLattice final : public optim::SearchProblem {
 public:
  BodyLattice(const LatticeParams& params, const terrain::TerrainModel& terrain);

  // A new search from `start` to the goal region around `goal`: forgets every state, covers the
  // start-goal box with the raster, returns the start's id (its lattice cell).
  int reset(const Pose& start, const Pose& goal);

  // optim::SearchProblem.
  void successors(int state, std::vector<optim::SearchEdge>& out) override;
  double heuristic(int state) override;
  bool is_goal(int state) override;

  // The pose of a state (its cell's centre), the number of states discovered.
  Pose pose(int state) const;
  int num_states() const { return static_cast<int>(states_.size()); }
  // Edge cost of primitive `a` into pose `to` (what successors() charges; uncached).
  double edge_cost(const Primitive& a, const Pose& to) { return a.cost + stance_cost(to).total; }
  // The stance cost at any pose (uncached).
  StanceCost stance_cost(const Pose& pose);
  // World centre of leg l's foothold window at `pose` (the nominal stance foot).
  Vec2 stance_foot(const Pose& pose, Foot l) const;
  // Least primitive cost per metre and per radian (the admissible heuristic's slopes).
  double cost_per_metre() const { return c_xy_; }
  double cost_per_radian() const { return c_yaw_; }
  const LatticeParams& params() const { return p_; }
  TerrainRaster& raster() { return raster_; }

 private:
  struct Node {
    int ix, iy, iyaw;
    double stance = -1.0;  // cached StanceCost::total, < 0 until computed
  };
  static std::uint64_t key(int ix, int iy, int iyaw);
  int find_or_add(int ix, int iy, int iyaw);
  double stance_total(int state);
  double wrap(double a) const;

  // A primitive's displacement on the lattice from one yaw: cells and yaw steps.
  struct Step {
    int dx = 0, dy = 0, dyaw = 0;
  };

  LatticeParams p_;
  TerrainRaster raster_;
  bool unseen_ground_ = false;  // terrain.unknown_may_be_ground()
  std::vector<Step> steps_;  // [yaw index × primitive]
  int n_yaw_ = 400;
  double c_xy_ = 0.0, c_yaw_ = 0.0;
  // The longest lattice step (m) and turn (rad) of any primitive from any yaw, the least cost.
  double step_max_ = 0.0, turn_max_ = 0.0;
  double cost_min_ = std::numeric_limits<double>::infinity();
  double mean_cost_ = 0.0;  // the authors' heuristic
  Pose goal_;
  std::vector<Node> states_;
  FlatMap<int> index_{14};
  // One leg's window: its terrain cost, ground point and leg-collision potential, cached per
  // foot cell and yaw bucket (LatticeParams::window_yaw_bucket).
  struct LegWindow {
    double cost = 0.0, collision = 0.0;
    Vec3 ground = Vec3::Zero();
    bool known = false;
    bool no_foothold = false;
  };
  LegWindow leg_window(bool left, const Vec2& foot, double yaw);
  // Window and leg-workspace sample offsets (base frame, around the foot), the work buffers.
  std::vector<Vec2> window_left_, window_right_, workspace_;
  FlatMap<LegWindow> leg_cache_{12};
  std::vector<double> window_cost_;
  std::vector<int> order_;
};

}  // namespace quadstep::planners::decoupled
