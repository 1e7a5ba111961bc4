#pragma once
// The sensed map against the exact terrain (issue 22's accuracy figures), over the cells the
// sensor saw: the share of heights within 1 cm, the share of costs within 0.1 of the exact cost,
// and the cells the sensed map prices cheaper than the exact terrain by more than 0.2, split by
// what the exact cell is: an edge or gap cell (exact cost >= 0.8, the planner's boundary), a
// cell next to one (within one cell), or other ground. The first kind must stay 0: the sensed
// map must never make a bad cell look good.
//
// Also the scripted approach the accuracy tables and tests scan with (no walking): the base
// carried along the course at a walking speed, one scan per loop.scan_period, as the closed loop
// scans (eval::Scenario, map = "sensed").
#include <mujoco/mujoco.h>

#include <limits>
#include <nlohmann/json.hpp>

#include "quadstep/mapping/terrain_map.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::mapping {

struct MapAccuracyParams {
  double height_tol = 0.01;  // [m] "within 1 cm"
  double cost_tol = 0.1;     // "within 0.1 of the exact cost"
  double cheaper = 0.2;      // "cheaper than the exact map by more than 0.2"
  double edge_cost = 0.8;    // exact cost from which a cell is an edge or gap cell
  // Only the cells within `range` of `center` (e.g. the planner's reach from the base).
  Vec2 center = Vec2::Zero();
  double range = std::numeric_limits<double>::infinity();
};

// Cells whose sensed cost is below the exact cost by more than `cheaper`, split by the exact
// cell: edge/gap (exact >= edge_cost), next to an edge/gap cell (one of its 8 neighbours is),
// other.
struct CheaperCells {
  int edge = 0, near_edge = 0, other = 0;
  int total() const { return edge + near_edge + other; }
};

// (MapAccuracy is declared in terrain_map.h: heights; the cost figures here.)
struct MapComparison {
  MapAccuracy height;        // over seen cells with a finite exact height
  int cost_cells = 0;        // seen cells (every one has an exact cost)
  int cost_close = 0;        // of which |cost - exact| <= cost_tol
  double cost_fraction = 0;  // cost_close / cost_cells
  int edge_cells = 0;        // seen cells the exact terrain prices >= edge_cost
  CheaperCells cheaper;
  // Sums `o` into this (counts; the fractions are recomputed; the height median / p95 are the
  // larger of the two, an upper bound).
  void add(const MapComparison& o);
};

// {"seen_cells", "height_within_1cm", "cost_within_0_1", "edge_cells", "cheaper_by_0_2":
// {"edge_or_gap", "next_to_edge", "other"}} (metrics.json's map block, `quadstep map`).
nlohmann::json to_json(const MapComparison& c);

// `planning`: the planner's view of the sensed map (PlanningMap: unknown margin) whose cost is
// read at the cell centres; nullptr reads the TerrainMap's cost layer.
MapComparison compare_maps(const TerrainMap& sensed, const terrain::TerrainModel& exact,
                           const terrain::TerrainModel* planning = nullptr,
                           const MapAccuracyParams& p = {});

// The scripted approach: from `start` (the base standing at the course's start, the pipeline
// already holding what it sensed there) the base moves along its heading at `speed` to `goal_x`
// (world x), its height `stand_height` above the highest exact terrain under the trunk's
// footprint (±0.4 m along, ±0.2 m across), one scan per `period` of time from `t0` (the loop's
// scan_period). Returns the scans.
int scan_approach(TerrainPipeline& pipe, const mjModel* m, const mjData* d,
                  const terrain::TerrainModel& exact, const Pose& start, double stand_height,
                  double goal_x, double speed, double period, double t0);

// The whole course from the occupancy map: a TerrainMap of `p` (its length and width widened to
// cover [x0, x1] × [y0, y1]) recomputed from every column the pipeline's occupancy map holds.
TerrainMap course_map(const OccupancyMap& occ, TerrainMapParams p, double x0, double x1, double y0,
                      double y1);

}  // namespace quadstep::mapping
