// Planning on the sensed terrain map (eval::Scenario with map = "sensed"): the map scanned from
// the standing start agrees with the exact terrain where the planner steps first, the coupled
// planner reaches a goal on it with footholds that are cheap on the EXACT terrain, and the
// closed loop (coupled planner + WBC) walks on a map that it keeps scanning.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "quadstep/core/error.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/planners/coupled/seeds.h"

namespace quadstep {
namespace {

using eval::Scenario;
using eval::ScenarioOptions;
namespace coupled = planners::coupled;

ScenarioOptions standing_sensed(const std::string& terrain) {
  ScenarioOptions o;
  o.terrain = terrain;
  o.controller = "stand";
  o.planner = "none";
  o.map = "sensed";
  o.log = false;
  return o;
}

coupled::PreviewStart start_of(Scenario& sc) {
  const planners::CrawlStart s = sc.crawl_start();
  return coupled::preview_start(s.t0, s.com, s.base_rpy, s.feet);
}

// (a) The map sensed from the start pose: at the planner's nominal first footholds (the
// heuristic crawl of the first cycle, the CMA-ES start point) and under the standing feet, the
// map's height is the exact one within 2 cm; unknown cells cost the maximum. The hind feet's
// first footholds lie under the trunk, which the sensor never sees: there the height is the
// floor put in from the feet (mapping.loop.start_floor); the front ones and everything from
// about 0.5 m ahead are sensed (the accuracy figure is over all known cells).
void expect_start_map(const std::string& name) {
  const Config cfg = Config::load_default();
  Scenario sc(standing_sensed(name), cfg);
  ASSERT_NE(sc.pipeline(), nullptr);
  const mapping::TerrainPipeline& pipe = *sc.pipeline();
  EXPECT_EQ(pipe.scans(), 21);  // one 1 s sweep at 20 Hz
  EXPECT_EQ(&sc.planning_terrain(), &pipe.planning_map());
  const terrain::TerrainSpec& t = sc.terrain();
  const mapping::TerrainMap& map = pipe.map();
  const terrain::TerrainModel& planning = sc.planning_terrain();

  const auto params = coupled::CoupledParams::from_config(cfg, sc.model());
  const coupled::PreviewStart start = start_of(sc);
  const VecX x = coupled::heuristic_seed(params.preview, start, Vec2(params.speed, 0.0),
                                         params.preview.nominal());
  planners::preview::Rollout ro;
  planners::preview::rollout(params.preview, start, x, ro);
  std::vector<Vec2> points;
  for (const auto& ph : ro)
    if (ph.swing >= 0 && ph.duration > 1e-9) points.push_back(ph.feet_end[ph.swing]);
  ASSERT_EQ(points.size(), 4u);
  for (Foot f : kFeet) points.push_back(start.feet[idx(f)].head<2>());
  for (const Vec2& p : points) {
    ASSERT_TRUE(map.known(p.x(), p.y())) << name << " at " << p.transpose();
    EXPECT_NEAR(map.height(p.x(), p.y()), t.height(p.x(), p.y()), 0.02)
        << name << " at " << p.transpose();
    // Flat ground under and around the first footholds: cheap, also to the planner.
    EXPECT_LT(planning.cost(p.x(), p.y()), 0.8) << name << " at " << p.transpose();
  }
  // Unknown: behind the robot (the sensor looks ahead) and far ahead, beyond its range.
  for (const Vec2& p : {Vec2(-1.2, 0.0), Vec2(start.com_pos.x() + 3.0, 0.0)}) {
    EXPECT_FALSE(map.known(p.x(), p.y())) << name << " at " << p.transpose();
    EXPECT_EQ(map.cost(p.x(), p.y()), 1.0) << name << " at " << p.transpose();
    EXPECT_EQ(planning.cost(p.x(), p.y()), 1.0) << name << " at " << p.transpose();
  }
  const mapping::MapAccuracy acc = mapping::height_accuracy(map, t, 0.01);
  std::printf(
      "%s: %d start scans, mean %.1f ms, max %.1f ms; %d cells seen, %.1f %% within 1 cm, "
      "median %.1f mm, p95 %.1f mm\n",
      name.c_str(), pipe.scans(), pipe.total_scan_ms() / pipe.scans(), pipe.max_scan_ms(), acc.seen,
      100.0 * acc.fraction, 1e3 * acc.median_error, 1e3 * acc.p95_error);
  EXPECT_GT(acc.fraction, 0.9) << name;
  ::testing::Test::RecordProperty(name + "_within_1cm", std::to_string(acc.fraction));
  ::testing::Test::RecordProperty(name + "_scan_max_ms", std::to_string(pipe.max_scan_ms()));
}

TEST(SensedMap, StartScanMatchesTheExactTerrainAtTheFirstFootholdsOnThePallet) {
  expect_start_map("pallet");
  // The pallet (x 0.75..1.95, top 0.14) is within the sensor's reach up to about x 1.7: its top
  // is seen at its height, its front edge (riser and the drop window) is forbidden.
  const Config cfg = Config::load_default();
  Scenario sc(standing_sensed("pallet"), cfg);
  const terrain::TerrainModel& map = sc.planning_terrain();
  for (double x : {1.0, 1.3, 1.6}) {
    ASSERT_TRUE(map.known(x, 0.0)) << x;
    EXPECT_NEAR(map.height(x, 0.0), sc.terrain().height(x, 0.0), 0.02) << x;
  }
  EXPECT_GE(map.cost(0.74, 0.0), 0.8);
  EXPECT_GE(map.cost(0.76, 0.0), 0.8);
}

TEST(SensedMap, StartScanMatchesTheExactTerrainAtTheFirstFootholdsAtTheGap) {
  expect_start_map("gap25");
  // The gap (x 0.60..0.85) is forbidden on the sensed map, wherever the sensor saw into it.
  const Config cfg = Config::load_default();
  Scenario sc(standing_sensed("gap25"), cfg);
  const terrain::TerrainModel& map = sc.planning_terrain();
  for (double x = 0.61; x < 0.85; x += 0.02) EXPECT_GE(map.cost(x, 0.0), 0.8) << x;
}

// (b) Plan-only on the map sensed from the start: plan-only cannot move the robot, so the map is
// what the sensor saw standing at the start (to about 1.8 m ahead of the base). To a goal inside
// it the coupled planner arrives, and every touch-down is cheap on the EXACT terrain. (To a goal
// beyond it the planner holds at the edge of the known ground and gives up, its furthest
// foothold at x 1.85 on flat: measured, not a test, the holds and retries take over a minute.)
TEST(SensedMap, PlanOnlyOnFlatReachesAGoalInsideTheSensedMap) {
  const Config cfg = Config::load_default();
  Scenario sc(standing_sensed("flat"), cfg);
  const auto params = coupled::CoupledParams::from_config(cfg, sc.model());
  coupled::RecedingPlanner rp(params, sc.planning_terrain(), start_of(sc), Vec2(1.0, 0.0));
  const auto t0 = std::chrono::steady_clock::now();
  rp.plan_all();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(rp.reached_goal());
  EXPECT_GT(rp.touchdowns().size(), 8u);
  double max_exact = 0;
  for (const auto& td : rp.touchdowns()) {
    const double c = sc.terrain().cost(td.pos.x(), td.pos.y());
    max_exact = std::max(max_exact, c);
    EXPECT_LT(c, 0.8) << "t " << td.t << " at " << td.pos.transpose();
    EXPECT_NEAR(td.pos.z(), sc.terrain().height(td.pos.x(), td.pos.y()) + 0.02175, 0.02)
        << "t " << td.t;
  }
  std::printf(
      "flat sensed plan-only: reached=%d footholds=%zu max exact cost %.2f, %zu cycles in "
      "%.2f s\n",
      rp.reached_goal(), rp.touchdowns().size(), max_exact, rp.cycle_seconds().size(), s);
  RecordProperty("plan_seconds", std::to_string(s));
}

// (c) The closed loop on the sensed map: coupled planner + WBC on flat ground to 1 m, the map
// scanned every scan_period while it walks.
TEST(SensedMap, ClosedLoopWalksOnTheSensedMap) {
  const Config cfg = Config::load_default();
  ScenarioOptions o;
  o.terrain = "flat";
  o.controller = "wbc";
  o.planner = "coupled";
  o.map = "sensed";
  o.goal_x = 1.0;
  o.duration = 20.0;
  o.log = false;
  Scenario sc(o, cfg);
  const coupled::CoupledReferenceSource* source = nullptr;
  sc.set_source_wrapper([&](plan::ReferenceSource& s) -> plan::ReferenceSource& {
    source = dynamic_cast<const coupled::CoupledReferenceSource*>(&s);
    return s;
  });
  bool reached = false;
  double max_exact = 0;
  FootArray<bool> down{true, true, true, true};
  const eval::ScenarioResult r = sc.run([&](const sim::StepSample& s) {
    if (source) reached = source->planner().reached_goal();
    for (Foot f : kFeet) {
      const bool c = s.world.foot_contacts()[idx(f)].active;
      if (c && !down[idx(f)]) {
        const Vec3 p = s.world.foot_position(f);
        max_exact = std::max(max_exact, sc.terrain().cost(p.x(), p.y()));
      }
      down[idx(f)] = c;
    }
  });
  ASSERT_NE(source, nullptr);
  const double x_end = sc.world().com_position().x();
  std::printf(
      "flat sensed closed loop: fell=%d (%s) reached=%d x_end %.3f sim %.1f s wall %.1f s; "
      "%d scans (%d at the start), mean %.1f ms, max %.1f ms; max exact touch-down cost %.2f\n",
      r.metrics.fell, r.metrics.stop_reason.c_str(), reached, x_end, r.metrics.sim_time,
      r.metrics.wall_time, r.map.scans, r.map.start_scans, r.map.mean_scan_ms, r.map.max_scan_ms,
      max_exact);
  EXPECT_FALSE(r.metrics.fell) << r.metrics.stop_reason;
  EXPECT_TRUE(reached);
  EXPECT_GT(x_end, 1.0 - 0.1);
  EXPECT_LT(max_exact, 0.8);
  EXPECT_EQ(r.map.start_scans, 21);
  // One scan per scan_period of the run (the first at t = 0), after the start's.
  const int in_run = r.map.scans - r.map.start_scans;
  EXPECT_GE(in_run, static_cast<int>(r.metrics.sim_time / 0.25) - 1);
  EXPECT_LE(in_run, static_cast<int>(r.metrics.sim_time / 0.25) + 2);
  RecordProperty("scans", std::to_string(r.map.scans));
  RecordProperty("scan_max_ms", std::to_string(r.map.max_scan_ms));
  // The map's accuracy at the end of the run (mapping::compare_maps) in metrics.json's "map"
  // block: flat ground seen, its heights right, nothing priced below the exact cost.
  const nlohmann::json j = r.metrics.to_json();
  ASSERT_TRUE(j.contains("map"));
  const nlohmann::json& m = j["map"];
  EXPECT_EQ(m["scans"], r.map.scans);
  EXPECT_EQ(m["seen_cells"], r.map.accuracy.height.seen);
  EXPECT_GT(r.map.accuracy.height.seen, 1000);
  EXPECT_GT(m["height_within_1cm"].get<double>(), 0.95);
  EXPECT_EQ(m["cheaper_by_0_2"]["edge_or_gap"], 0);
  EXPECT_EQ(m["cheaper_by_0_2"]["other"], 0);
  std::printf("end map: %d cells seen, %.1f %% within 1 cm, %.1f %% costs within 0.1\n",
              r.map.accuracy.height.seen, 100 * r.map.accuracy.height.fraction,
              100 * r.map.accuracy.cost_fraction);
  // The exact map's run has no map block.
  EXPECT_FALSE(eval::RunMetrics{}.to_json().contains("map"));
}

TEST(SensedMap, UnknownMapIsAnInputErrorNamingTheOption) {
  const Config cfg = Config::load_default();
  ScenarioOptions o = standing_sensed("flat");
  o.map = "octomap";
  try {
    Scenario sc(o, cfg);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--map"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("octomap"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadstep
