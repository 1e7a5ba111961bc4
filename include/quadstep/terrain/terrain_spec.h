#pragma once
// TerrainSpec: a benchmark terrain read from YAML (terrains/*.yaml), made of boxes, ramps and
// height fields. It is the ground truth: exact height/normal queries (highest top surface wins,
// as in the authors' terrain generator, reference/terrains.md §1), the exact height-deviation
// costmap (Sec. III-A 1, Table I) and the MJCF geometry of the simulated scene.
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/core/types.h"
#include "quadstep/terrain/features.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::terrain {

// A solid box; its top face is the walking surface.
struct BoxElement {
  std::string name;
  Vec3 center = Vec3::Zero();
  Vec3 size = Vec3::Zero();  // full extents (lx, ly, lz) in the box frame
  double yaw = 0.0;          // [rad] about +z (the YAML field is yaw_deg)
  double friction = std::numeric_limits<double>::quiet_NaN();  // its own μ; NaN: the terrain's
};

// A ramp: a plane rising along its local +x, solid below for `thickness`. In MJCF it is a box
// whose top face is the plane; its end faces are perpendicular to the slope, so at the high end
// the solid reaches thickness * |sin(angle)| past the edge in plan view, below the edge (height()
// includes that sliver; put a platform there to hide it).
struct RampElement {
  std::string name;
  Vec3 from = Vec3::Zero();  // centre of the start edge (the bottom edge when angle > 0)
  double length = 0.0;       // [m] along the slope direction, in plan view
  double width = 0.0;        // [m]
  double angle = 0.0;        // [rad] + = rising along local +x (YAML: angle_deg)
  double yaw = 0.0;          // [rad] (YAML: yaw_deg)
  double thickness = 0.0;    // [m] measured perpendicular to the ramp plane
  double friction = std::numeric_limits<double>::quiet_NaN();  // its own μ; NaN: the terrain's
};

// A height field: rows along +y (row 0 at the lowest y), cols along +x (col 0 at the lowest x),
// surface z = base_z + heights[row * cols + col], bilinear between samples. This is MuJoCo's
// hfield layout, so the data copies into mjModel::hfield_data directly.
struct HeightFieldElement {
  std::string name;
  Vec2 center = Vec2::Zero();
  Vec2 size = Vec2::Zero();  // full extents (lx, ly)
  double base_z = 0.0;
  int rows = 0;
  int cols = 0;
  std::vector<double> heights;
  double thickness = 0.1;  // solid below the lowest sample (MuJoCo's hfield base)
  double friction = std::numeric_limits<double>::quiet_NaN();  // its own μ; NaN: the terrain's
};

// Plan-view extent.
struct Bounds {
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
};

// Robot base start pose in the plane.
struct StartPose {
  double x = 0.0, y = 0.0, yaw = 0.0;  // yaw [rad] (YAML: start.yaw_deg)
};

// Height-field data for MuJoCo 2.2.2, whose <hfield> has no inline `elevation` attribute: after
// mj_loadXML, copy `data` (normalized to [0, 1], row-major) into
// m->hfield_data + m->hfield_adr[mj_name2id(m, mjOBJ_HFIELD, name.c_str())].
struct MjcfHfieldData {
  std::string name;  // the <hfield> asset name
  int rows = 0;
  int cols = 0;
  std::vector<float> data;
};

class TerrainSpec : public TerrainModel {
 public:
  // Default-stance foot positions in the base frame used by the start-area check (HyQ: feet at
  // about (±0.37, ±0.33), order LF, RF, LH, RH).
  static constexpr double kStanceHalfLength = 0.37;
  static constexpr double kStanceHalfWidth = 0.33;
  // Resolution of the precomputed exact costmap (the paper's 2 cm grid, Sec. III-A).
  static constexpr double kCostCellSize = 0.02;
  // Prefix of every terrain geom, material and hfield name in the MJCF, so they cannot clash
  // with the robot's names: element "floor" becomes geom "terrain_floor".
  static constexpr const char* kMjcfPrefix = "terrain_";

  // A path to a .yaml/.yml file, or a built-in name resolved to data_path("terrains/NAME.yaml").
  // Throws InputError ("file:line: field: problem"); an unknown name lists the built-ins, named
  // as coming from `origin` (the command line's "--terrain", a config key).
  static TerrainSpec load(const std::string& name_or_path, const std::string& origin = "terrain");
  // Parses YAML text; `file_label` names the source in error messages.
  static TerrainSpec parse(const std::string& yaml_text, const std::string& file_label);
  // Stems of data_path("terrains")/*.yaml, sorted.
  static std::vector<std::string> builtin_names();

  // ---- TerrainModel: exact queries ----
  // Highest top surface covering (x, y); NaN where nothing covers the point.
  double height(double x, double y) const override;
  // Upward unit normal of that surface; +z where nothing covers the point.
  Vec3 normal(double x, double y) const override;
  // Friction coefficient of the surface at (x, y): the top element's own, else the terrain's
  // (also off every element). What MuJoCo uses (the terrain geoms have contact priority).
  double friction(double x, double y) const override;
  // The exact costmap's grid: centres at multiples of kCostCellSize (build_cost_grid).
  Grid grid() const override { return {kCostCellSize, 0.0}; }
  // Height-deviation cost in [0, 1] from the precomputed 2 cm grid (bilinear); 1 off the terrain.
  double cost(double x, double y) const override;
  bool known(double x, double y) const override { return !std::isnan(height(x, y)); }
  // The ring search, started at a lower bound of the distance to any grid cell that can be cheap
  // (CheapCells): the same value with fewer lookups (a foothold in a gap searched 66 on the
  // stepping stones, every ring up to ~8 cm).
  double distance_to_cheap(double x, double y, double limit, double step,
                           double range) const override;
  // The highest point of the elements the index lists in the blocks over the box (block_max_).
  double max_height(double x0, double y0, double x1, double y1) const override;

  // ---- the spec itself ----
  const std::string& name() const { return name_; }
  const std::string& description() const { return description_; }
  const std::string& source() const { return source_; }
  const std::string& file() const { return file_; }
  double friction() const { return friction_; }
  const StartPose& start() const { return start_; }
  const Vec2& goal() const { return goal_; }
  std::optional<double> min_allowed_height() const { return min_allowed_height_; }
  const std::vector<BoxElement>& boxes() const { return boxes_; }
  const std::vector<RampElement>& ramps() const { return ramps_; }
  const std::vector<HeightFieldElement>& heightfields() const { return heightfields_; }
  const Bounds& bounds() const { return bounds_; }
  // World xy of the four default-stance feet at the start pose (LF, RF, LH, RH).
  FootArray<Vec2> start_footprint() const;

  // ---- exact costmap ----
  // Recomputes the costmap with other feature parameters (the spec's min_allowed_height, if set,
  // replaces p.min_allowed_height).
  void set_cost_params(const HeightDeviationParams& p);
  // Cells whose friction (friction()) is below mu cost the maximum (0: no such rule); rebuilds.
  void set_min_friction(double mu);
  double min_friction() const { return min_friction_; }
  // Whether the terrain's or an element's friction is below mu.
  bool has_friction_below(double mu) const;
  const HeightDeviationParams& cost_params() const { return cost_params_; }
  // The grid behind cost(): cell (ix, iy) is centred at (origin.x + ix * kCostCellSize, ...),
  // values at index iy * nx + ix.
  const std::vector<float>& cost_grid() const { return cost_grid_; }
  int cost_grid_nx() const { return grid_nx_; }
  int cost_grid_ny() const { return grid_ny_; }
  Vec2 cost_grid_origin() const { return grid_origin_; }

  // ---- MJCF for the MuJoCo scene (all geoms group 0, contype/conaffinity 1) ----
  // Materials and <hfield> entries, for the model's <asset>.
  std::string mjcf_assets() const;
  // One geom per element, for the model's <worldbody>.
  std::string mjcf_worldbody() const;
  // A complete model with only the terrain (tests, viewer).
  std::string mjcf_standalone() const;
  // Height-field samples to copy into the loaded model (see MjcfHfieldData).
  std::vector<MjcfHfieldData> mjcf_hfield_data() const;

 private:
  TerrainSpec() = default;
  // Derived data: element caches, bounds, costmap.
  void finalize();
  void build_cost_grid();
  // Index of the element with the highest top at (x, y) and that top; kind: 0 box, 1 ramp,
  // 2 hfield, 3 the end face at a ramp's high edge, -1 none.
  struct Hit {
    int kind = -1;
    int index = -1;
    double z = 0.0;
  };
  Hit top_at(double x, double y) const;
  // top_at in a cell no single box covers: every element the index lists there (out of line, so
  // top_at's uniform-cell path stays a short leaf).
  Hit top_at_cell(size_t cell, double x, double y) const;
  // One element's top at (x, y), kept in `best` if higher (the tests of top_at).
  void top_of_box(int i, double x, double y, Hit& best) const;
  void top_of_ramp(int i, double x, double y, Hit& best) const;
  void top_of_hfield(int i, double x, double y, Hit& best) const;
  void build_index();

  // Per-element cache for fast queries: plan-view AABB and yaw cos/sin.
  struct Cache {
    double min_x, max_x, min_y, max_y;
    double c, s;
    bool outside(double x, double y) const {
      return x < min_x || x > max_x || y < min_y || y > max_y;
    }
    // (dx, dy) from the element's origin in its frame (rotated by −yaw).
    Vec2 local(double dx, double dy) const { return {c * dx + s * dy, -s * dx + c * dy}; }
  };

  std::string name_, description_, source_, file_;
  double friction_ = 0.7;
  double min_friction_ = 0.0;
  StartPose start_;
  Vec2 goal_ = Vec2::Zero();
  std::optional<double> min_allowed_height_;
  std::vector<BoxElement> boxes_;
  std::vector<RampElement> ramps_;
  std::vector<HeightFieldElement> heightfields_;
  std::vector<Cache> box_cache_, ramp_cache_, hfield_cache_;
  // Spatial index of top_at (ours): a uniform grid over the elements' plan-view boxes, each cell
  // listing the elements that overlap it in top_at's order (boxes, ramps, height fields, each by
  // index), so a query tests 1–3 elements instead of all (the planner's cost makes ~150 height
  // queries per evaluation; the stepping stones have 31 boxes).
  struct IndexItem {
    int kind;  // 0 box, 1 ramp, 2 height field
    int index;
  };
  double index_cell_ = 0.1, index_inv_cell_ = 10.0;
  Vec2 index_origin_ = Vec2::Zero();
  int index_nx_ = 0, index_ny_ = 0;
  std::vector<int> index_start_;
  std::vector<IndexItem> index_items_;
  // Per cell, the box whose top face covers the whole cell and lies above every other element
  // listed there (top_at's answer anywhere in the cell), or -1: most of a course's cells.
  std::vector<int> index_uniform_;
  std::vector<double> index_top_;  // that box's top, NaN for the other cells (height())
  // Per block of kMaxBlock × kMaxBlock cells (10 cm), the highest point of every element listed
  // in them (-inf for none): max_height's bound.
  static constexpr int kMaxBlock = 4;
  int max_nx_ = 0, max_ny_ = 0;
  std::vector<double> block_max_;
  Bounds bounds_;

  HeightDeviationParams cost_params_;
  std::vector<float> cost_grid_;
  int grid_nx_ = 0, grid_ny_ = 0;
  Vec2 grid_origin_ = Vec2::Zero();

  // distance_to_cheap's bound (ours). cost() interpolates a cell's four corners, so it is above
  // `limit` wherever no corner is at most `limit` (a cell that cannot be cheap). Per cell of the
  // grid, `cells` holds the Chebyshev distance, in cells, to the nearest cell that can be
  // (capped); a point in a cell at distance d is at least (d − 1)·kCostCellSize from every cheap
  // point. Built by the first distance_to_cheap, for its limit (another limit searches every
  // ring), once for all threads; copies of the spec share it until their costmap changes.
  struct CheapCells {
    std::once_flag built;
    double limit = 0.0;
    std::vector<std::uint16_t> cells;  // (grid_nx_ − 1) × (grid_ny_ − 1), row-major
  };
  void build_cheap_cells(CheapCells& c, double limit) const;
  double cheap_distance_bound(double x, double y, double limit) const;
  std::shared_ptr<CheapCells> cheap_ = std::make_shared<CheapCells>();
};

}  // namespace quadstep::terrain
