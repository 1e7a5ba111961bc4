// The coupled planner (Sec. IV) and the whole-body controller (Sec. V) in closed loop in MuJoCo:
// the receding horizon replans every phase from its predicted state while the WBC tracks the
// committed plan. Every figure is measured from the simulation: speed from the simulated CoM,
// footholds and their terrain cost from each foot's first contact (MuJoCo's contacts), not from
// what the planner believes.
//
// A course's outcome depends on the solver's random stream (coupled.solver.seed): the search is
// chaotic, and any change to the planner moves which seeds cross. So every course runs at
// several seeds (kSeeds) and is held to a rate and a worst case over them, with bars the measured
// rates support (`quadstep bench [--map sensed] --course NAME --seeds 1,...,10`, figures at each
// test), never to one tuned seed. One test per course and map, so ctest runs them in parallel.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "quadstep/eval/course_run.h"
#include "support/bench_courses.h"

namespace quadstep {
namespace {

using eval::CourseRun;
using eval::ScenarioOptions;

// The solver seeds of every course (config/bench.yaml bench.seeds are the same three).
constexpr std::array<int, 3> kSeeds{1, 2, 3};

// The course of the closed-loop suite (config/bench.yaml bench.courses): terrain, duration, goal.
using test_support::bench_course;

double goal_margin() { return Config::load_default().get_positive("bench.goal_margin"); }

// One closed-loop course at solver seed `seed`: coupled planner + WBC, eval::run_course as
// `quadstep bench` runs it, with its figures printed.
CourseRun run_course(const eval::BenchCourse& c, const std::string& map, int seed) {
  Config cfg = Config::load_default();
  cfg.set("coupled.solver.seed=" + std::to_string(seed));
  ScenarioOptions o;
  o.terrain = c.terrain;
  o.duration = c.duration;
  o.goal_x = c.goal;
  o.log = false;
  o.map = map;
  const CourseRun r = eval::run_course(o, cfg);
  for (const auto& td : r.touchdowns)
    if (td.cost >= r.touchdown_limit)
      std::printf("  touch-down t=%.3f foot %d at (%.3f %.3f %.3f) cost %.2f\n", td.t, idx(td.foot),
                  td.pos.x(), td.pos.y(), td.pos.z(), td.cost);
  const auto [err_median, err_max] = r.foothold_error();
  const eval::RunMetrics& m = r.result.metrics;
  std::printf(
      "%-16s %s seed %d: %s; fell=%d (%s) planner_reached=%d x_end=%.3f goal=%.2f footholds=%zu "
      "avg_speed=%.3f m/s steady %.3f m/s max_td_cost=%.3f foothold error median %.1f max %.1f cm "
      "plan median %.1f ms max %.1f ms sim %.1f s wall %.1f s\n",
      c.terrain.c_str(), map.c_str(), seed, r.verdict(goal_margin()).c_str(), m.fell,
      m.stop_reason.c_str(), r.planner_reached, r.x_end, r.goal_x, r.touchdowns.size(),
      m.average_speed, r.steady_speed(), r.max_touchdown_cost(), 100 * err_median, 100 * err_max,
      r.plan_median_ms(), r.plan_max_ms(), m.sim_time, m.wall_time);
  return r;
}

// Each foot needs at least ceil(distance / 0.65) touch-downs to carry it from the start to where
// the CoM ended: 0.65 m is the longest step forward the planner's foothold bounds allow
// (config/coupled.yaml preview.step_x). Fewer executed touch-downs means the detector missed
// steps (and their terrain cost went unchecked) or the robot slid.
void expect_every_foot_stepped(const CourseRun& r, const std::string& name) {
  const int needed = static_cast<int>(std::ceil(std::max(r.x_end, 0.0) / 0.65));
  FootArray<int> steps{0, 0, 0, 0};
  for (const auto& td : r.touchdowns) ++steps[idx(td.foot)];
  for (Foot f : kFeet) EXPECT_GE(steps[idx(f)], needed) << name << " foot " << idx(f);
}

// The bar of a course over the seeds: at least `min_crossed` of kSeeds cross (eval::CourseRun::
// crossed: no fall, the planner at its goal, the CoM within the goal margin, every executed
// touch-down below the 0.8 boundary, no controller failure), and at EVERY seed, crossed or not,
// no fall, no controller failure and every foot stepped (the worst case).
struct Bar {
  int min_crossed = static_cast<int>(kSeeds.size());
};

void expect_course(const std::string& terrain, const std::string& map, const Bar& bar) {
  const eval::BenchCourse c = bench_course(terrain);
  const double margin = goal_margin();
  int crossed = 0;
  double worst_cost = 0, slowest = 1e9;
  std::string verdicts;
  for (const int seed : kSeeds) {
    const CourseRun r = run_course(c, map, seed);
    const std::string name = terrain + " " + map + " seed " + std::to_string(seed);
    const eval::RunMetrics& m = r.result.metrics;
    crossed += r.crossed(margin);
    verdicts += "\n  seed " + std::to_string(seed) + ": " + r.verdict(margin);
    EXPECT_FALSE(m.fell) << name << ": " << m.stop_reason;
    EXPECT_EQ(m.controller_failures, 0) << name;
    expect_every_foot_stepped(r, name);
    worst_cost = std::max(worst_cost, r.max_touchdown_cost());
    slowest = std::min(slowest, m.average_speed);
  }
  EXPECT_GE(crossed, bar.min_crossed)
      << terrain << " " << map << ": " << crossed << " of " << kSeeds.size() << verdicts;
  std::printf("%s %s: %d of %zu crossed, highest touch-down %.3f, slowest %.3f m/s\n",
              terrain.c_str(), map.c_str(), crossed, kSeeds.size(), worst_cost, slowest);
  ::testing::Test::RecordProperty("crossed", std::to_string(crossed));
  ::testing::Test::RecordProperty("max_touchdown_cost", std::to_string(worst_cost));
  ::testing::Test::RecordProperty("slowest_average_speed_mps", std::to_string(slowest));
}

// ---- Exact terrain: every course crosses at every seed (`quadstep bench --seeds 1,...,10`: 50 of
// 50 course x seed runs crossed; highest touch-downs flat 0.00, gap25 0.67, stones 0.45, pallet
// 0.01, stairs 0.00).

// Flat ground at the default command (coupled.horizon.speed 0.2 m/s, issue 27), the fastest
// walk: at every seed it crosses at a walking speed (the paper's: first lift-off to last
// touch-down, measured on the simulated CoM) of at least 14 cm/s, within what the WBC can do: no
// torque-limit or friction-cone violation and no joint above its 12 rad/s measured, the swing
// feet within 1 cm RMS of their reference. Measured at seeds 1-20 (`quadstep bench --course flat
// --seeds 1,...,20`): walking speed median 0.161, 0.143-0.17 m/s; swing RMS 0.4 cm; joint speed
// at most 7.4 rad/s. (The command feedback: CoupledPlanner.PlansFlatGroundAtTheCommandedSpeed.)
TEST(CoupledClosedLoop, WalksFlatGroundFastWithinTheLimits) {
  const eval::BenchCourse c = bench_course("flat");
  for (const int seed : kSeeds) {
    const CourseRun r = run_course(c, "exact", seed);
    const std::string name = "flat seed " + std::to_string(seed);
    const eval::RunMetrics& m = r.result.metrics;
    EXPECT_TRUE(r.crossed(goal_margin())) << name << ": " << r.verdict(goal_margin());
    expect_every_foot_stepped(r, name);
    EXPECT_GE(m.walking_speed, 0.14) << name;
    EXPECT_EQ(m.torque_limit_violations, 0) << name;
    EXPECT_EQ(m.friction_cone_violations, 0) << name;
    EXPECT_EQ(m.joint_speed_violations, 0) << name << ": max " << m.max_joint_speed << " rad/s";
    EXPECT_GT(m.swing_error_rms, 0.0) << name;  // the swings were measured
    EXPECT_LE(m.swing_error_rms, 0.01) << name;
    std::printf("%s: walking %.3f m/s, swing RMS %.2f cm (max %.2f), joint speed max %.1f rad/s\n",
                name.c_str(), m.walking_speed, 100 * m.swing_error_rms, 100 * m.swing_error_max,
                m.max_joint_speed);
    RecordProperty("walking_speed_mps_seed" + std::to_string(seed),
                   std::to_string(m.walking_speed));
  }
}

// The 25 cm gap: the first cheap cell past it (its 6 cm edge bands) is 0.38 m beyond the last
// one before it.
TEST(CoupledClosedLoop, CrossesTheTwentyFiveCentimetreGap) { expect_course("gap25", "exact", {}); }

// Seven 22 cm stones 8 cm below the platforms and 16 cm above the floor, whose 6 cm edge bands
// leave a 10 cm cheap core on each.
TEST(CoupledClosedLoop, CrossesTheSteppingStones) { expect_course("stepping_stones", "exact", {}); }

TEST(CoupledClosedLoop, CrossesThePallet) { expect_course("pallet", "exact", {}); }

// Stairs up: to the middle of the 0.42 m top (x 1.76..2.72), all four feet on it. Needs the
// WBC's swing task as a cost (a front HFE at its end-stop otherwise pushes the trunk up) and the
// planner's knees and HFE ranges from the predicted trunk pose (the shins otherwise touch the
// risers with the trunk pitched up to 0.34 rad).
TEST(CoupledClosedLoop, ClimbsTheStairs) { expect_course("stairs", "exact", {}); }

// ---- The sensed map: the terrain map the robot senses as it walks (depth sensor -> OctoMap ->
// costmap, a scan every 0.25 s; unknown cells forbidden), footholds costed on the exact terrain.
// The sensor's noise seed stays mapping.sensor.seed (as in `quadstep bench`); the solver seed
// varies. Measured at seeds 1-10 (`quadstep bench --map sensed --seeds 1,...,10`): 50 of 50
// crossed (highest exact touch-downs flat 0.00, gap25 0.32, stones 0.70, pallet 0.49, stairs
// 0.53). docs/coupled-planner.md has more seeds: gap25 59 of 60 and the stones 52 of 60 at seeds
// 1-60, pallet and stairs 30 of 30 at seeds 1-30. Bars: 3 of 3 where no measured seed failed; 2 of
// 3 on gap25 and the stones, where some did (at a rate of 0.87 a course passes 2 of 3 with
// probability 0.95, 3 of 3 with 0.66). Every failure measured there ended standing.

TEST(CoupledClosedLoop, WalksFlatGroundOnTheSensedMap) { expect_course("flat", "sensed", {}); }

// The 25 cm gap. The sensed bands at the gap are wider than the exact ones (drop window 0.08
// against 0.06: the near edge hides a strip), so the step across is longer; it needs the floor
// patch under the trunk's front (mapping.loop.start_floor_ahead). docs/coupled-planner.md: 59 of
// 60 at seeds 1-60.
TEST(CoupledClosedLoop, CrossesTheTwentyFiveCentimetreGapOnTheSensedMap) {
  expect_course("gap25", "sensed", {2});
}

// The stepping stones. The lower side of the stones' far edges and of the platforms' sides is
// hidden from the sensor by the edge itself; the map prices those edges from the rays that
// crossed the hidden columns (mapping.terrain.features.drop.shadow_*). docs/coupled-planner.md:
// 52 of 60 at seeds 1-60, every failure a touch-down at exact cost 0.87-1.0 at the goal.
TEST(CoupledClosedLoop, CrossesTheSteppingStonesOnTheSensedMap) {
  expect_course("stepping_stones", "sensed", {2});
}

TEST(CoupledClosedLoop, CrossesThePalletOnTheSensedMap) { expect_course("pallet", "sensed", {}); }

TEST(CoupledClosedLoop, ClimbsTheStairsOnTheSensedMap) { expect_course("stairs", "sensed", {}); }

}  // namespace
}  // namespace quadstep
