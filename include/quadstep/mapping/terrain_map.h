#pragma once
// TerrainMap: the paper's terrain costmap (Sec. III-A) as named float layers on a 2 cm grid
// (grid_map style, NaN = unknown) over the area of interest around the robot (2.5 m × 5.5 m,
// Sec. III-A), built from the OccupancyMap's columns. It implements terrain::TerrainModel, and
// the same layers can be filled from any TerrainModel's exact heights (fill_from_model), so
// planners, the WBC and the tests can use either.
//
// Layers and how they are computed (cell = one OctoMap column, aligned with its keys):
//  - normal, curvature, slope: PCA (Sec. III-A, [36]) of the mean points of the occupied voxels
//    within ±2 keys in x, y and z of the cell's top voxel (5×5×5, the terrain-server's
//    neighbourhood): normal = eigenvector of the smallest eigenvalue (flipped up), curvature
//    σ = λ0 / (λ0 + λ1 + λ2) (eq. 1), slope = acos(n_z).
//  - height: the top occupied voxel. 2 cm voxels, 1 cm (better) in z: each voxel keeps the
//    running mean of the points that fell in it, so the height is the mean z of the surface
//    points (of the top voxel and the one right below it, weighted by their point counts: a
//    noisy surface at a voxel boundary splits between the two), not the voxel centre; where the
//    neighbourhood is planar (σ < planar_curvature) the height is the PCA plane evaluated at the
//    cell centre, which also removes the offset of a sloped surface inside one column. Only
//    voxels hit in occupancy.min_hits scans count, and the top must have min_support
//    neighbours and top_hit_ratio of the hits below it (outliers, the noise's upper tail).
//  - height_deviation: the Table I feature, the mean |h - h̄| over a ±0.06 m window
//    (terrain::height_deviation; config/mapping.yaml says why not the authors' ±0.12).
//  - cost_height_deviation, cost_slope: the piecewise log barrier of Sec. III-A with Table I.
//  - cost_curvature: ours (the paper's curvature cost cannot be used, see CostParams).
//  - cost: T = w^T T(x, y) (Sec. III-A), normalized to [0, 1] by clipping, and T_max where the
//    cell is below min_allowed_height, near a drop or near a shadow (see CostParams).
// Scrolling: the storage is a circular buffer as grid_map's: the area's origin moves in whole
// cells, cells that leave are reset to NaN and the cells that enter are refilled from the
// occupancy map's columns at the next update(); nothing is copied.
// Updates are incremental: only cells whose columns changed get new heights and PCA features,
// and only cells within the feature windows of those get new height deviation and cost.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/terrain/features.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::mapping {

enum class Layer : int {
  kHeight = 0,
  kNormalX,
  kNormalY,
  kNormalZ,
  kCurvature,
  kSlope,
  kHeightDeviation,
  kCostHeightDeviation,
  kCostSlope,
  kCostCurvature,
  kCost,
  kCount
};
inline constexpr int kNumLayers = static_cast<int>(Layer::kCount);
// Layer names as in grid_map: "height", "normal_x", ..., "cost".
const char* layer_name(Layer l);

struct TerrainMapParams {
  double resolution = 0.02;        // [m] the paper's 2 cm grid (Sec. III-A, IV-C)
  double length = 5.5;             // [m] area of interest along x (Sec. III-A: 2.5 m × 5.5 m)
  double width = 2.5;              // [m] along y
  double behind = 1.5;             // [m] of the length behind the robot (the rest is ahead)
  int pca_radius = 2;              // [keys] ±2 in x, y, z (terrain-server: 5×5×5 neighbours)
  int min_pca_points = 10;         // fewer neighbours: no normal (the cell's slope is unknown)
  double planar_curvature = 0.02;  // below this σ the height comes from the local plane
  // Isolated returns (outliers that reached occupancy.min_hits): a voxel is a column's surface
  // only with at least min_support other occupied voxels within ±pca_radius keys around it,
  // and, as the top, with at least top_hit_ratio of the hits of the voxels up to two keys below
  // it (the upper tail of the depth noise is hit in few scans; the surface in every one).
  int min_support = 4;
  double top_hit_ratio = 0.25;

  struct CostParams {
    // Table I rows; min_allowed_height of the authors' IJRR terrain_map.yaml.
    terrain::HeightDeviationParams height_deviation{};
    terrain::FeatureCostParams slope = terrain::kSlopeTableI;
    // Curvature cost (ours). The paper's T_c uses thresholds ±6 and 9 for a signed curvature,
    // but eq. (1) gives σ = λ0 / Σλ in [0, 1/3], unsigned: σ never reaches the "mild" band, so
    // its T_max - ln(...) is either T_max or above T_max (reference §2.1; the authors always
    // disabled it). σ is the "surface variation": 0 on a plane, growing at edges, corners and
    // rubble. So we use the same log barrier as the other features on σ: 0 up to sigma_flat
    // (sensor noise on a plane stays below), T_max from sigma_max (a 90° edge in the 5×5×5
    // neighbourhood gives about 0.1).
    terrain::FeatureCostParams curvature{0.02, 0.12, 1.0};
    // Weights w of T = w^T T (Sec. III-A). The authors' IJRR config used height deviation only
    // (weight 1); slope and curvature add to it, and the sum is clipped to [0, T_max], so a
    // saturated height deviation (an edge) stays at the maximum instead of being averaged down.
    double w_height_deviation = 1.0, w_slope = 0.5, w_curvature = 0.5;
    // Drops (gaps): a cell within drop_window of a known cell more than drop_height lower or
    // higher gets T_max: the edge above a drop (a foot placed there slips off; the paper's 4 cm
    // foothold inaccuracy, Sec. III-A 1) and the cells below it (shin collision). The window
    // also spans the occluded strip behind a gap's near edge, which the sensor cannot see.
    double drop_height = 0.10;  // [m]
    double drop_window = 0.06;  // [m]
    // The drop test also reads each column's lowest occupied voxel, not only the cell's height
    // (the top): a column that holds surfaces at two levels (a cell straddling an edge, a riser)
    // then marks the edge where it is, so the drop band is not a cell narrower than the truth
    // where the occupancy grid cuts an edge (a yawed stone, an edge off the 2 cm grid).
    bool drop_lowest_voxel = true;
    // Shadows: a cell within shadow_window of an unknown cell whose column a sensor ray crossed
    // at least shadow_depth below this cell's height also gets T_max. Nothing is there at a
    // level the ray saw empty, so that ground is lower: the lower side of an edge, hidden from
    // the sensor by the edge itself (beside a platform, beyond a stone). Unseen ground without
    // such a ray stays plain unknown (the planner's unknown margin).
    double shadow_window = 0.06;  // [m]
    double shadow_depth = 0.0;    // [m]
  } cost;

  // Reads mapping.terrain.* (throws InputError on a missing or bad value).
  static TerrainMapParams from_config(const Config& cfg);
};

class TerrainMap final : public terrain::TerrainModel {
 public:
  explicit TerrainMap(const TerrainMapParams& p);

  // ---- geometry ----
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double resolution() const { return res_; }
  // World index of the area's first cell; cell (ix, iy) covers [ix res, (ix + 1) res) in x.
  int origin_ix() const { return ox_; }
  int origin_iy() const { return oy_; }
  bool contains(int ix, int iy) const {
    return ix >= ox_ && ix < ox_ + nx_ && iy >= oy_ && iy < oy_ + ny_;
  }
  int index_of(double c) const { return static_cast<int>(std::floor(c / res_)); }
  Vec2 cell_center(int ix, int iy) const { return {(ix + 0.5) * res_, (iy + 0.5) * res_}; }

  // Moves the area of interest to the robot at (x, y): `behind` metres behind, centred in y.
  // Whole cells only; the first call places the area. Returns the shift in cells.
  Eigen::Vector2i move_to(double x, double y);
  // The same with the area's first cell given as a world cell index (e.g. to align two maps).
  Eigen::Vector2i shift_to(int origin_ix, int origin_iy);

  // ---- updates ----
  // Incremental: consumes map.changed_columns() (and refills cells that scrolled in).
  void update(OccupancyMap& map);
  // Everything in the area from the occupancy map.
  void recompute_all(const OccupancyMap& map);
  // The same layers from exact heights (ground truth): each cell's column is the model's height
  // at the cell centre, solid down to its lowest 4-neighbour (what a sensor sees of a riser).
  void fill_from_model(const terrain::TerrainModel& model);
  // Cells recomputed by the last update (PCA stage, cost stage).
  int last_pca_cells() const { return last_pca_; }
  int last_cost_cells() const { return last_cost_; }

  // ---- layers ----
  // Value of a layer at world cell (ix, iy); NaN outside the area or unknown.
  float at(Layer l, int ix, int iy) const;
  float value(Layer l, double x, double y) const { return at(l, index_of(x), index_of(y)); }
  // The layer unrolled from the circular buffer: out[iy * nx + ix] is world cell
  // (origin_ix + ix, origin_iy + iy), centred at cell_center(origin_ix, origin_iy) + res (ix, iy)
  // (viz::GridLayer's layout).
  void export_layer(Layer l, std::vector<float>& out) const;

  // ---- TerrainModel ----
  // Height and cost: bilinear between cell centres where the four around (x, y) are known,
  // else the cell's value. Normal: the cell's. NaN height / cost 1 where the cell is unknown.
  double height(double x, double y) const override;
  Vec3 normal(double x, double y) const override;  // +z where unknown
  double cost(double x, double y) const override;  // 1 where unknown or outside
  // A layer at (x, y): NaN where the cell under (x, y) is unknown or outside, else bilinear
  // between the four cell centres around it where all four are known, else the cell's value.
  float interpolate(Layer l, double x, double y) const;
  bool known(double x, double y) const override;
  // Cell (ix, iy) is centred at ((ix + ½) res, (iy + ½) res): OctoMap's voxel centres.
  Grid grid() const override { return {res_, 0.5 * res_}; }

  const TerrainMapParams& params() const { return p_; }

 private:
  // Occupied voxels of one column, highest first: key z and mean point (the cell's copy of the
  // occupancy map's column, so the feature loops read contiguous memory).
  static constexpr int kCellVoxels = OccupancyMap::kMaxVoxelsPerColumn;
  struct CellVoxels {
    int8_t count = 0;
    int8_t top = -1, low = -1;  // the surface: supported top and lowest voxel (-1: none)
    uint16_t hits[kCellVoxels];
    uint16_t n[kCellVoxels];  // points in the voxel's mean (the surface height's weights)
    int16_t pass_kz = OccupancyMap::kNoPass;  // the column's lowest ray-crossed voxel
    int16_t kz[kCellVoxels];
    float p[kCellVoxels][3];
  };

  size_t storage(int ix, int iy) const {
    int sx = (ix - ox_) + bx_, sy = (iy - oy_) + by_;
    if (sx >= nx_) sx -= nx_;
    if (sy >= ny_) sy -= ny_;
    return static_cast<size_t>(sy) * nx_ + sx;
  }
  float& ref(Layer l, size_t s) { return layers_[static_cast<int>(l)][s]; }
  float get(Layer l, size_t s) const { return layers_[static_cast<int>(l)][s]; }
  void clear_cell(size_t s);
  // Calls f(x, y, dx, dy) for every cell (x, y) = (ix + dx, iy + dy) with |dx|, |dy| <= r that
  // lies in the area, row by row.
  template <typename F>
  void for_each_near(int ix, int iy, int r, F&& f) const;
  void load_column(const OccupancyMap& map, int ix, int iy);
  int support(int ix, int iy, int kz, int enough) const;
  void find_surface(int ix, int iy);
  void compute_pca(int ix, int iy);
  void compute_cost(int ix, int iy);
  void recompute(std::span<const Eigen::Vector2i> dirty);
  void recompute_area();

  TerrainMapParams p_;
  double res_;
  int nx_, ny_;
  int ox_ = 0, oy_ = 0;  // world index of the area's first cell
  int bx_ = 0, by_ = 0;  // storage index of that cell (the circular buffer's start)
  bool placed_ = false;
  std::array<std::vector<float>, kNumLayers> layers_;
  std::vector<CellVoxels> cells_;
  int hd_radius_, hd_step_, drop_radius_, shadow_radius_;
  // Work lists (sized once): dirty cells, stage marks.
  std::vector<Eigen::Vector2i> dirty_, pending_, stage_a_, stage_b_;
  std::vector<uint32_t> mark_a_, mark_b_, mark_pending_;
  uint32_t epoch_ = 0;
  std::vector<float> window_;
  int last_pca_ = 0, last_cost_ = 0;
};

// Accuracy of a sensed map against the exact terrain, over the cells the sensor saw.
struct MapAccuracy {
  int seen = 0;               // known cells of the sensed map
  int within_tol = 0;         // of which |h - h_exact| <= tol
  double fraction = 0.0;      // within_tol / seen
  double median_error = 0.0;  // median |h - h_exact| [m]
  double p95_error = 0.0;
};
MapAccuracy height_accuracy(const TerrainMap& sensed, const terrain::TerrainModel& exact,
                            double tol = 0.01);
// The same figures from a list of absolute height errors [m].
MapAccuracy height_errors(std::vector<double> err, double tol);

}  // namespace quadstep::mapping
