// The decoupled planner (Sec. II-A: ARA* body path, footholds, quintic CoM) and the whole-body
// controller in closed loop in MuJoCo, judged by the same bar as the coupled planner
// (eval::run_course: no fall, the planner at its goal, the CoM at the goal line, every executed
// touch-down below the terrain boundary on the exact terrain, no controller failure).
//
// On the exact map a decoupled run has no random stream (ARA* and the QPs are deterministic, the
// exact terrain has no noise): one run per course is the whole distribution. On the sensed map
// the depth noise's seed (mapping.sensor.seed) varies, so the run is held to a rate over seeds.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "quadstep/eval/course_run.h"
#include "support/bench_courses.h"
#include "quadstep/eval/family_suite.h"

namespace quadstep {
namespace {

using test_support::bench_course;

eval::CourseRun run_decoupled(const std::string& terrain, const std::string& map, int seed,
                              bool terrain_goal = false) {
  Config cfg = Config::load_default();
  cfg.set("mapping.sensor.seed=" + std::to_string(seed));
  eval::BenchCourse c = bench_course(terrain);
  if (terrain_goal) {
    c.goal.reset();  // the terrain's own goal (the stairs: up and down again), its time rule
    c.duration = eval::course_duration(terrain::TerrainSpec::load(terrain), cfg);
  }
  eval::ScenarioOptions o;
  o.terrain = c.terrain;
  o.duration = c.duration;
  o.goal_x = c.goal;
  o.log = false;
  o.map = map;
  o.planner = "decoupled";
  const eval::CourseRun r = eval::run_course(o, cfg);
  const auto [err_median, err_max] = r.foothold_error();
  std::printf("%-16s %s seed %d: %s; footholds %zu, max exact cost %.2f, foothold error median "
              "%.1f max %.1f cm, %zu plans, sim %.1f s\n",
              terrain.c_str(), map.c_str(), seed,
              r.verdict(cfg.get_positive("bench.goal_margin")).c_str(), r.touchdowns.size(),
              r.max_touchdown_cost(), 100 * err_median, 100 * err_max, r.cycle_seconds.size(),
              r.result.metrics.sim_time);
  return r;
}

void expect_crossed(const eval::CourseRun& r, const std::string& name) {
  const double margin = Config::load_default().get_positive("bench.goal_margin");
  EXPECT_EQ(r.result.metrics.planner, "decoupled") << name;
  EXPECT_TRUE(r.crossed(margin)) << name << ": " << r.verdict(margin);
  EXPECT_FALSE(r.result.metrics.fell) << name;
  EXPECT_LT(r.max_touchdown_cost(), r.touchdown_limit) << name;
  EXPECT_EQ(r.result.metrics.controller_failures, 0) << name;
  EXPECT_FALSE(r.planned.empty()) << name << ": the planner's touch-downs reach the recorder";
  // The paper's foothold error is about 2 cm (with state estimation); on the true state the WBC
  // tracks the slow crawl closely.
  EXPECT_LE(r.foothold_error().first, 0.02) << name;
}

TEST(DecoupledClosedLoop, WalksFlatGround) { expect_crossed(run_decoupled("flat", "exact", 1), "flat"); }

TEST(DecoupledClosedLoop, CrossesTheTwentyFiveCentimetreGap) {
  expect_crossed(run_decoupled("gap25", "exact", 1), "gap25");
}

TEST(DecoupledClosedLoop, CrossesTheSteppingStones) {
  expect_crossed(run_decoupled("stepping_stones", "exact", 1), "stepping_stones");
}

// Onto the pallet and down again: the shins clear its edges (the stance and late-swing shin
// checks of the foothold stage; without them a hind shin hit the near edge, a front one the far).
TEST(DecoupledClosedLoop, CrossesThePallet) {
  expect_crossed(run_decoupled("pallet", "exact", 1), "pallet");
}

// Up the stairs to bench.yaml's goal on the top, and the whole stairs terrain, up and down.
TEST(DecoupledClosedLoop, ClimbsTheStairs) {
  expect_crossed(run_decoupled("stairs", "exact", 1), "stairs up");
}

TEST(DecoupledClosedLoop, ClimbsTheStairsUpAndDown) {
  expect_crossed(run_decoupled("stairs", "exact", 1, true), "stairs up and down");
}

// The sensed map: planned on the map of the standing start's scans, replanned as the map grows.
TEST(DecoupledClosedLoop, CrossesTheTwentyFiveCentimetreGapOnTheSensedMap) {
  const double margin = Config::load_default().get_positive("bench.goal_margin");
  int crossed = 0;
  for (int seed : {1, 2, 3}) {
    const eval::CourseRun r = run_decoupled("gap25", "sensed", seed);
    crossed += r.crossed(margin);
    EXPECT_FALSE(r.result.metrics.fell) << "seed " << seed;
    EXPECT_LT(r.max_touchdown_cost(), r.touchdown_limit) << "seed " << seed;
  }
  EXPECT_GE(crossed, 2) << "of 3 seeds";
}

}  // namespace
}  // namespace quadstep
