// The coupled planner (Sec. IV-B) in plan-only mode on exact terrain: the cost terms (9)-(14),
// feasibility (a CoP violation is never feasible), the receding horizon to the goal, speed on flat
// ground, kinematic reach (leg IK) of every planned stance foot, terrain cost at every touch-down,
// planning time, and no allocation per cost evaluation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "quadstep/core/math.h"
#include "quadstep/core/paths.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/planners/coupled/seeds.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/terrain/terrain_spec.h"
#include "support/standing_pose.h"
#include "support/alloc_counter.h"

namespace quadstep::planners::coupled {
namespace {

using preview::Layout;

// The solver seeds of the plan-only tests whose outcome depends on the random stream (the courses,
// the search devices' effects): one seed's course is one sample of a chaotic search, and the
// devices' effects are averages. QUADSTEP_TEST_SEEDS="1,2,...,9" runs them at other seeds (how
// the figures in their comments were measured); the bars are set for the default seeds.
std::vector<std::uint64_t> test_seeds() {
  std::vector<std::uint64_t> seeds;
  if (const char* env = std::getenv("QUADSTEP_TEST_SEEDS")) {
    std::stringstream in(env);
    std::string item;
    while (std::getline(in, item, ',')) seeds.push_back(std::stoull(item));
  }
  if (seeds.empty()) seeds = {1, 2, 3};
  return seeds;
}

robot::RobotModel& hyq() {
  static robot::RobotModel model(data_path("models/hyq/hyq.xml").string());
  return model;
}

const CoupledParams& params() {
  static const CoupledParams p = CoupledParams::from_config(Config::load_default(), hyq());
  return p;
}

// Standing at the terrain's start: CoM above the origin, feet in the stance frame.
PreviewStart standing(const terrain::TerrainModel& t, const Vec2& at = Vec2::Zero()) {
  const PreviewParams& p = params().preview;
  FootArray<Vec3> feet;
  for (Foot f : kFeet) {
    const Vec2 xy = at + p.stance[idx(f)];
    feet[idx(f)] = Vec3(xy.x(), xy.y(), t.height(xy.x(), xy.y()) + p.foot_radius);
  }
  const double z = t.height(at.x(), at.y()) + p.body_height;
  return preview_start(0.0, Vec3(at.x(), at.y(), z), Vec3::Zero(), feet);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// One run of an effect test: the course planned from the standing start with `p` at solver seed
// `seed` (test_seeds()); whether it reached the goal, its highest planned touch-down cost and its
// CMA-ES work.
struct EffectRun {
  bool reached = false;
  double max_td = 0.0;
  CycleWork work;
};
EffectRun plan_effect_run(const terrain::TerrainSpec& t, CoupledParams p, std::uint64_t seed) {
  p.solver.seed = seed;
  RecedingPlanner rp(p, t, standing(t), t.goal());
  rp.plan_all();
  EffectRun r;
  r.reached = rp.reached_goal();
  for (const Touchdown& td : rp.touchdowns()) r.max_td = std::max(r.max_td, td.cost);
  r.work = rp.work();
  return r;
}

// An effect of a search device over the seeds: a figure of the work with the device and without
// it at each seed. The effect is claimed as a cut of the summed work (ratio = sum with / sum
// without, below `max_ratio`) that holds at most seeds (the device does no worse at
// `min_not_worse` or more of them); both printed per seed for the comments' figures. Each bar
// was set from the ratios measured at seeds 1-9 (QUADSTEP_TEST_SEEDS=1,...,9): above the highest
// summed ratio of ANY three of those nine seeds, so it does not hang on which three seeds we run.
void expect_effect(const std::string& what, const std::vector<std::uint64_t>& seeds,
                   const std::vector<double>& with, const std::vector<double>& without,
                   double max_ratio, int min_not_worse) {
  double sum_with = 0, sum_without = 0;
  int not_worse = 0;
  std::string per_seed;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    sum_with += with[i];
    sum_without += without[i];
    not_worse += with[i] <= without[i];
    char line[96];
    std::snprintf(line, sizeof line, " %d: %.0f/%.0f=%.2f", static_cast<int>(seeds[i]), with[i],
                  without[i], without[i] > 0 ? with[i] / without[i] : 0.0);
    per_seed += line;
  }
  const double ratio = sum_without > 0 ? sum_with / sum_without : 0.0;
  std::printf("%s: with/without summed %.0f / %.0f = %.3f, not worse at %d of %zu seeds;%s\n",
              what.c_str(), sum_with, sum_without, ratio, not_worse, seeds.size(),
              per_seed.c_str());
  EXPECT_GT(sum_without, 0.0) << what;
  EXPECT_LT(ratio, max_ratio) << what << ";" << per_seed;
  EXPECT_GE(not_worse, min_not_worse) << what << ";" << per_seed;
  ::testing::Test::RecordProperty("ratio", std::to_string(ratio));
}

struct CourseReport {
  bool reached = false;
  double speed = 0, max_td_cost = 0, median_ms = 0, max_ms = 0, total_ms = 0;
  int footholds = 0, holds = 0;
};

CourseReport plan_course(const std::string& name, RecedingPlanner** out = nullptr) {
  static std::vector<std::unique_ptr<terrain::TerrainSpec>> keep;
  static std::vector<std::unique_ptr<RecedingPlanner>> keep_planners;
  const terrain::TerrainSpec raw = terrain::TerrainSpec::load(name);
  keep.push_back(std::make_unique<terrain::TerrainSpec>(raw));
  const terrain::TerrainSpec& t = *keep.back();
  keep_planners.push_back(std::make_unique<RecedingPlanner>(params(), t, standing(t), t.goal()));
  RecedingPlanner& rp = *keep_planners.back();
  rp.plan_all();
  CourseReport r;
  r.reached = rp.reached_goal();
  const double dx = rp.predicted().com_pos.x();
  r.speed = dx / rp.plan().duration();
  for (const Touchdown& td : rp.touchdowns()) r.max_td_cost = std::max(r.max_td_cost, td.cost);
  r.footholds = static_cast<int>(rp.touchdowns().size());
  r.holds = rp.holds();
  r.median_ms = 1e3 * median(rp.cycle_seconds());
  for (double s : rp.cycle_seconds()) {
    r.max_ms = std::max(r.max_ms, 1e3 * s);
    r.total_ms += 1e3 * s;
  }
  std::printf(
      "%-16s reached=%d footholds=%d speed=%.3f m/s holds=%d retries=%d max td cost %.2f  cycle "
      "median %.2f ms max %.2f ms total %.1f ms (%zu cycles)\n",
      name.c_str(), r.reached, r.footholds, r.speed, r.holds, rp.retries(), r.max_td_cost,
      r.median_ms, r.max_ms, r.total_ms, rp.cycle_seconds().size());
  if (out) *out = &rp;
  return r;
}

// The nominal cycle from `s` (standing at x 0.3 on gap25) with LF at the stance-frame point of
// its touch-down CoM: x ≈ 0.63 + travel, in the gap (0.60–0.85).
VecX lf_in_the_gap(const PreviewStart& s) {
  VecX x = params().preview.nominal();
  preview::Rollout ro;
  preview::rollout(params().preview, s, x, ro);
  x.segment<2>(Layout::footshift(2)) = preview::foothold_variables(
      params().preview, Foot::LF, ro[2].end.com_pos.head<2>(), s.feet[idx(Foot::LF)].head<2>(),
      ro[2].end.com_pos.head<2>() + params().preview.stance[idx(Foot::LF)], 0.0);
  return x;
}

TEST(CoupledPlanner, CopViolationIsNeverFeasible) {
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  PreviewProblem prob(params().preview, params().cost, flat);
  prob.set_start(standing(flat));
  prob.set_command(Vec2(0.1, 0.0));
  VecX x = params().preview.nominal();
  // The CoP pushed far outside the LH-swing triangle.
  x[Layout::cop_shift(0)] = -0.25;
  x[Layout::cop_shift(0) + 1] = 0.25;
  const CostBreakdown b = prob.breakdown(x);
  EXPECT_GT(b.cop_violation, 0.0);
  EXPECT_FALSE(b.feasible());
  EXPECT_GE(b.total, params().cost.cop.offset);
}

TEST(CoupledPlanner, TerrainBoundaryAtEightyPercent) {
  // A foothold in the gap costs 1 > 0.8: a violation of the terrain soft constraint.
  const terrain::TerrainSpec gap = terrain::TerrainSpec::load("gap25");
  PreviewProblem prob(params().preview, params().cost, gap);
  PreviewStart s = standing(gap, Vec2(0.3, 0.0));
  prob.set_start(s);
  prob.set_command(Vec2(0.1, 0.0));
  const CostBreakdown b = prob.breakdown(lf_in_the_gap(s));
  EXPECT_GT(b.max_touchdown_cost, 0.8);
  EXPECT_GT(b.terrain_violation, 0.0);
  EXPECT_FALSE(b.feasible());
}

// Swing foot speed (issue 27, CostParams::max_swing_vertical_speed): a cycle stepping the front
// feet onto the pallet (14 cm) with every swing at its shortest (0.45 s, a 0.35 s foot motion:
// 3.75 × 0.24 m / 0.35 s = 2.6 m/s down from the apex) violates the bound, the same cycle with
// its swings at their longest does not; without the bound neither does.
TEST(CoupledPlanner, ShortSwingsUpAStepViolateTheSwingSpeedBound) {
  const terrain::TerrainSpec pallet = terrain::TerrainSpec::load("pallet");
  CoupledParams on = params(), off = params();
  ASSERT_GT(on.cost.max_swing_vertical_speed, 0.0);
  off.cost.max_swing_vertical_speed = 0.0;
  PreviewProblem with(on.preview, on.cost, pallet), without(off.preview, off.cost, pallet);
  const PreviewStart s = standing(pallet, Vec2(0.3, 0.0));
  VecX lower, upper;
  on.preview.bounds(lower, upper);
  for (const bool shortest : {true, false}) {
    VecX x = on.preview.nominal();
    for (int slot = 0; slot < preview::kNumSlots; ++slot) {
      if (!Layout::is_swing(slot)) continue;
      x[Layout::duration(slot)] =
          shortest ? lower[Layout::duration(slot)] : upper[Layout::duration(slot)];
      // The front feet (at x 0.63) step 20 cm forward, onto the pallet (x 0.75-1.95).
      if (preview::kScheduleSwing[slot] <= idx(Foot::RF)) x[Layout::footshift(slot)] = 0.2;
    }
    double steps_up = 0.0;  // the highest step of the cycle's swings
    with.set_start(s);
    with.set_command(Vec2(0.1, 0.0));
    without.set_start(s);
    without.set_command(Vec2(0.1, 0.0));
    with.evaluate(x);
    for (const preview::PhaseRollout& ph : with.last_rollout())
      if (ph.swing >= 0 && ph.duration > 1e-9)
        steps_up = std::max(steps_up, pallet.height(ph.feet_end[ph.swing].x(),
                                                    ph.feet_end[ph.swing].y()) -
                                          pallet.height(ph.feet_start[ph.swing].x(),
                                                        ph.feet_start[ph.swing].y()));
    ASSERT_NEAR(steps_up, 0.14, 1e-9) << "a front foot steps onto the pallet";
    const CostBreakdown a = with.breakdown(x), b = without.breakdown(x);
    if (shortest)
      EXPECT_GT(a.reach_violation, b.reach_violation + 0.01);
    else
      EXPECT_NEAR(a.reach_violation, b.reach_violation, 1e-12);
  }
}

TEST(CoupledPlanner, OptimizedCycleIsFeasibleOnFlatGround) {
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  // From rest the planner launches first (a four-foot phase); the cycle starts after it.
  RecedingPlanner launch(params(), flat, standing(flat), flat.goal());
  launch.step();
  CoupledPlanner planner(params(), flat);
  const CycleResult r =
      planner.optimize(launch.predicted(), Vec2(0.1, 0.0), params().preview.nominal());
  EXPECT_TRUE(r.feasible);
  EXPECT_GT(r.cost.min_cop_margin, params().preview.stability_margin - 1e-9);
  std::printf(
      "cycle: %.2f ms, %ld evaluations, cost %.3f (velocity %.4f, cot %.4f, cop %.4f, model %.4f, "
      "terrain %.4f, reach %.4f)\n",
      1e3 * r.seconds, r.evaluations, r.cost.total, r.cost.velocity, r.cost.cot,
      r.cost.cop_violation, r.cost.model_violation, r.cost.terrain_violation,
      r.cost.reach_violation);
}

TEST(CoupledPlanner, CostEvaluationAllocatesNothing) {
  const terrain::TerrainSpec flat = terrain::TerrainSpec::load("flat");
  PreviewProblem prob(params().preview, params().cost, flat);
  prob.set_start(standing(flat));
  prob.set_command(Vec2(0.1, 0.0));
  const VecX x = params().preview.nominal();
  prob.evaluate(x);
  double sum = 0;
  {
    const quadstep::testing::AllocationCounter allocations;
    for (int i = 0; i < 10000; ++i) sum += prob.evaluate(x);
    EXPECT_EQ(allocations.count(), 0);
  }
  EXPECT_TRUE(std::isfinite(sum));
}

// Two problems on `t` (one for one-by-one reference evaluations, one for the batch calls), both
// from the standing start at 0.1 m/s, and `cols` random decision vectors inside the bounds, drawn
// from a generator seeded with `seed`.
struct BatchSetup {
  BatchSetup(const terrain::TerrainModel& t, int cols, unsigned seed)
      : reference(params().preview, params().cost, t), batch(params().preview, params().cost, t) {
    for (PreviewProblem* p : {&reference, &batch}) {
      p->set_start(standing(t));
      p->set_command(Vec2(0.1, 0.0));
    }
    VecX lo, hi;
    params().preview.bounds(lo, hi);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    X.resize(lo.size(), cols);
    for (int k = 0; k < X.cols(); ++k)
      for (Eigen::Index i = 0; i < X.rows(); ++i) X(i, k) = lo(i) + (hi(i) - lo(i)) * u(rng);
  }
  PreviewProblem reference, batch;
  MatX X;
};

// The four queries of a terrain and nothing else: TerrainModel's own max_height (+inf, no shin
// run skipped) and distance_to_cheap (every ring searched).
class PlainTerrain final : public terrain::TerrainModel {
 public:
  explicit PlainTerrain(const terrain::TerrainModel& t) : t_(t) {}
  double height(double x, double y) const override { return t_.height(x, y); }
  Vec3 normal(double x, double y) const override { return t_.normal(x, y); }
  double cost(double x, double y) const override { return t_.cost(x, y); }
  bool known(double x, double y) const override { return t_.known(x, y); }

 private:
  const terrain::TerrainModel& t_;
};

// Level ground whose every cell costs `c` (a hand-made oracle for the terrain term).
class UniformCostGround final : public terrain::TerrainModel {
 public:
  explicit UniformCostGround(double c) : c_(c) {}
  double height(double, double) const override { return 0.0; }
  Vec3 normal(double, double) const override { return Vec3::UnitZ(); }
  double cost(double, double) const override { return c_; }
  bool known(double, double) const override { return true; }

 private:
  double c_;
};

// The terrain term of (9), (12): w_terrain × the sum of the new footholds' costs. On level ground
// of uniform cost c below the boundary the cost of a cycle exceeds the same cycle's on free
// ground by exactly w_terrain · c · (its swings), and the breakdown's terrain term is c · swings.
TEST(CoupledPlanner, TerrainTermAddsTheFootholdCosts) {
  const UniformCostGround free_ground(0.0), costly(0.3);
  PreviewProblem a(params().preview, params().cost, free_ground),
      b(params().preview, params().cost, costly);
  for (PreviewProblem* p : {&a, &b}) {
    p->set_start(standing(free_ground));
    p->set_command(Vec2(0.1, 0.0));
  }
  const VecX x = params().preview.nominal();
  int swings = 0;
  a.evaluate(x);
  for (const preview::PhaseRollout& ph : a.last_rollout())
    swings += ph.swing >= 0 && ph.duration > 1e-9;
  ASSERT_EQ(swings, 4);
  const CostBreakdown ca = a.breakdown(x), cb = b.breakdown(x);
  EXPECT_EQ(ca.terrain, 0.0);
  EXPECT_NEAR(cb.terrain, 0.3 * swings, 1e-12);
  EXPECT_NEAR(cb.total - ca.total, params().cost.terrain * 0.3 * swings, 1e-9);
  EXPECT_NEAR(cb.max_touchdown_cost, 0.3, 1e-12);
}

// TerrainSpec's shortcuts in the cost, the shin samples skipped under its max_height and the
// distance to a cheap cell started at its bound, leave every cost as the plain queries give it,
// bit for bit: every built-in terrain, standing starts every 0.25 m from the start to the goal
// (where all four feet have ground), candidates around the nominal crawl and across the box.
// Most of them violate the terrain constraint (shins, footholds), some do not.
TEST(CoupledPlanner, TerrainShortcutsKeepTheCost) {
  VecX lo, hi;
  params().preview.bounds(lo, hi);
  const VecX nominal = params().preview.nominal();
  long evaluations = 0, violating = 0;
  srand(3);
  for (const std::string& name : terrain::TerrainSpec::builtin_names()) {
    const terrain::TerrainSpec t = terrain::TerrainSpec::load(name);
    const PlainTerrain plain(t);
    PreviewProblem fast(params().preview, params().cost, t);
    PreviewProblem slow(params().preview, params().cost, plain);
    const Vec2 a(t.start().x, t.start().y), b = t.goal();
    const int steps = static_cast<int>((b - a).norm() / 0.25);
    for (int i = 0; i <= steps; ++i) {
      const Vec2 at = a + (b - a) * (static_cast<double>(i) / std::max(steps, 1));
      const PreviewStart start = standing(t, at);
      bool ground = std::isfinite(start.com_pos.z());
      for (const Vec3& f : start.feet) ground = ground && std::isfinite(f.z());
      if (!ground) continue;
      for (PreviewProblem* p : {&fast, &slow}) {
        p->set_start(start);
        p->set_command(Vec2(0.1, 0.0));
      }
      for (int k = 0; k < 60; ++k) {
        const VecX u = 0.5 * (VecX::Random(lo.size()).array() + 1.0).matrix();
        const VecX x = k % 2 ? VecX(lo + (hi - lo).cwiseProduct(u))
                             : VecX((nominal + 0.15 * (hi - lo).cwiseProduct(u - VecX::Constant(
                                                                     lo.size(), 0.5)))
                                        .cwiseMax(lo)
                                        .cwiseMin(hi));
        const CostBreakdown bf = fast.breakdown(x), bs = slow.breakdown(x);
        ASSERT_EQ(bf.total, bs.total) << name << " start " << i << " candidate " << k;
        ASSERT_EQ(bf.terrain_violation, bs.terrain_violation) << name;
        ++evaluations;
        violating += bs.terrain_violation > 0;
      }
    }
  }
  EXPECT_GT(evaluations, 3000);
  EXPECT_GT(violating, evaluations / 10) << violating << " of " << evaluations;
  EXPECT_GT(evaluations - violating, evaluations / 50) << violating << " of " << evaluations;
}

// Branch and bound over a generation (PreviewProblem::bound_batch, complete_batch), on the
// stepping stones from random decision vectors and random ranking offsets: every bound and every
// value is at most the full cost, the μ best by cost + offset and the best cost are exact, at
// least a quarter of the candidates end at their bound, and no generation
// allocates once the buffers have grown.
TEST(CoupledPlanner, BranchAndBoundKeepsTheHeadExact) {
  const terrain::TerrainSpec stones = terrain::TerrainSpec::load("stepping_stones");
  for (const int cols : {24, 48, 7}) {
    BatchSetup b(stones, cols, 17 + cols);
    const MatX& X = b.X;
    const int mu = cols / 2;
    VecX exact(cols), offset(cols);
    for (int k = 0; k < cols; ++k) exact(k) = b.reference.evaluate(X.col(k));
    srand(3 + cols);
    for (int k = 0; k < cols; ++k) offset(k) = k % 3 == 0 ? 0.0 : 50.0 * (rand() % 100) / 100.0;
    // The head: the μ smallest exact + offset, and the smallest exact cost.
    std::vector<int> order(cols);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int c) {
      return exact(a) + offset(a) < exact(c) + offset(c) || (exact(a) + offset(a) == exact(c) + offset(c) && a < c);
    });
    std::vector<bool> head(cols, false);
    for (int r = 0; r < mu; ++r) head[order[r]] = true;
    int best = 0;
    for (int k = 1; k < cols; ++k)
      if (exact(k) < exact(best)) best = k;
    head[best] = true;
    {
      PreviewProblem* p = &b.batch;
      VecX f(cols), lower(cols);
      const long completed0 = p->completed_evaluations(), evals0 = p->evaluations();
      ASSERT_TRUE(p->bound_batch(X, lower));
      p->complete_batch(offset, mu, f);
      EXPECT_EQ(p->evaluations() - evals0, cols);
      const long completed = p->completed_evaluations() - completed0;
      for (int k = 0; k < cols; ++k) {
        EXPECT_LE(lower(k), exact(k)) << k;
        EXPECT_LE(f(k), exact(k)) << k;
        EXPECT_GE(f(k), lower(k)) << k;
        if (head[k]) {
          EXPECT_EQ(f(k), exact(k)) << k;
        }
      }
      if (cols >= 24) {
        EXPECT_LT(completed, cols * 3 / 4) << cols;  // the bounds keep a quarter or more out
        EXPECT_GE(completed, mu) << cols;
      }
    }
  }
  // No allocation per generation once the buffers have grown.
  BatchSetup b(stones, 24, 5);
  VecX f(24), lower(24), offset = VecX::Zero(24);
  auto generation = [&] {
    b.batch.bound_batch(b.X, lower);
    b.batch.complete_batch(offset, 12, f);
  };
  generation();
  const quadstep::testing::AllocationCounter allocations;
  for (int i = 0; i < 200; ++i) generation();
  EXPECT_EQ(allocations.count(), 0);
}

// Flat ground, plan only: the command feedback (coupled.horizon.max_speed_correction) holds the
// planned steady-state speed to the command, 10 cm/s ± 10 %, with the schedule and energy weight
// it was built with (the defaults before issue 27: swings from 0.5 s, cot weight 10, approach
// time 2 s). Without
// the feedback it varied with the random stream, 0.090-0.121 m/s over solver seeds 1-8 from this
// standing start (mean 0.109): a one-cycle receding horizon commits only the first phase of each
// plan, so the executed speed is not the planned average. With it, 0.095-0.107 m/s. Solver seeds
// 1-4: the speed does not depend on a lucky stream. (At today's defaults the plan undershoots a
// command by 0-20 %: 0.085-0.106 m/s at 0.1, 0.161-0.184 at 0.2; docs/coupled-planner.md#walking-speed.)
TEST(CoupledPlanner, PlansFlatGroundAtTheCommandedSpeed) {
  const auto t = terrain::TerrainSpec::load("flat");
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    CoupledParams p = params();
    p.speed = 0.1;
    p.preview.swing_duration = Vec2(0.5, 0.9);
    p.cost.cot = 10.0;
    p.approach_time = 2.0;
    p.solver.seed = seed;
    RecedingPlanner rp(p, t, standing(t), t.goal());
    rp.plan_all();
    ASSERT_TRUE(rp.reached_goal()) << "seed " << seed;
    ASSERT_GT(rp.touchdowns().size(), 8u) << "seed " << seed;
    const double v = rp.steady_speed();
    std::printf("flat seed %d at 0.1 m/s: planned steady speed %.4f m/s\n",
                static_cast<int>(seed), v);
    EXPECT_NEAR(v, 0.1, 0.01) << "seed " << seed;
  }
}

// Flat ground at the default command (coupled.horizon.speed 0.2, issue 27): the plan walks at
// least 15 cm/s at every seed (measured at seeds 1-4: 0.161-0.184 m/s), and every cycle the plan
// reports says what it was commanded and chose (plan.json "cycles").
TEST(CoupledPlanner, PlansFlatGroundFastAtTheDefaultCommand) {
  const auto t = terrain::TerrainSpec::load("flat");
  for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    CoupledParams p = params();
    p.solver.seed = seed;
    RecedingPlanner rp(p, t, standing(t), t.goal());
    rp.plan_all();
    ASSERT_TRUE(rp.reached_goal()) << "seed " << seed;
    const double v = rp.steady_speed();
    std::printf("flat seed %d at %.2f m/s: planned steady speed %.4f m/s\n",
                static_cast<int>(seed), p.speed, v);
    EXPECT_GE(v, 0.15) << "seed " << seed;
    EXPECT_LE(v, p.speed * (1.0 + p.max_speed_correction)) << "seed " << seed;
    // One choice per optimized cycle (on flat ground every cycle is feasible), each commanded at
    // most the speed (plus the feedback), its durations within the schedule's bounds (8).
    ASSERT_EQ(rp.cycle_choices().size(), rp.cycle_seconds().size()) << "seed " << seed;
    for (const CycleChoice& c : rp.cycle_choices()) {
      EXPECT_LE(c.command_speed, p.speed * (1.0 + p.max_speed_correction) + 1e-12);
      EXPECT_NEAR(c.cycle_duration,
                  std::accumulate(c.durations.begin(), c.durations.end(), 0.0), 1e-12);
      for (double d : c.durations)
        EXPECT_LE(d, std::max(p.preview.swing_duration[1], p.preview.stance_duration[1]) + 1e-9);
    }
  }
}

// Flat ground, plan only: kinematic reach of every planned stance foot.
TEST(CoupledPlanner, PlansFlatGroundWithinKinematicReach) {
  RecedingPlanner* rp = nullptr;
  const CourseReport r = plan_course("flat", &rp);
  ASSERT_TRUE(r.reached);
  const plan::MotionPlan& plan = rp->plan();
  std::printf("flat planned steady speed %.4f m/s\n", rp->steady_speed());
  // Kinematic reach: at every phase boundary, every foot reachable by leg IK from the base pose
  // the plan implies (base = CoM − the default CoM offset, attitude from the plan).
  robot::RobotModel& m = hyq();
  quadstep::testing::stand(m);
  const Vec3 com_in_base = m.base_rotation().transpose() * (m.com_position() - m.base_position());
  int checked = 0, unreachable = 0;
  for (const plan::Phase& ph : plan.phases()) {
    for (double t : {ph.t_start, ph.t_end()}) {
      plan::Reference ref;
      plan.sample(t, ref);
      const Mat3 R = ref.base_rot;
      const Vec3 base = ref.com_pos - R * com_in_base;
      for (Foot f : kFeet) {
        if (!ref.in_contact[idx(f)]) continue;
        Vec3 ql = m.default_posture().segment<3>(3 * idx(f));
        const bool ok = m.leg_ik(f, R.transpose() * (ref.foot_pos[idx(f)] - base), ql);
        ++checked;
        unreachable += ok ? 0 : 1;
      }
    }
  }
  EXPECT_EQ(unreachable, 0) << "of " << checked;
  EXPECT_EQ(r.holds, 0);
}

// Covariance carry-over (config/coupled.yaml solver.carry_covariance). The kept shape is the warm
// run's covariance, trace n, and it learned couplings; reset_slots clears exactly the committed
// slots' rows and columns (cyclic: from slot 5 to slot 1 resets slots 5 and 0).
TEST(CoupledPlanner, CarriedCovarianceResetsTheCommittedSlots) {
  ASSERT_TRUE(params().solver.carry_covariance);
  const auto t = terrain::TerrainSpec::load("flat");
  CoupledPlanner planner(params(), t);
  const PreviewStart s = standing(t);
  planner.optimize(s, Vec2(params().speed, 0.0), params().preview.nominal());
  const int n = preview::kNumVariables;
  const MatX shape = planner.warm_shape().selfadjointView<Eigen::Lower>();
  EXPECT_NEAR(shape.trace(), n, 1e-9);
  EXPECT_GT((shape - MatX::Identity(n, n)).cwiseAbs().maxCoeff(), 0.05);  // it learned something

  MatX r = shape;
  reset_slots(r, 5, 1);
  auto in_reset = [](int i) { return i >= Layout::duration(5) || i < Layout::duration(1); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (in_reset(i) || in_reset(j))
        EXPECT_EQ(r(i, j), i == j ? 1.0 : 0.0) << i << ", " << j;
      else
        EXPECT_EQ(r(i, j), shape(i, j)) << i << ", " << j;
    }
  MatX same = shape;
  reset_slots(same, 2, 2);  // nothing committed
  EXPECT_EQ(same, shape);
}

// On gap25 the carried shape cuts the cold retries (warm and forward) evaluations. Measured at
// seeds 1-9, with / without per seed: 0.90 0.19 0.30 0.31 0.22 0.39 0.31 0.65 0.51 (summed 465 k
// / 1247 k = 0.37; seeds 1-3 0.36; any three of the nine at most 0.66), not worse at 9 of 9; every
// run reaches the goal. Bar: summed below 0.75, not worse at 2 of the 3 (seed 1 is near 1).
TEST(CoupledPlanner, CarriedCovarianceNeedsFewerRetriesOnTheGap) {
  const auto t = terrain::TerrainSpec::load("gap25");
  const std::vector<std::uint64_t> seeds = test_seeds();
  std::vector<double> retries[2];
  for (const std::uint64_t seed : seeds) {
    for (const bool carry : {true, false}) {
      CoupledParams p = params();
      p.solver.carry_covariance = carry;
      const EffectRun run = plan_effect_run(t, p, seed);
      const CycleWork& w = run.work;
      EXPECT_TRUE(run.reached) << "carry " << carry << " seed " << seed;
      EXPECT_LT(run.max_td, 0.8) << "carry " << carry << " seed " << seed;
      retries[carry ? 0 : 1].push_back(static_cast<double>(w.cold + w.forward_cold));
      std::printf("gap25 seed %d carry_covariance %d: %ld retry evaluations of %ld\n",
                  static_cast<int>(seed), carry, w.cold + w.forward_cold,
                  w.warm + w.cold + w.forward + w.forward_cold);
    }
  }
  expect_effect("gap25 carry_covariance, retry evaluations", seeds, retries[0], retries[1], 0.75,
                2);
}

// distance_gain weights the distance to the nearest cheap cell in the terrain violation (ours):
// sqrt(Σ (tc − 0.8)² + (gain · d)² + the shin terms). A foothold in the gap violates more with a
// larger gain, and the gain changes nothing for a plan with no foothold above the threshold.
TEST(CoupledPlanner, DistanceGainWeightsTheWayOutOfTheGap) {
  const terrain::TerrainSpec gap = terrain::TerrainSpec::load("gap25");
  const PreviewStart s = standing(gap, Vec2(0.3, 0.0));
  const VecX in_gap = lf_in_the_gap(s);
  const VecX on_floor = params().preview.nominal();
  const PreviewStart s0 = standing(gap);
  std::array<CostBreakdown, 3> gap_b, floor_b;
  const std::array<double, 3> gains = {0.0, 1.0, 30.0};
  for (int i = 0; i < 3; ++i) {
    CostParams c = params().cost;
    c.distance_gain = gains[i];
    PreviewProblem prob(params().preview, c, gap);
    prob.set_start(s);
    prob.set_command(Vec2(0.1, 0.0));
    gap_b[i] = prob.breakdown(in_gap);
    prob.set_start(s0);
    floor_b[i] = prob.breakdown(on_floor);
  }
  EXPECT_GT(gap_b[0].max_touchdown_cost, 0.8);
  EXPECT_GT(gap_b[1].terrain_violation, gap_b[0].terrain_violation);
  EXPECT_GT(gap_b[2].terrain_violation, gap_b[1].terrain_violation);
  // v² grows by (gain² − 1)·d² from gain 1 to gain: d is the same for both.
  const double d2 = gap_b[1].terrain_violation * gap_b[1].terrain_violation -
                    gap_b[0].terrain_violation * gap_b[0].terrain_violation;
  EXPECT_GT(d2, 0.0);
  EXPECT_NEAR(gap_b[2].terrain_violation * gap_b[2].terrain_violation,
              gap_b[0].terrain_violation * gap_b[0].terrain_violation + 900.0 * d2, 1e-9);
  // The nominal cycle from the start stays on the platform: every gain prices it the same.
  EXPECT_LE(floor_b[0].max_touchdown_cost, 0.8);
  EXPECT_EQ(floor_b[0].total, floor_b[1].total);
  EXPECT_EQ(floor_b[0].total, floor_b[2].total);
}

// The forward run (CoupledPlanner::optimize) is skipped when the warm solution is feasible and
// already steps forward_skip_lead further than the forward seed: on the stepping stones that
// skips forward runs, saves their evaluations, and the course is still planned to the goal with
// every touch-down below the boundary. Without the rule (an unreachable lead) nothing is skipped.
// Forward evaluations with / without the rule at seeds 1-9: 0.63 0.60 0.57 0.70 0.64 0.43 0.53
// 0.59 0.37 (summed 1215 k / 2140 k = 0.57; seeds 1-3 0.60; any three at most 0.66), not worse at
// 9 of 9, every run to the goal below the boundary. Bar: summed below 0.75, not worse at each.
TEST(CoupledPlanner, ForwardRunIsSkippedWhenTheWarmSolutionLeads) {
  const auto t = terrain::TerrainSpec::load("stepping_stones");
  const std::vector<std::uint64_t> seeds = test_seeds();
  std::vector<double> forward[2];
  for (const std::uint64_t seed : seeds) {
    for (const bool skip : {true, false}) {
      CoupledParams p = params();
      if (!skip) p.solver.forward_skip_lead = 1e9;
      const EffectRun run = plan_effect_run(t, p, seed);
      const CycleWork& w = run.work;
      EXPECT_TRUE(run.reached) << "skip " << skip << " seed " << seed;
      EXPECT_LT(run.max_td, 0.8) << "skip " << skip << " seed " << seed;
      if (skip) {
        EXPECT_GT(w.forward_skipped, 0) << "seed " << seed;
      } else {
        EXPECT_EQ(w.forward_skipped, 0) << "seed " << seed;
      }
      forward[skip ? 0 : 1].push_back(static_cast<double>(w.forward + w.forward_cold));
      std::printf(
          "stones seed %d skip %d: %d forward runs, %d skipped, %d taken, %ld forward "
          "evaluations of %ld\n",
          static_cast<int>(seed), skip, w.forward_runs, w.forward_skipped, w.forward_taken,
          w.forward + w.forward_cold, w.warm + w.cold + w.forward + w.forward_cold);
    }
  }
  expect_effect("stones forward_skip_lead, forward evaluations", seeds, forward[0], forward[1],
                0.75, static_cast<int>(seeds.size()));
}

// retry_polish (an option, off by default): a cold retry stops at its first feasible sample and
// a warm run polishes from there. Plan-only gap25 still reaches the goal at every seed, and a
// retry averages fewer evaluations than the cold run's cap (λ_retry · max_generations_retry,
// 14400; measured at most 8323 at seeds 1-9). Against the default (no polish) the saving is not
// an effect three seeds resolve: evaluations per retry with / without at seeds 1-9 0.74 0.82 0.71
// 1.04 1.00 1.05 0.79 0.96 0.93 (summed 0.87; seeds 1-3 0.75; three of the nine up to 1.04). So it
// is held as "not worse": the summed ratio below 1.1.
TEST(CoupledPlanner, PolishedRetryStopsAtItsFirstFeasibleSample) {
  const auto t = terrain::TerrainSpec::load("gap25");
  const std::vector<std::uint64_t> seeds = test_seeds();
  std::vector<double> per_retry[2];
  const double cap =
      static_cast<double>(params().solver.lambda_retry) * params().solver.max_generations_retry;
  for (const std::uint64_t seed : seeds) {
    for (const bool polish : {true, false}) {
      CoupledParams p = params();
      p.solver.retry_polish = polish;
      const EffectRun run = plan_effect_run(t, p, seed);
      const CycleWork& w = run.work;
      EXPECT_TRUE(run.reached) << "polish " << polish << " seed " << seed;
      EXPECT_LT(run.max_td, 0.8) << "polish " << polish << " seed " << seed;
      const int runs = w.cold_runs + w.forward_cold_runs;
      const double each = runs > 0 ? static_cast<double>(w.cold + w.forward_cold) / runs : 0.0;
      per_retry[polish ? 0 : 1].push_back(each);
      if (polish) {
        EXPECT_LT(each, cap) << "seed " << seed;
      }
      std::printf("gap25 seed %d retry_polish %d: %d retries, %.0f evaluations each (cap %.0f)\n",
                  static_cast<int>(seed), polish, runs, each, cap);
    }
  }
  expect_effect("gap25 retry_polish, evaluations per retry", seeds, per_retry[0], per_retry[1], 1.1,
                0);
}

// retry_repair (on by default): before the cold search, a retry moves the infeasible solution's
// footholds that cost too much, or that fail the touch-down shin check, onto cheap cells clear of
// it, and runs a warm run from there. On the stepping stones (costly footholds) and the stairs (a
// hind shin before a riser) most retries end feasible that way (the cold search is skipped), and
// the course is planned to the goal with every touch-down below the boundary (without the repair
// the stones were not planned to the goal at seed 5 of 1-9). Retry evaluations with / without at
// seeds 1-9: on the stones 0.27 0.56 0.43 0.38 0.25 0.31 0.25 0.38 0.20 (summed 914 k / 2855 k =
// 0.32; seeds 1-3 0.39; any three at most 0.45), not worse at 9 of 9, 176 of 194 repairs feasible;
// on the stairs 1.07 0.51 0.76 0.33 0.38 0.44 0.57 0.70 0.40 (summed 554 k / 997 k = 0.56; seeds
// 1-3 0.74; any three at most 0.82), not worse at 8 of 9 (seed 1 costs more), 52 of 65 feasible.
// Bars: the stones below 0.6 and not worse at each seed; the stairs, a weaker effect, below 0.9
// and not worse at 2 of 3.
void expect_repair_skips_the_cold_search(const std::string& name, double max_ratio,
                                         int min_not_worse) {
  const auto t = terrain::TerrainSpec::load(name);
  const std::vector<std::uint64_t> seeds = test_seeds();
  std::vector<double> retry_evaluations[2];
  int repairs = 0, repaired_feasible = 0;
  for (const std::uint64_t seed : seeds) {
    for (const bool repair : {true, false}) {
      CoupledParams p = params();
      p.solver.retry_repair = repair;
      const EffectRun run = plan_effect_run(t, p, seed);
      if (repair) {
        EXPECT_TRUE(run.reached) << name << " seed " << seed;
      }
      EXPECT_LT(run.max_td, 0.8) << name << " repair " << repair << " seed " << seed;
      const CycleWork& w = run.work;
      std::printf(
          "%s seed %d retry_repair %d: reached %d, %d retries, %d repaired (%d feasible), "
          "%ld retry evaluations of %ld\n",
          name.c_str(), static_cast<int>(seed), repair, run.reached,
          w.cold_runs + w.forward_cold_runs, w.repair_runs, w.repair_feasible,
          w.cold + w.forward_cold, w.warm + w.cold + w.forward + w.forward_cold);
      if (repair) {
        repairs += w.repair_runs;
        repaired_feasible += w.repair_feasible;
      } else {
        EXPECT_EQ(w.repair_runs, 0) << name << " seed " << seed;
      }
      retry_evaluations[repair ? 0 : 1].push_back(static_cast<double>(w.cold + w.forward_cold));
    }
  }
  // Most repairs end feasible.
  std::printf("%s: %d of %d repairs feasible\n", name.c_str(), repaired_feasible, repairs);
  EXPECT_GT(2 * repaired_feasible, repairs) << name;
  expect_effect(name + " retry_repair, retry evaluations", seeds, retry_evaluations[0],
                retry_evaluations[1], max_ratio, min_not_worse);
}

TEST(CoupledPlanner, RepairedRetrySkipsTheColdSearchOnTheStones) {
  expect_repair_skips_the_cold_search("stepping_stones", 0.6,
                                      static_cast<int>(test_seeds().size()));
}
TEST(CoupledPlanner, RepairedRetrySkipsTheColdSearchOnTheStairs) {
  expect_repair_skips_the_cold_search("stairs", 0.9, 2);
}

// Plan-only on the exact terrain of the four obstacle courses, at every seed of test_seeds():
// the goal is reached and every touch-down is below the terrain boundary (80 % of the maximum
// cost). One test per course, so ctest runs them in parallel. Measured at seeds 1-9: each of the
// four courses 9 of 9 (gap25, the stones and the stairs in the effect tests' default runs above;
// the pallet's highest planned touch-down 0.10).
void expect_course_planned(const std::string& name) {
  const auto t = terrain::TerrainSpec::load(name);
  int reached = 0;
  double worst = 0;
  for (const std::uint64_t seed : test_seeds()) {
    const EffectRun run = plan_effect_run(t, params(), seed);
    std::printf("%s seed %d: reached %d, highest planned touch-down %.3f, %ld evaluations\n",
                name.c_str(), static_cast<int>(seed), run.reached, run.max_td,
                run.work.warm + run.work.cold + run.work.forward + run.work.forward_cold);
    EXPECT_TRUE(run.reached) << name << " seed " << seed;
    EXPECT_LT(run.max_td, 0.8) << name << " seed " << seed;
    reached += run.reached;
    worst = std::max(worst, run.max_td);
  }
  ::testing::Test::RecordProperty("reached", std::to_string(reached));
  ::testing::Test::RecordProperty("max_touchdown_cost", std::to_string(worst));
}

TEST(CoupledPlanner, PlansTheCourseGap25) { expect_course_planned("gap25"); }
TEST(CoupledPlanner, PlansTheCourseSteppingStones) { expect_course_planned("stepping_stones"); }
TEST(CoupledPlanner, PlansTheCoursePallet) { expect_course_planned("pallet"); }
TEST(CoupledPlanner, PlansTheCourseStairs) { expect_course_planned("stairs"); }

}  // namespace
}  // namespace quadstep::planners::coupled
