#pragma once
// TerrainPipeline: the mapping chain of Sec. III as one object: the depth sensor, the occupancy
// map (OctoMap), the terrain costmap and the point cloud between them, built once from
// config/mapping.yaml. One scan() = sense, insert into the occupancy map, move the area of
// interest to the robot, incremental costmap update. `quadstep map`, the closed loop
// (eval::Scenario with map = "sensed") and the tests share this code path.
//
// Allocation: the pipeline itself allocates nothing per scan (the cloud is reserved for every
// ray; the sensor and the terrain-map update allocate nothing after warm-up). The occupancy map
// does: its column index grows with new ground, and OctoMap creates tree nodes in updateNode
// (createNodeChild) for keys it has not held yet, which still happens now and then when the same
// pose is rescanned without noise (measured: 160 allocations in 10 rescans of the pallet after
// two sweeps). tests/mapping/terrain_pipeline_test.cc checks that the pipeline adds no
// allocation to the chain and the sensor and update stages allocate none.
#include <mujoco/mujoco.h>

#include <functional>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/mapping/depth_sensor.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/mapping/terrain_map.h"
#include "quadstep/terrain/terrain_model.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::mapping {

struct TerrainPipelineParams {
  DepthSensorParams sensor;
  OccupancyMapParams occupancy;
  TerrainMapParams terrain;
  double scan_period = 0.25;     // [s] simulated time between scans in the closed loop
  double start_scan_time = 1.0;  // [s] scanning at the sensor rate while standing at the start
  // The floor under the standing robot, from its feet (initialize_floor): on/off, the margin
  // around the stance feet's rectangle and the further length ahead of the front feet [m].
  bool start_floor = true;
  double start_floor_margin = 0.05;
  double start_floor_ahead = 0.10;
  // [m] planning view: a point this close (in x or y) to an unknown cell costs the maximum.
  double unknown_margin = 0.04;

  // Reads mapping.* (throws InputError on a missing or bad value). With a course, its own
  // min_allowed_height (terrains/*.yaml) is used unless the config sets one.
  static TerrainPipelineParams from_config(const Config& cfg,
                                           const terrain::TerrainSpec* course = nullptr);
};

// mapping.terrain.* with the course's min_allowed_height unless the config sets one.
TerrainMapParams terrain_map_params(const Config& cfg, const terrain::TerrainSpec& course);

// The sensed map as the planners see it: the TerrainMap's height, normal and known, and its
// cost, except that a point costs the maximum unless the four points unknown_margin away along ±x
// and ±y are known (four look-ups per cost; a one-cell unknown strip between them is not seen).
// Why: the map's drop feature needs a known lower cell, but beside a raised platform the sensor's
// shallow far rays leave an occluded strip wider than the drop window (at 1.5 m range a ray
// descends at about 25°, so a 14 cm edge hides about 0.3 m), and the platform's rim then reads as
// cheap ground with unknown beyond it. Measured on gap25 plan-only: a touch-down at the goal
// platform's side edge with sensed cost 0 and exact cost 1 without this margin.
class PlanningMap final : public terrain::TerrainModel {
 public:
  PlanningMap(const TerrainMap& map, double unknown_margin) : map_(map), m_(unknown_margin) {}
  double height(double x, double y) const override { return map_.height(x, y); }
  Vec3 normal(double x, double y) const override { return map_.normal(x, y); }
  double cost(double x, double y) const override {
    if (m_ > 0.0 && !(map_.known(x + m_, y) && map_.known(x - m_, y) && map_.known(x, y + m_) &&
                      map_.known(x, y - m_)))
      return 1.0;
    return map_.cost(x, y);
  }
  bool known(double x, double y) const override { return map_.known(x, y); }
  bool unknown_may_be_ground() const override { return true; }
  Grid grid() const override { return map_.grid(); }
  const TerrainMap& map() const { return map_; }

 private:
  const TerrainMap& map_;
  double m_;
};

class TerrainPipeline {
 public:
  explicit TerrainPipeline(const TerrainPipelineParams& p);

  // One scan at time t from the true base pose (`d` must hold the kinematics of the current
  // state), the points placed through the estimated pose; then insert, move_to(estimate) and
  // the incremental update. Returns the number of points.
  int scan(const mjModel* m, const mjData* d, const Pose& base_true, const Pose& base_estimate,
           double t);
  int scan(const mjModel* m, const mjData* d, const Pose& base, double t) {
    return scan(m, d, base, base, t);
  }
  // The closed-loop schedule: scans when t has reached the next scan time (one scan every
  // scan_period from the first call). Returns whether it scanned.
  bool maybe_scan(const mjModel* m, const mjData* d, const Pose& base_true,
                  const Pose& base_estimate, double t);
  // Scans at the sensor rate for `duration` seconds of sweep time from t0, from a base at rest
  // (the robot standing: the scene does not move, only the pan/tilt unit). Returns the scans.
  int scan_standing(const mjModel* m, const mjData* d, const Pose& base, double t0,
                    double duration);
  // The ground under the standing robot, which the sensor at the front of the trunk never sees
  // (under the trunk and the sensor's own mount, to about 0.1 m ahead of the front feet): the
  // plane through the four foot contact points (world), over the feet's rectangle in the base's
  // yaw frame grown by start_floor_margin and lengthened by start_floor_ahead forward, inserted
  // into the occupancy map as a point cloud at half the voxel size (then the usual update), so
  // the costmap computes its features over it as over sensed ground. Proprioception, as
  // elevation_mapping's planar floor initializer (initialize_elevation_map,
  // initialization_method 0: a flat submap at the robot's footprint). Returns the number of
  // points.
  int initialize_floor(const FootArray<Vec3>& contacts, const Pose& base);

  // The state estimator's scan-to-map correction (issue 25): called with every scan's points
  // (world, through the estimated pose) and that pose before the points are inserted; returns the
  // shift (world) the estimate moved by, which is then applied to the points and the origin so
  // that they go into the map through the corrected pose. Unset: no correction.
  using ScanCorrection = std::function<Vec3(const PointCloud& cloud, const Pose& base_estimate)>;
  void set_scan_correction(ScanCorrection c) { correction_ = std::move(c); }
  // Wall time of the last correction (ms), within the scan's.
  double last_correction_ms() const { return last_correction_ms_; }
  double max_correction_ms() const { return max_correction_ms_; }

  const TerrainMap& map() const { return map_; }
  // What the planner gets (PlanningMap over map()).
  const terrain::TerrainModel& planning_map() const { return planning_; }
  const OccupancyMap& occupancy() const { return occ_; }
  const DepthSensor& sensor() const { return sensor_; }
  const PointCloud& cloud() const { return cloud_; }
  const TerrainPipelineParams& params() const { return p_; }

  // Reports: scans so far, points of all of them, wall time of the last and the slowest scan
  // (sense + insert + update) and of all of them.
  int scans() const { return scans_; }
  long points() const { return points_; }
  double last_scan_ms() const { return last_ms_; }
  double max_scan_ms() const { return max_ms_; }
  double total_scan_ms() const { return total_ms_; }

 private:
  TerrainPipelineParams p_;
  DepthSensor sensor_;
  OccupancyMap occ_;
  TerrainMap map_;
  PlanningMap planning_;
  PointCloud cloud_;
  ScanCorrection correction_;
  double last_correction_ms_ = 0.0, max_correction_ms_ = 0.0;
  double next_scan_ = -1.0;  // < 0: the first maybe_scan() scans
  int scans_ = 0;
  long points_ = 0;
  double last_ms_ = 0.0, max_ms_ = 0.0, total_ms_ = 0.0;
};

}  // namespace quadstep::mapping
