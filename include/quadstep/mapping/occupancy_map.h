#pragma once
// OccupancyMap: the paper's occupancy map (Sec. III) on OctoMap at 2 cm, plus a column index
// that the terrain map reads (the terrain-server reads the same thing by walking OctoMap keys
// down each column).
//
// Insertion strategy (measured numbers in config/mapping.yaml and bench/mapping_bench.cc):
// OctoMap's insertPointCloud ray-casts every point from the sensor, marking each voxel on the way
// free; at 2 cm and 1 m that is ~50 voxels per ray and about 0.5 s per 19k-point scan here. For a
// terrain map only the occupied surface matters, and free space is only needed to remove stale
// surface (a moved obstacle). So, per scan:
//  1. hits: every point's voxel gets one OctoMap hit per scan (discretized, as
//     insertPointCloud(discretize=true)), and its running mean point is kept in the column index
//     (that mean gives the sub-voxel height, see terrain_map.h);
//  2. clearing: only the last `clear_distance` of each ray before its hit is traversed
//     (OcTree::computeRayKeys), stopping `surface_margin` above the hit so grazing rays do not
//     erode the surface they end on, and only voxels that are currently occupied get an OctoMap
//     miss (unknown space is not carved into OctoMap); each column keeps the lowest voxel such a
//     ray crossed (Column::pass_kz), which the terrain map reads as observed empty space;
//  3. occupied wins over free within one scan (as in insertPointCloud);
//  4. lazy evaluation: updateNode(..., lazy_eval = true); inner nodes are brought up to date only
//     when tree() is asked for (a whole-tree pass).
// Columns whose voxels changed (occupancy flipped, or a mean point moved by more than
// change_tolerance) are listed for the incremental terrain-map update.
#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/mapping/depth_sensor.h"

namespace quadstep::mapping {

struct OccupancyMapParams {
  double resolution = 0.02;  // [m] the paper's voxel size
  // OctoMap sensor model: octomap_server's defaults (the authors ran octomap_server).
  double prob_hit = 0.7, prob_miss = 0.4;
  double clamp_min = 0.12, clamp_max = 0.97;
  double clear_distance = 0.3;      // [m] free-space clearing along the ray, before the hit
  double surface_margin = 0.03;     // [m] vertical: no clearing this close above the hit
  double change_tolerance = 0.002;  // [m] a smaller move of a voxel mean is not a change
  int max_points_per_voxel = 64;    // running-mean window of a voxel's points
  // Scans that must have hit an occupied voxel before the terrain map reads it (outliers: an
  // isolated return hits one voxel in one scan; OctoMap marks it occupied at its first hit).
  int min_hits = 2;

  // Reads mapping.occupancy.*.
  static OccupancyMapParams from_config(const Config& cfg);
};

class OccupancyMap {
 public:
  // Voxels tracked per column, highest first (a terrain has few per column: the surface, a
  // riser, noise). When full, the lowest voxel is dropped from the index (not from OctoMap).
  static constexpr int kMaxVoxelsPerColumn = 8;

  struct Voxel {
    int16_t kz = 0;  // OctoMap z key minus kKeyOffset
    uint16_t n = 0;  // points in the running mean
    uint8_t occupied = 0;
    uint16_t hits = 0;  // scans that hit it (saturating), reset when it turns free
    uint32_t hit_stamp = 0, free_stamp = 0;
    float sum[3] = {0, 0, 0};       // running sums of the points (relative to the voxel centre)
    float reported[3] = {0, 0, 0};  // mean at the last reported change
    Vec3 mean(double res, int kx, int ky) const;
  };
  struct Column {
    uint32_t key = kEmpty;  // (kx + kKeyOffset) << 16 | (ky + kKeyOffset)
    uint8_t count = 0;
    uint8_t changed = 0;
    Voxel v[kMaxVoxelsPerColumn];  // sorted by kz, highest first
    // Lowest voxel (z key) a clearing ray has crossed in this column, kNoPass if none: space
    // seen empty, so the surface here is below it. Next to a surface higher than this, a column
    // with no occupied voxel is the shadow of an edge, not unseen ground (terrain_map.h).
    int16_t pass_kz = kNoPass;
    // Highest occupied voxel, or nullptr.
    const Voxel* top() const;
  };
  static constexpr int16_t kNoPass = INT16_MAX;
  static constexpr uint32_t kEmpty = 0xffffffffu;
  static constexpr int kKeyOffset = 32768;  // OctoMap's key offset (tree_max_val, 16 levels)

  explicit OccupancyMap(const OccupancyMapParams& p);
  ~OccupancyMap();

  // Inserts one scan (see the strategy above). Allocates only when the column index grows.
  void insert(const PointCloud& cloud);

  double resolution() const { return p_.resolution; }
  // Signed cell index of a coordinate (cell k covers [k res, (k+1) res)), as OctoMap's keys.
  int index_of(double c) const { return static_cast<int>(std::floor(c / p_.resolution)); }
  const Column* column(int ix, int iy) const;
  // Columns changed since clear_changes(), as packed keys (see Column::key).
  const std::vector<uint32_t>& changed_columns() const { return changed_; }
  void clear_changes();
  static int column_ix(uint32_t key) { return static_cast<int>(key >> 16) - kKeyOffset; }
  static int column_iy(uint32_t key) { return static_cast<int>(key & 0xffff) - kKeyOffset; }

  // The OctoMap tree with its inner nodes up to date (e.g. to write a .bt file).
  // Whether the terrain map reads a voxel: occupied, and hit in at least min_hits scans.
  bool confirmed(const Voxel& v) const { return v.occupied && v.hits >= p_.min_hits; }
  const OccupancyMapParams& params() const { return p_; }

  const octomap::OcTree& tree();
  bool occupied_in_tree(const Vec3& p) const;

  // Counts of the last insert.
  struct InsertStats {
    int points = 0;
    int hit_voxels = 0;     // distinct voxels hit
    int ray_keys = 0;       // voxels visited while clearing
    int freed_updates = 0;  // OctoMap misses applied
    int changed = 0;        // voxels reported as changed
  };
  const InsertStats& last_insert() const { return stats_; }
  size_t columns() const { return size_; }

 private:
  static uint32_t pack(int ix, int iy) {
    return static_cast<uint32_t>(ix + kKeyOffset) << 16 | static_cast<uint32_t>(iy + kKeyOffset);
  }
  Column* find(uint32_t key);
  const Column* find(uint32_t key) const;
  Column* find_or_insert(uint32_t key);
  void grow(size_t min_capacity);
  Voxel* voxel_of(Column& c, int kz, bool create);
  void mark_changed(Column& c);
  void apply(Column& c, Voxel& v, bool hit, int kx, int ky);

  OccupancyMapParams p_;
  std::unique_ptr<octomap::OcTree> tree_;
  bool inner_stale_ = false;
  // Open-addressing (linear probing) column index; capacity a power of two, load <= 1/2.
  std::vector<Column> slots_;
  size_t size_ = 0;
  int shift_ = 64;
  uint32_t stamp_ = 0;
  std::vector<uint32_t> changed_;
  // Per-scan work lists, kept between scans (no allocation in steady state).
  struct Ref {
    uint32_t key;  // the column (a key: the clearing pass may grow the index)
    int16_t kz;
  };
  std::vector<Ref> hits_, frees_;
  octomap::KeyRay ray_;
  InsertStats stats_;
};

}  // namespace quadstep::mapping
