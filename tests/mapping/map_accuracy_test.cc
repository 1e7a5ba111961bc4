// mapping::compare_maps on terrain-family instances the sensed pipeline has never been tuned on
// (issue 22): with the default sensor (the Xtion model), scanned from the standing start and
// along a scripted approach to the goal (mapping::scan_approach: the base carried at 0.08 m/s,
// one scan per loop.scan_period, as the closed loop scans), the planner's view of the sensed map
// from the standing start never prices an edge or gap cell (exact cost >= 0.8) more than 0.2
// below its exact cost within the planner's reach, and most seen heights are within 1 cm.
// Several noise seeds each (testing::noise_seeds()).
#include "quadstep/mapping/map_accuracy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mapping/mapping_test_util.h"
#include "quadstep/core/config.h"
#include "quadstep/terrain/terrain_family.h"

namespace quadstep::mapping {
namespace {

using terrain::TerrainSpec;

// The planner's reach from the standing start: two cycles of footholds ahead (terrain_map_test's
// kPlanningRange). Farther out a single sweep still leaves cheap rims, priced when nearer.
constexpr double kPlanningRange = 1.2;
// Bars of the share of seen heights within 1 cm, measured at noise seeds 1-6
// (QUADSTEP_NOISE_SEEDS=1,...,6): standing, lowest on stones_s1 (0.954-0.960; gap_s1 0.999-1.0,
// stairs_s1 0.967); the whole course after the approach, lowest on stones_s1 (0.979-0.980).
// The bars sit a point below, so the noise of one seed does not decide them but a map a cell
// off (a 2 cm bias) would.
constexpr double kStandingWithinOneCentimetre = 0.94;
constexpr double kCourseWithinOneCentimetre = 0.97;

// compare_maps' counts on a hand-made map: a known cell priced 0 over an exact gap is an edge
// cell cheaper by more than 0.2; one beside the gap is "next to" one; ground priced like the
// exact one counts as close.
TEST(MapAccuracy, CountsCheaperCellsByWhatTheExactCellIs) {
  const TerrainSpec t = TerrainSpec::load("gap25");  // gap x 0.60..0.85
  TerrainMap sensed(testing::terrain_params(t));
  sensed.move_to(0.0, 0.0);
  // The sensed map: flat ground at 0 everywhere (a map that does not see the gap).
  const TerrainSpec flat = TerrainSpec::load("flat");
  sensed.fill_from_model(flat);
  const MapComparison c = compare_maps(sensed, t);
  EXPECT_GT(c.cost_cells, c.edge_cells);
  EXPECT_GT(c.cheaper.edge, 100);  // the gap and its edges, priced 0
  EXPECT_GE(c.edge_cells, c.cheaper.edge);
  EXPECT_EQ(c.cheaper.other, 0);  // flat ground priced 0 is never cheaper than exact flat
  // The real thing, exact against itself: nothing cheaper, every cost close.
  TerrainMap exact(testing::terrain_params(t));
  exact.move_to(0.0, 0.0);
  exact.fill_from_model(t);
  MapAccuracyParams near;
  near.center = Vec2(0.7, 0.0);
  near.range = 0.3;
  const MapComparison e = compare_maps(exact, t, nullptr, near);
  EXPECT_EQ(e.cheaper.total(), 0);
  EXPECT_GT(e.edge_cells, 100);
  EXPECT_LT(e.cost_cells, c.cost_cells);
  std::printf("flat map over gap25: %d of %d edge cells cheaper; exact map: cost close %.3f\n",
              c.cheaper.edge, c.edge_cells, e.cost_fraction);
}

struct Figures {
  MapComparison standing, course;
};

Figures scan_instance(const TerrainSpec& t, std::uint32_t seed, bool approach) {
  TerrainPipelineParams p = TerrainPipelineParams::from_config(Config::load_default(), &t);
  p.sensor.seed = seed;
  testing::Scene scene(t);
  TerrainPipeline pipe(p);
  const Pose base = testing::start_pose(t);
  pipe.scan_standing(scene.m(), scene.d(), base, 0.0, p.start_scan_time);
  MapAccuracyParams near;
  near.center = base.position.head<2>();
  near.range = kPlanningRange;
  Figures f;
  f.standing = compare_maps(pipe.map(), t, &pipe.planning_map(), near);
  if (!approach) return f;
  scan_approach(pipe, scene.m(), scene.d(), t, base, testing::kStandHeight, t.goal().x(), 0.08,
                p.scan_period, p.start_scan_time);
  const TerrainMap course = course_map(pipe.occupancy(), p.terrain, t.start().x - 1.0,
                                       t.goal().x() + 0.5, t.start().y - 1.25, t.start().y + 1.25);
  const PlanningMap view(course, p.unknown_margin);
  f.course = compare_maps(course, t, &view);
  // Where the edge cells priced cheaper are (the first few).
  int shown = 0;
  for (int iy = course.origin_iy(); iy < course.origin_iy() + course.ny() && shown < 6; ++iy)
    for (int ix = course.origin_ix(); ix < course.origin_ix() + course.nx() && shown < 6; ++ix) {
      const Vec2 c = course.cell_center(ix, iy);
      if (!course.known(c.x(), c.y())) continue;
      const double e = t.cost(c.x(), c.y()), v = view.cost(c.x(), c.y());
      if (e < 0.8 || v >= e - 0.2) continue;
      ++shown;
      std::printf(
          "  cheaper edge cell (%.2f, %.2f): sensed %.2f (height %.3f), exact %.2f (%.3f)\n", c.x(),
          c.y(), v, course.height(c.x(), c.y()), e, t.height(c.x(), c.y()));
    }
  return f;
}

// Instances 1 of the gap, stones and stairs families (a gap stepping down or up, stones at random
// heights and yaws, stairs of other risers), at each noise seed: from the standing start, within
// the planner's reach, no edge or gap cell is priced more than 0.2 below its exact cost; along
// the approach (first noise seed) the heights stay within 1 cm. (The whole course after the
// approach is not held to 0 cheaper edge cells: measured at seeds 1-6, stones_s1 has 1, a stone
// corner at (1.21, 0.33), and stairs_s1 11-39, the top landing's side edge at y -0.63, where the
// ground beyond the edge is never seen and no ray crosses it below the surface:
// docs/mapping.md#map-accuracy.)
TEST(MapAccuracy, FamilyInstancesNeverPriceAnEdgeOrGapCellCheaper) {
  for (const char* family : {"gap", "stones", "stairs"}) {
    const terrain::FamilyInstance in = terrain::TerrainFamily::load(family).instantiate(1);
    for (const std::uint32_t seed : testing::noise_seeds()) {
      // The approach (about 100 scans) at the first noise seed only: the test's time.
      const bool approach = seed == testing::noise_seeds().front();
      const Figures f = scan_instance(in.spec, seed, approach);
      for (const auto& [what, c] :
           {std::pair<const char*, const MapComparison&>{"standing", f.standing},
            {"course", f.course}}) {
        if (c.cost_cells == 0) continue;
        std::printf(
            "%s noise seed %u %s: %d cells, %.1f %% within 1 cm, %.1f %% costs within 0.1, "
            "cheaper by 0.2: %d edge/gap (of %d), %d next to one, %d other\n",
            in.name.c_str(), seed, what, c.height.seen, 100 * c.height.fraction,
            100 * c.cost_fraction, c.cheaper.edge, c.edge_cells, c.cheaper.near_edge,
            c.cheaper.other);
      }
      EXPECT_GT(f.standing.edge_cells, 100) << in.name;  // there are edges to get wrong
      EXPECT_EQ(f.standing.cheaper.edge, 0) << in.name << " noise seed " << seed;
      EXPECT_GT(f.standing.height.fraction, kStandingWithinOneCentimetre)
          << in.name << " noise seed " << seed;
      if (approach)
        EXPECT_GT(f.course.height.fraction, kCourseWithinOneCentimetre)
            << in.name << " noise seed " << seed;
    }
  }
}

}  // namespace
}  // namespace quadstep::mapping
