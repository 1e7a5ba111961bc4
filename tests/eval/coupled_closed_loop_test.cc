// The coupled planner (Sec. IV) and the whole-body controller (Sec. V) in closed loop in MuJoCo:
// the receding horizon replans every phase from its predicted state while the WBC tracks the
// committed plan. Every figure is measured from the simulation: speed from the simulated CoM,
// footholds and their terrain cost from each foot's first contact (MuJoCo's contacts), not from
// what the planner believes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "quadstep/eval/course_run.h"

namespace quadstep {
namespace {

using eval::CourseRun;
using eval::ScenarioOptions;

// One closed-loop course: coupled planner + WBC to `goal_x` (default: the terrain's goal),
// eval::run_course, with its figures printed.
CourseRun run_course(const std::string& terrain, double duration,
                     std::optional<double> goal_x = std::nullopt,
                     const std::string& map = "exact") {
  ScenarioOptions o;
  o.terrain = terrain;
  o.duration = duration;
  o.goal_x = goal_x;
  o.log = false;
  o.map = map;
  const CourseRun r = eval::run_course(o, Config::load_default());
  for (const auto& td : r.touchdowns)
    if (td.cost >= r.touchdown_limit)
      std::printf("  touch-down t=%.3f foot %d at (%.3f %.3f %.3f) cost %.2f\n", td.t, idx(td.foot),
                  td.pos.x(), td.pos.y(), td.pos.z(), td.cost);
  const auto [err_median, err_max] = r.foothold_error();
  const eval::RunMetrics& m = r.result.metrics;
  std::printf(
      "%-16s fell=%d (%s) planner_reached=%d x_end=%.3f goal=%.2f footholds=%zu avg_speed=%.3f "
      "m/s max_td_cost=%.3f foothold error median %.1f max %.1f cm plan median %.1f ms max %.1f ms "
      "sim %.1f s wall %.1f s\n",
      terrain.c_str(), m.fell, m.stop_reason.c_str(), r.planner_reached, r.x_end, r.goal_x,
      r.touchdowns.size(), m.average_speed, r.max_touchdown_cost(), 100 * err_median,
      100 * err_max, r.plan_median_ms(), r.plan_max_ms(), m.sim_time, m.wall_time);
  return r;
}

// The bar of every course: at the goal (within 10 cm), standing, no touch-down on an edge or in
// a gap (the exact terrain cost at every executed first contact below the 0.8 boundary).
void expect_course(const CourseRun& r, const std::string& name) {
  const eval::RunMetrics& m = r.result.metrics;
  EXPECT_FALSE(m.fell) << name << ": " << m.stop_reason;
  EXPECT_TRUE(r.planner_reached) << name;
  EXPECT_GT(r.x_end, r.goal_x - 0.1) << name;
  EXPECT_LT(r.max_touchdown_cost(), 0.8) << name;
  EXPECT_GT(r.touchdowns.size(), 4u) << name;
  EXPECT_EQ(m.controller_failures, 0) << name;
  const auto [err_median, err_max] = r.foothold_error();
  ::testing::Test::RecordProperty(name + "_footholds", std::to_string(r.touchdowns.size()));
  ::testing::Test::RecordProperty(name + "_average_speed_mps", std::to_string(m.average_speed));
  ::testing::Test::RecordProperty(name + "_max_touchdown_cost",
                                  std::to_string(r.max_touchdown_cost()));
  ::testing::Test::RecordProperty(name + "_plan_median_ms", std::to_string(r.plan_median_ms()));
  ::testing::Test::RecordProperty(name + "_foothold_error_median_m", std::to_string(err_median));
  ::testing::Test::RecordProperty(name + "_foothold_error_max_m", std::to_string(err_max));
  ::testing::Test::RecordProperty(name + "_plan_max_ms", std::to_string(r.plan_max_ms()));
}

// Flat ground: the commanded 10 cm/s ± 10 %, measured on the simulated CoM over the walking part
// (from the 4th executed touch-down to the 4th last: no launch, no stop).
TEST(CoupledClosedLoop, WalksFlatGroundAtTheCommandedSpeed) {
  const CourseRun r = run_course("flat", 40.0);
  expect_course(r, "flat");
  ASSERT_GT(r.planned.size(), 10u);
  // The walking part: from the 4th planned touch-down to the 4th last (as the plan-only test),
  // speed of the simulated CoM over it.
  const double v = r.steady_speed();
  std::printf("flat steady speed %.4f m/s\n", v);
  EXPECT_NEAR(v, 0.1, 0.01);
  RecordProperty("flat_steady_speed_mps", std::to_string(v));
}

// The 25 cm gap: the first cheap cell past it (its 6 cm edge bands) is 0.38 m beyond the last
// one before it.
TEST(CoupledClosedLoop, CrossesTheTwentyFiveCentimetreGap) {
  expect_course(run_course("gap25", 40.0), "gap25");
}

// Seven 22 cm stones 8 cm below the platforms and 16 cm above the floor, whose 6 cm edge bands
// leave a 10 cm cheap core on each.
TEST(CoupledClosedLoop, CrossesTheSteppingStones) {
  expect_course(run_course("stepping_stones", 40.0), "stepping_stones");
}

TEST(CoupledClosedLoop, CrossesThePallet) { expect_course(run_course("pallet", 45.0), "pallet"); }

// The 25 cm gap on the terrain map the robot senses as it walks (depth sensor → OctoMap →
// costmap, a scan every 0.25 s; unknown cells forbidden), footholds costed on the exact terrain.
// The sensed bands at the gap are wider than the exact ones (drop window 0.08 against 0.06: the
// near edge hides a strip), so the step across is longer. It needs the floor patch under the
// trunk's front (mapping.loop.start_floor_ahead): without it nothing was cheap from x 0.38 to
// 0.52 and it crossed at 1 of solver seeds 1-3. With it, seeds 1-3 all crossed. The crossing is
// marginal: the cheap cells in the feet's rows are about 0.52 -> 0.93 m apart on the sensed map
// (8 cm drop bands) against 0.54 -> 0.92 m on the exact one. With the shadow rule (below) it
// crosses at seeds 1, 4, 5 of 1-5 (48 / 24 / 25 footholds, highest touch-down 0.000 / 0.000 /
// 0.036) and holds before the gap at 2 and 3 (CoM x 0.29 / 0.27, no fall); without the rule it
// crossed at 1, 2, 3, 5 and held at 4 (CoM x 0.27).
TEST(CoupledClosedLoop, CrossesTheTwentyFiveCentimetreGapOnTheSensedMap) {
  expect_course(run_course("gap25", 40.0, std::nullopt, "sensed"), "gap25_sensed");
}

// The stepping stones on the sensed map, as above. The lower side of the stones' far edges and
// of the platforms' sides is hidden from the sensor by the edge itself; the map prices those
// edges from the rays that crossed the hidden columns (mapping.terrain.features.drop.shadow_*).
// Without that the sensed bands there were 2 cm narrower than the exact ones, and at solver seeds
// 1-5 the highest touch-downs cost 0.76 / 1.00 / 0.67 / 0.50 / 0.75 (seed 2: RF 4.7 cm from the
// goal platform's far edge); with it 0.21 / 0.00 / 0.25 / 0.17 / 0.46, all five across
// (`quadstep bench --map sensed --course stepping_stones --seeds 1,2,3,4,5`).
TEST(CoupledClosedLoop, CrossesTheSteppingStonesOnTheSensedMap) {
  expect_course(run_course("stepping_stones", 45.0, std::nullopt, "sensed"),
                "stepping_stones_sensed");
}

// Stairs up: to the middle of the 0.42 m top (x 1.76..2.72), all four feet on it. Needs the
// WBC's swing task as a cost (a front HFE at its end-stop otherwise pushes the trunk up) and the
// planner's knees and HFE ranges from the predicted trunk pose (the shins otherwise touch the
// risers with the trunk pitched up to 0.34 rad).
TEST(CoupledClosedLoop, ClimbsTheStairs) {
  expect_course(run_course("stairs", 40.0, 2.24), "stairs");
}

}  // namespace
}  // namespace quadstep
