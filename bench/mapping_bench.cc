// Mapping hot path (Sec. III; budget: docs in config/mapping.yaml): one depth scan of
// 160 × 120 = 19200 rays into the full HyQ scene (robot geoms masked out), its insertion into
// the OctoMap occupancy map, and the incremental terrain-map update; the robot standing and the
// robot walking at 0.4 m/s (2 cm per scan at 20 Hz, so new terrain enters every scan). Also the
// full recompute of the 2.5 m × 5.5 m area, OctoMap's plain insertPointCloud for comparison,
// and the whole-tree updateInnerOccupancy that lazy insertion defers.
// Per-iteration times are collected and reported as medians (counters *_ms).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/paths.h"
#include "quadstep/mapping/depth_sensor.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/mapping/terrain_map.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {

using namespace quadstep;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Setup {
  Config cfg = Config::load_default();
  terrain::TerrainSpec terrain;
  sim::World world;
  mapping::DepthSensor sensor;
  mapping::OccupancyMap occ;
  mapping::TerrainMap map;
  mapping::Pose base;
  mapping::PointCloud cloud;
  double t = 0.0;

  explicit Setup(const std::string& name)
      : terrain(terrain::TerrainSpec::load(name)),
        world(terrain, data_path("models/hyq/hyq.xml").string()),
        sensor(mapping::DepthSensorParams::from_config(cfg)),
        occ(mapping::OccupancyMapParams::from_config(cfg)),
        map(params()) {
    robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
    world.reset(model.default_posture());
    base = mapping::base_pose_from_q(world.state().q);
    map.move_to(base.position.x(), base.position.y());
  }
  mapping::TerrainMapParams params() const {
    auto p = mapping::TerrainMapParams::from_config(cfg);
    if (terrain.min_allowed_height())
      p.cost.height_deviation.min_allowed_height = *terrain.min_allowed_height();
    return p;
  }
  void step() {
    sensor.scan(world.model(), world.data(), base, t, cloud);
    occ.insert(cloud);
    map.update(occ);
    t += sensor.period();
  }
};

void run_scans(benchmark::State& state, double speed) {
  Setup s("course");
  for (int i = 0; i < 20; ++i) s.step();  // one sweep: the map is built
  std::vector<double> total, scan, insert, update;
  double pts = 0, cells = 0;
  for (auto _ : state) {
    // Walking: the sensor moves with the base (the scene's robot stays put; only the rays'
    // origin matters), and the area of interest scrolls.
    s.base.position.x() += speed * s.sensor.period();
    s.map.move_to(s.base.position.x(), s.base.position.y());
    const auto t0 = Clock::now();
    s.sensor.scan(s.world.model(), s.world.data(), s.base, s.t, s.cloud);
    const auto t1 = Clock::now();
    s.occ.insert(s.cloud);
    const auto t2 = Clock::now();
    s.map.update(s.occ);
    const double t3 = ms_since(t0);
    s.t += s.sensor.period();
    scan.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    insert.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    update.push_back(t3 - scan.back() - insert.back());
    total.push_back(t3);
    pts += s.cloud.points.size();
    cells += s.map.last_cost_cells();
  }
  state.counters["rays"] = s.sensor.rays();
  state.counters["points"] = pts / state.iterations();
  state.counters["cost_cells"] = cells / state.iterations();
  state.counters["median_ms"] = median(total);
  state.counters["scan_ms"] = median(scan);
  state.counters["insert_ms"] = median(insert);
  state.counters["update_ms"] = median(update);
}

void BM_ScanInsertUpdateStanding(benchmark::State& state) { run_scans(state, 0.0); }
void BM_ScanInsertUpdateWalking(benchmark::State& state) { run_scans(state, 0.4); }
BENCHMARK(BM_ScanInsertUpdateStanding)->Unit(benchmark::kMillisecond)->Iterations(60);
BENCHMARK(BM_ScanInsertUpdateWalking)->Unit(benchmark::kMillisecond)->Iterations(60);

// The sensor alone (the scan is a hot path): one 19200-ray scan of the course from the standing
// pose, per error model: 0 ideal (noise_scale 0), 1 kinect, 2 xtion (the default), 3 the noise
// must-show of issue 22 (xtion with σ = 1 cm constant and 1 % outliers). Time per scan.
void BM_SensorScan(benchmark::State& state) {
  Setup s("course");
  auto p = mapping::DepthSensorParams::from_config(s.cfg);
  const int mode = static_cast<int>(state.range(0));
  p.noise_scale = mode == 0 ? 0.0 : 1.0;
  p.model = mode == 1 ? mapping::DepthSensorParams::Model::kKinect
                      : mapping::DepthSensorParams::Model::kXtion;
  if (mode == 3) {
    p.noise_a = 0.01;
    p.noise_b = 0.0;
    p.outlier_fraction = 0.01;
  }
  mapping::DepthSensor sensor(p);
  double t = 0, pts = 0;
  for (auto _ : state) {
    pts += sensor.scan(s.world.model(), s.world.data(), s.base, t, s.cloud);
    t += sensor.period();
  }
  state.counters["points"] = pts / state.iterations();
}
BENCHMARK(BM_SensorScan)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

// The planner's queries into the sensed map (the CMA-ES cost evaluation reads height() and
// cost() some 100 times per candidate): after one sweep of the stepping stones, a fixed list of
// 4096 points in the 1.2 m ahead of the base, ±0.5 m sideways, known and unknown alike.
void BM_SensedMapLookup(benchmark::State& state) {
  Setup s("stepping_stones");
  for (int i = 0; i < 20; ++i) s.step();
  std::vector<Vec2> pts;
  std::uint32_t r = 12345;  // LCG: the same points every run
  auto uniform = [&r] {
    r = r * 1664525u + 1013904223u;
    return (r >> 8) / static_cast<double>(1u << 24);
  };
  for (int i = 0; i < 4096; ++i)
    pts.emplace_back(s.base.position.x() + 1.2 * uniform(), s.base.position.y() - 0.5 + uniform());
  double sum = 0;
  long n = 0;
  for (auto _ : state) {
    for (const Vec2& q : pts) {
      const double h = s.map.height(q.x(), q.y());
      sum += s.map.cost(q.x(), q.y()) + (std::isfinite(h) ? h : 0.0);
    }
    n += static_cast<long>(pts.size());
  }
  benchmark::DoNotOptimize(sum);
  // Points per second, each a height() and a cost().
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SensedMapLookup);

// Full recompute of the whole area, every cell known: the occupancy map is filled with the
// exact surface (4 points per cell) first.
void BM_FullRecompute(benchmark::State& state) {
  Setup s("stairs");
  const auto& p = s.map;
  mapping::PointCloud cloud;
  cloud.origin = s.base.position + Vec3(0, 0, 2.0);
  for (int iy = p.origin_iy(); iy < p.origin_iy() + p.ny(); ++iy)
    for (int ix = p.origin_ix(); ix < p.origin_ix() + p.nx(); ++ix)
      for (const auto& [ox, oy] :
           {std::pair{0.25, 0.25}, {0.75, 0.25}, {0.25, 0.75}, {0.75, 0.75}}) {
        const double x = (ix + ox) * p.resolution(), y = (iy + oy) * p.resolution();
        const double h = s.terrain.height(x, y);
        if (std::isfinite(h)) cloud.points.emplace_back(x, y, h);
      }
  s.occ.insert(cloud);
  s.occ.clear_changes();
  std::vector<double> t;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    s.map.recompute_all(s.occ);
    t.push_back(ms_since(t0));
  }
  int known = 0;
  for (int iy = p.origin_iy(); iy < p.origin_iy() + p.ny(); ++iy)
    for (int ix = p.origin_ix(); ix < p.origin_ix() + p.nx(); ++ix)
      known += std::isfinite(p.at(mapping::Layer::kHeight, ix, iy));
  state.counters["cells"] = p.nx() * p.ny();
  state.counters["known_cells"] = known;
  state.counters["median_ms"] = median(t);
}
BENCHMARK(BM_FullRecompute)->Unit(benchmark::kMillisecond)->Iterations(10);

// The exact layers from the terrain model (same features, synthetic columns).
void BM_FillFromModel(benchmark::State& state) {
  Setup s("stairs");
  std::vector<double> t;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    s.map.fill_from_model(s.terrain);
    t.push_back(ms_since(t0));
  }
  state.counters["median_ms"] = median(t);
}
BENCHMARK(BM_FillFromModel)->Unit(benchmark::kMillisecond)->Iterations(10);

// For comparison: OctoMap's own insertPointCloud (full-ray clearing, discretized, lazy) with
// the same scan, maxrange 1.5 m.
void BM_OctomapInsertPointCloud(benchmark::State& state) {
  Setup s("course");
  s.sensor.scan(s.world.model(), s.world.data(), s.base, 0.0, s.cloud);
  octomap::Pointcloud pc;
  for (const Vec3& q : s.cloud.points) pc.push_back(q.x(), q.y(), q.z());
  const octomap::point3d origin(s.cloud.origin.x(), s.cloud.origin.y(), s.cloud.origin.z());
  std::vector<double> t;
  size_t nodes = 0;
  double ray_len = 0;
  for (const Vec3& q : s.cloud.points) ray_len += (q - s.cloud.origin).norm();
  for (auto _ : state) {
    octomap::OcTree tree(0.02);  // a fresh tree each time: the first scan of a new area
    const auto t0 = Clock::now();
    tree.insertPointCloud(pc, origin, 1.5, /*lazy_eval=*/true, /*discretize=*/true);
    t.push_back(ms_since(t0));
    nodes = tree.size();
  }
  state.counters["points"] = pc.size();
  state.counters["mean_ray_m"] = ray_len / pc.size();
  state.counters["tree_nodes"] = nodes;
  state.counters["median_ms"] = median(t);
}
BENCHMARK(BM_OctomapInsertPointCloud)->Unit(benchmark::kMillisecond)->Iterations(3);

// What lazy evaluation defers: one whole-tree updateInnerOccupancy after a sweep.
void BM_UpdateInnerOccupancy(benchmark::State& state) {
  Setup s("course");
  for (int i = 0; i < 20; ++i) s.step();
  std::vector<double> t;
  for (auto _ : state) {
    s.step();
    const auto t0 = Clock::now();
    const auto& tree = s.occ.tree();
    t.push_back(ms_since(t0));
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["median_ms"] = median(t);
}
BENCHMARK(BM_UpdateInnerOccupancy)->Unit(benchmark::kMillisecond)->Iterations(10);

}  // namespace

BENCHMARK_MAIN();
