// The decoupled planner's body lattice (paper Sec. II-A, refs [1, 2]) on hand-made terrains: the
// successors are the primitives rotated by the yaw and rounded to the lattice, the edge cost is
// the primitive's plus the terrain under the four foothold windows (a forbidden band raises it
// where the windows cross it, unknown cells cost more than known cheap ones and less than
// forbidden ones), the heuristic never exceeds the optimal cost, and ARA* reaches the goal on flat
// ground with a straight path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "quadstep/optim/ara_star.h"
#include "quadstep/planners/decoupled/body_lattice.h"

namespace quadstep::planners::decoupled {
namespace {

// Flat ground at z = 0 with a cost and a known-ness given per point.
class HandTerrain final : public terrain::TerrainModel {
 public:
  std::function<double(double, double)> cost_fn = [](double, double) { return 0.0; };
  std::function<bool(double, double)> known_fn = [](double, double) { return true; };
  std::function<double(double, double)> height_fn = [](double, double) { return 0.0; };
  double height(double x, double y) const override {
    return known_fn(x, y) ? height_fn(x, y) : std::numeric_limits<double>::quiet_NaN();
  }
  Vec3 normal(double, double) const override { return Vec3::UnitZ(); }
  double cost(double x, double y) const override { return known_fn(x, y) ? cost_fn(x, y) : 1.0; }
  bool known(double x, double y) const override { return known_fn(x, y); }
};

LatticeParams lattice_params() { return DecoupledParams::defaults().lattice; }

// A gridded terrain: cost 0 inside the square [0, 0.06)² of cells, 1 outside, cell centres at
// offset + k · 0.02 (a sensed map's are half a cell off the origin); every query recorded.
class GridTerrain final : public terrain::TerrainModel {
 public:
  explicit GridTerrain(double offset) : offset_(offset) {}
  double height(double, double) const override { return 0.0; }
  Vec3 normal(double, double) const override { return Vec3::UnitZ(); }
  double cost(double x, double y) const override {
    queries.emplace_back(x, y);
    return x >= 0.0 && x < 0.06 && y >= 0.0 && y < 0.06 ? 0.0 : 1.0;
  }
  bool known(double, double) const override { return true; }
  Grid grid() const override { return {0.02, offset_}; }
  mutable std::vector<Vec2> queries;

 private:
  double offset_;
};

TEST(DecoupledLattice, TheRasterReadsTheTerrainAtItsOwnCellCentres) {
  // Read at the centres, a cell's cost is its own; read at a corner, a map blends four cells (a
  // stone's rim corner read 0.75 with three forbidden cells around it: measured on the sensed
  // stepping stones, where the candidates sat on the map's corners).
  for (double offset : {0.0, 0.01}) {
    GridTerrain t(offset);
    TerrainRaster r(t, 0.02);
    r.reset(-0.2, -0.2, 0.2, 0.2);
    EXPECT_DOUBLE_EQ(r.offset(), offset);
    for (double x = -0.1; x <= 0.1; x += 0.007)
      for (double y = -0.1; y <= 0.1; y += 0.007) r.at(x, y);
    ASSERT_FALSE(t.queries.empty());
    for (const Vec2& q : t.queries) {
      const double kx = (q.x() - offset) / 0.02, ky = (q.y() - offset) / 0.02;
      EXPECT_NEAR(kx, std::round(kx), 1e-9) << "offset " << offset << " x " << q.x();
      EXPECT_NEAR(ky, std::round(ky), 1e-9) << "offset " << offset << " y " << q.y();
    }
    // snap() is the nearest centre.
    EXPECT_NEAR(r.snap(0.026), offset == 0.0 ? 0.02 : 0.03, 1e-12);
    EXPECT_NEAR(r.snap(-0.004), offset == 0.0 ? 0.0 : -0.01, 1e-12);
  }
  // A grid of another spacing than the raster's: multiples of the raster's resolution.
  GridTerrain t(0.01);
  TerrainRaster r(t, 0.04);
  EXPECT_DOUBLE_EQ(r.offset(), 0.0);
}

TEST(DecoupledLattice, SuccessorsAreThePrimitivesRotatedByTheYawOnTheLattice) {
  HandTerrain t;
  const LatticeParams p = lattice_params();
  for (double yaw : {0.0, std::numbers::pi / 2, 0.3}) {
    BodyLattice lat(p, t);
    const int s = lat.reset({0.0, 0.0, yaw}, {3.0, 0.0, 0.0});
    const Pose from = lat.pose(s);
    std::vector<optim::SearchEdge> out;
    lat.successors(s, out);
    ASSERT_EQ(out.size(), p.primitives.size()) << "every primitive leaves the start's cell";
    const double c = std::cos(from.yaw), sn = std::sin(from.yaw);
    for (size_t i = 0; i < out.size(); ++i) {
      const Primitive& a = p.primitives[i];
      const Pose q = lat.pose(out[i].to);
      // One of the four cells around the exact primitive, never farther than it moves (so the
      // heuristic's cost per metre bounds the edge), and within half a yaw step of its turn.
      EXPECT_NEAR(q.x, from.x + c * a.dx - sn * a.dy, p.resolution_xy + 1e-9);
      EXPECT_NEAR(q.y, from.y + sn * a.dx + c * a.dy, p.resolution_xy + 1e-9);
      EXPECT_LE(std::hypot(q.x - from.x, q.y - from.y), std::hypot(a.dx, a.dy) + 1e-9);
      EXPECT_GE(out[i].cost, lat.cost_per_metre() * std::hypot(q.x - from.x, q.y - from.y) - 1e-12);
      EXPECT_NEAR(std::remainder(q.yaw - from.yaw - a.dyaw, 2 * std::numbers::pi), 0.0,
                  0.5 * p.resolution_yaw + 1e-9);
      // Flat, cheap, known ground: the edge costs the primitive's cost alone.
      EXPECT_NEAR(out[i].cost, a.cost, 1e-12);
    }
  }
}

TEST(DecoupledLattice, ForbiddenBandRaisesTheCostOfActionsWhoseWindowsCrossIt) {
  // A 0.5 m band across the course at x 1.0-1.5 costs 1 (a window is 0.45 m long: inside the
  // band it has no cheap cell; beside it all its cells are cheap).
  HandTerrain t;
  t.cost_fn = [](double x, double) { return x > 1.0 && x < 1.5 ? 1.0 : 0.0; };
  const LatticeParams p = lattice_params();
  BodyLattice lat(p, t);
  lat.reset({0.0, 0.0, 0.0}, {3.0, 0.0, 0.0});
  const Primitive fwd{0.2, 0.0, 0.0, 0.5};
  // Front windows centred at 1.24 (in the band), hind ones at 0.52 (before it).
  const double front_in = lat.edge_cost(fwd, {0.88, 0.0, 0.0});
  // All windows before the band.
  const double before = lat.edge_cost(fwd, {0.2, 0.0, 0.0});
  // Front windows beyond the band (x 1.97), hind ones at 1.25 (in it).
  const double hind_in = lat.edge_cost(fwd, {1.61, 0.0, 0.0});
  EXPECT_NEAR(before, 0.5, 1e-12);
  const StanceCost sc = lat.stance_cost({0.88, 0.0, 0.0});
  EXPECT_NEAR(sc.leg[idx(Foot::LF)], 1.0, 1e-12);
  EXPECT_NEAR(sc.leg[idx(Foot::LH)], 0.0, 1e-12);
  EXPECT_NEAR(sc.terrain, 0.5, 1e-12);
  EXPECT_GT(front_in, before + 0.45);
  EXPECT_GT(hind_in, before + 0.45);
  // A window half across the band's edge still finds its k cheap cells: no extra cost.
  EXPECT_NEAR(lat.edge_cost(fwd, {0.64, 0.0, 0.0}), 0.5, 1e-12);
}

TEST(DecoupledLattice, UnknownCellsCostMoreThanKnownCheapOnesAndLessThanForbiddenOnes) {
  HandTerrain unknown, forbidden, cheap;
  unknown.known_fn = [](double x, double) { return x < 1.0; };
  forbidden.cost_fn = [](double x, double) { return x >= 1.0 ? 1.0 : 0.0; };
  const LatticeParams p = lattice_params();
  BodyLattice lu(p, unknown), lf(p, forbidden), lc(p, cheap);
  for (BodyLattice* l : {&lu, &lf, &lc}) l->reset({0.0, 0.0, 0.0}, {3.0, 0.0, 0.0});
  const Pose beyond{2.0, 0.0, 0.0};
  const double cu = lu.stance_cost(beyond).terrain, cf = lf.stance_cost(beyond).terrain,
               cc = lc.stance_cost(beyond).terrain;
  EXPECT_NEAR(cc, 0.0, 1e-12);
  EXPECT_NEAR(cu, p.unknown_cost, 1e-12);
  EXPECT_NEAR(cf, 1.0, 1e-12);
  EXPECT_GT(cu, cc);
  EXPECT_LT(cu, cf);
}

TEST(DecoupledLattice, LegCollisionRisesOnAStepAndOrientationOnASlope) {
  // A 15 cm step at x = 1: legs straddling it see (max − mean) height above the clearance.
  HandTerrain t;
  t.height_fn = [](double x, double) { return x > 1.0 ? 0.15 : 0.0; };
  BodyLattice lat(lattice_params(), t);
  lat.reset({0.0, 0.0, 0.0}, {3.0, 0.0, 0.0});
  const StanceCost flat = lat.stance_cost({0.0, 0.0, 0.0});
  const StanceCost step = lat.stance_cost({0.64, 0.0, 0.0});  // front feet at 1.0
  EXPECT_NEAR(flat.leg_collision, 0.0, 1e-12);
  EXPECT_NEAR(flat.orientation, 0.0, 1e-12);
  EXPECT_GT(step.leg_collision, 0.05);
  EXPECT_GT(step.total, flat.total + 0.1);
  // A 0.3 slope (17°) along the course: the plane under the feet pitches.
  HandTerrain ramp;
  ramp.height_fn = [](double x, double) { return 0.3 * x; };
  BodyLattice lr(lattice_params(), ramp);
  lr.reset({0.0, 0.0, 0.0}, {3.0, 0.0, 0.0});
  const StanceCost sl = lr.stance_cost({1.0, 0.0, 0.0});
  const LatticeParams p = lattice_params();
  EXPECT_NEAR(sl.orientation,
              (std::atan(0.3) - p.orientation_flat) / (p.orientation_max - p.orientation_flat),
              0.02);
}

TEST(DecoupledLattice, HeuristicIsAdmissibleAndAraStarFindsAStraightPathOnFlatGround) {
  HandTerrain t;
  DecoupledParams dp = DecoupledParams::defaults();
  dp.search.max_seconds = 5.0;
  BodyLattice lat(dp.lattice, t);
  const Pose goal{2.0, 0.0, 0.0};
  const int s = lat.reset({0.0, 0.0, 0.0}, goal);
  optim::AraStar ara(dp.search);
  const auto& r = ara.search(lat, s);
  ASSERT_TRUE(r.found);
  std::printf(
      "flat 2 m: %ld expansions, %d states, %zu iterations, cost %.3f, h(start) %.3f "
      "(%.3f per m, %.3f per rad)\n",
      r.expansions, lat.num_states(), r.iterations.size(), r.cost, lat.heuristic(s),
      lat.cost_per_metre(), lat.cost_per_radian());
  EXPECT_FALSE(r.budget_exhausted);
  EXPECT_NEAR(r.iterations.back().epsilon, 1.0, 1e-12);
  EXPECT_NEAR(r.bound, 1.0, 1e-9) << "the last iteration is proven optimal";
  // Optimal on flat ground: 0.2 m steps at 0.5 each up to the goal region (1.9 m: 10 steps).
  EXPECT_NEAR(r.cost, 5.0, 1e-9);
  EXPECT_LE(lat.heuristic(s), r.cost + 1e-12);
  for (int id : r.path) {
    const Pose q = lat.pose(id);
    EXPECT_LE(std::abs(q.y), 0.041) << "straight: within a cell of the course line";
    EXPECT_LE(std::abs(q.yaw), 0.13) << "straight: within an arc's turn of the heading";
  }
  EXPECT_TRUE(lat.is_goal(r.path.back()));
  const Pose end = lat.pose(r.path.back());
  EXPECT_LT(std::hypot(end.x - goal.x, end.y - goal.y), dp.lattice.goal_xy_tolerance);
  // Every iteration's cost within its ε of the optimum (the heuristic is admissible).
  for (const auto& it : r.iterations)
    if (it.complete && std::isfinite(it.cost)) {
      EXPECT_LE(it.cost, it.epsilon * r.cost + 1e-9);
    }
}

}  // namespace
}  // namespace quadstep::planners::decoupled
