#include "quadstep/terrain/terrain_spec.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>  // types only: the library is opened with dlopen (see MujocoApi)
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "quadstep/core/error.h"
#include "quadstep/terrain/features.h"

namespace quadstep::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The message of the InputError thrown by parse(); fails the test if none is thrown.
std::string parse_error(const std::string& yaml) {
  try {
    TerrainSpec::parse(yaml, "bad.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << yaml;
  return "";
}

// A minimal valid terrain to mutate in the error tests (the floor on line 6).
const std::string kMinimal =
    "name: t\n"
    "description: test\n"
    "source: test\n"
    "start: {x: 0, y: 0}\n"
    "goal: {x: 1, y: 0}\n"
    "boxes:\n"
    "  - {name: floor, center: [0, 0, -0.05], size: [4, 2, 0.1]}\n";

// ---- built-in terrains ----------------------------------------------------------------------

TEST(TerrainSpec, EveryBuiltinLoadsWithStartAndGoalOnGround) {
  const auto names = TerrainSpec::builtin_names();
  for (const char* expected :
       {"flat", "stepping_stones", "pallet", "stairs", "gap15", "gap25", "gap35", "gap25_up6",
        "gap25_down12", "course", "ramp10", "ramp15", "ramp20"})
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const TerrainSpec t = TerrainSpec::load(name);
    EXPECT_EQ(t.name(), name);
    EXPECT_FALSE(t.description().empty());
    EXPECT_FALSE(t.source().empty());
    EXPECT_DOUBLE_EQ(t.friction(), 0.7);
    // The feet start on allowed ground. (On the 0.8 m wide platforms of the gap, stone and
    // course terrains they are 7 cm from a side drop-off, so their cost is high, up to 1: the
    // authors' geometry. The base position itself is cost-free.)
    for (const Vec2& f : t.start_footprint()) {
      EXPECT_TRUE(t.known(f.x(), f.y()));
      EXPECT_GE(t.height(f.x(), f.y()), t.min_allowed_height().value_or(-1e9));
    }
    EXPECT_LT(t.cost(t.start().x, t.start().y), 1e-6);
    EXPECT_TRUE(t.known(t.goal().x(), t.goal().y()));
    EXPECT_GT(t.goal().x(), t.start().x + 1.0);  // the goal lies past the obstacle, along +x
    // The goal is a safe place to stand: cost 0 under the base and the default-stance feet.
    EXPECT_LT(t.cost(t.goal().x(), t.goal().y()), 1e-6);
    // Ground extends at least a body length past the goal and behind the start.
    EXPECT_TRUE(t.known(t.goal().x() + 0.7, t.goal().y()));
    EXPECT_TRUE(t.known(t.start().x - 0.6, t.start().y));
    EXPECT_LE(t.bounds().min_x, t.start().x - 0.6 + 1e-9);
  }
  // Loading by path works too.
  EXPECT_EQ(TerrainSpec::load("terrains/gap25.yaml").name(), "gap25");
}

TEST(TerrainSpec, UnknownBuiltinListsTheBuiltins) {
  try {
    TerrainSpec::load("gap99");
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("gap99"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stepping_stones"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ramp20"), std::string::npos) << msg;
  }
  EXPECT_THROW(TerrainSpec::load("/nonexistent/x.yaml"), InputError);
}

TEST(TerrainSpec, FlatHeightNormalCostAndOutside) {
  const TerrainSpec t = TerrainSpec::load("flat");
  EXPECT_DOUBLE_EQ(t.height(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.height(3.5, 1.4), 0.0);
  EXPECT_TRUE(t.normal(1.0, 0.2).isApprox(Vec3::UnitZ()));
  EXPECT_DOUBLE_EQ(t.cost(0.3, 0.1), 0.0);
  // Nothing covers the point: NaN, unknown, cost 1.
  EXPECT_TRUE(std::isnan(t.height(10.0, 0.0)));
  EXPECT_TRUE(std::isnan(t.height(0.0, -1.6)));
  EXPECT_FALSE(t.known(10.0, 0.0));
  EXPECT_DOUBLE_EQ(t.cost(10.0, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(t.bounds().min_x, -2.4);
  EXPECT_DOUBLE_EQ(t.bounds().max_x, 3.58);
  EXPECT_DOUBLE_EQ(t.bounds().max_y, 1.5);
}

TEST(TerrainSpec, SteppingStonesTopsAndYaw) {
  const TerrainSpec t = TerrainSpec::load("stepping_stones");
  EXPECT_DOUBLE_EQ(t.height(0.0, 0.0), 0.0);    // start platform
  EXPECT_DOUBLE_EQ(t.height(2.13, 0.55), 0.0);  // goal platform, only there thanks to its 90° yaw
  EXPECT_DOUBLE_EQ(t.height(0.97, 0.28), -0.08);  // stone 1 centre
  EXPECT_DOUBLE_EQ(t.height(1.58, 0.10), -0.08);  // stone 6
  EXPECT_DOUBLE_EQ(t.height(1.2, 0.0), -0.24);    // the floor between the stones
  // Stone 1 (yaw 25.2°): a point 0.10, 0.10 from its centre in its own frame is inside, though
  // 0.133 m from the centre along world y (outside the unrotated square) ...
  const double yaw = 0.44, c = std::cos(yaw), s = std::sin(yaw);
  const Vec2 in(0.97 + c * 0.10 - s * 0.10, 0.28 + s * 0.10 + c * 0.10);
  ASSERT_GT(std::abs(in.y() - 0.28), 0.11);
  EXPECT_DOUBLE_EQ(t.height(in.x(), in.y()), -0.08);
  // ... and a corner of the unrotated square is outside.
  EXPECT_DOUBLE_EQ(t.height(0.97 + 0.105, 0.28 - 0.105), -0.24);
  // Floor below min_allowed_height: forbidden; stones: allowed but close to drop-offs.
  EXPECT_DOUBLE_EQ(t.cost(1.2, 0.0), 1.0);
  // A stone's centre is a good foothold; its rim (within 4 cm of the drop) is forbidden.
  EXPECT_LT(t.cost(0.97, 0.28), 0.2);
  EXPECT_DOUBLE_EQ(t.cost(1.58 + 0.11 - 0.04, 0.10), 1.0);
  EXPECT_DOUBLE_EQ(t.cost(0.0, 0.0), 0.0);
}

TEST(TerrainSpec, Gap25HeightsAndCost) {
  const TerrainSpec t = TerrainSpec::load("gap25");
  EXPECT_DOUBLE_EQ(t.height(0.3, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(t.height(0.725, 0.0), -0.12);  // gap bottom
  EXPECT_DOUBLE_EQ(t.height(1.2, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(t.height(0.0, 0.6), -0.12);  // floor beside the start platform
  EXPECT_DOUBLE_EQ(t.cost(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.cost(1.45, 0.0), 0.0);
  // Cost 1 over the gap and within 4 cm of each edge (the gap runs x 0.60..0.85).
  for (double x = 0.60 - 0.04; x <= 0.85 + 0.04 + 1e-9; x += 0.005) {
    EXPECT_DOUBLE_EQ(t.cost(x, 0.0), 1.0) << x;
    EXPECT_DOUBLE_EQ(t.cost(x, 0.2), 1.0) << x;
  }
  // Far enough from the edge the cost falls back to 0 (window ±0.06, drop rule 6 cm).
  EXPECT_DOUBLE_EQ(t.cost(0.45, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.cost(0.535, 0.0), 0.0);
  EXPECT_GT(t.cost(0.545, 0.0), 0.0);
}

TEST(TerrainSpec, GapVariants) {
  const TerrainSpec up = TerrainSpec::load("gap25_up6");
  EXPECT_NEAR(up.height(1.45, 0.0) - up.height(0.0, 0.0), 0.06, 1e-12);
  const TerrainSpec down = TerrainSpec::load("gap25_down12");
  EXPECT_NEAR(down.height(1.45, 0.0) - down.height(0.0, 0.0), -0.12, 1e-12);
  EXPECT_DOUBLE_EQ(down.cost(0.725, 0.0), 1.0);  // the gap bottom stays forbidden
  const TerrainSpec g15 = TerrainSpec::load("gap15");
  EXPECT_DOUBLE_EQ(g15.height(0.675, 0.0), -0.12);
  EXPECT_DOUBLE_EQ(g15.height(0.76, 0.0), 0.02);
  const TerrainSpec g35 = TerrainSpec::load("gap35");
  EXPECT_DOUBLE_EQ(g35.height(0.775, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(g35.height(0.96, 0.0), 0.14);
  EXPECT_DOUBLE_EQ(g35.cost(0.775, 0.0), 1.0);  // below its min_allowed_height 0.02
}

TEST(TerrainSpec, RampSurfaceAndNormal) {
  for (const double deg : {10.0, 15.0, 20.0}) {
    const TerrainSpec t = TerrainSpec::load("ramp" + std::to_string(static_cast<int>(deg)));
    const double a = deg * kDeg;
    EXPECT_DOUBLE_EQ(t.height(0.0, 0.0), 0.0);
    EXPECT_NEAR(t.height(1.6, 0.3), 1.0 * std::tan(a), 1e-12);
    const Vec3 n = t.normal(1.6, 0.3);
    EXPECT_NEAR(std::acos(n.z()), a, 1e-12);
    EXPECT_NEAR(n.x(), -std::sin(a), 1e-12);  // rising along +x tilts the normal back
    EXPECT_NEAR(n.y(), 0.0, 1e-12);
    EXPECT_NEAR(t.height(3.6, 0.0), 2.0 * std::tan(a), 1e-5);  // top landing
    EXPECT_DOUBLE_EQ(t.height(1.6, 1.0), 0.0);                 // floor beside the ramp
    EXPECT_TRUE(t.normal(1.6, 1.0).isApprox(Vec3::UnitZ()));
  }
  const TerrainSpec course = TerrainSpec::load("course");
  EXPECT_NEAR(course.height(0.6 + 0.5, 0.0), 0.5 * std::tan(10 * kDeg), 1e-12);
  EXPECT_DOUBLE_EQ(course.height(2.3, 0.0), 0.20);
  EXPECT_DOUBLE_EQ(course.height(2.625, 0.0), -0.24);  // the 15 cm gap
  EXPECT_DOUBLE_EQ(course.height(3.0, 0.0), 0.20);
  EXPECT_DOUBLE_EQ(course.height(3.5, 0.0), 0.35);  // after the 15 cm step
  EXPECT_DOUBLE_EQ(course.cost(2.625, 0.0), 1.0);
}

TEST(TerrainSpec, YawedRampRisesAlongItsOwnAxis) {
  const TerrainSpec t = TerrainSpec::parse(kMinimal +
                                               "ramps:\n"
                                               "  - {name: r, from: [0.5, -0.5, 0], length: 1.0,"
                                               " width: 0.6, angle_deg: 20, yaw_deg: 90,"
                                               " thickness: 0.1}\n",
                                           "yawed.yaml");
  const double a = 20 * kDeg;
  EXPECT_NEAR(t.height(0.5, 0.0), 0.5 * std::tan(a), 1e-12);
  EXPECT_NEAR(t.height(0.7, 0.4), 0.9 * std::tan(a), 1e-12);
  EXPECT_DOUBLE_EQ(t.height(0.9, 0.0), 0.0);  // beside the ramp (|v| > 0.3): the floor
  const Vec3 n = t.normal(0.5, 0.0);
  EXPECT_NEAR(n.x(), 0.0, 1e-12);
  EXPECT_NEAR(n.y(), -std::sin(a), 1e-12);
}

TEST(TerrainSpec, StairTreadsAndEdges) {
  const TerrainSpec t = TerrainSpec::load("stairs");
  const double treads[][2] = {{0.5, 0.0},  {1.04, 0.14}, {1.52, 0.28}, {2.0, 0.42},
                              {2.5, 0.42}, {2.96, 0.28}, {3.44, 0.14}, {4.2, 0.0}};
  for (const auto& [x, z] : treads) EXPECT_DOUBLE_EQ(t.height(x, 0.0), z) << x;
  // Risers cost more than tread centres (height deviation, Sec. III-A 1).
  for (const double edge : {0.80, 1.28, 1.76, 2.72, 3.20, 3.68}) {
    EXPECT_GT(t.cost(edge, 0.0), 0.9) << edge;
    EXPECT_GT(t.cost(edge, 0.0), t.cost(edge - 0.24, 0.0) + 0.5) << edge;
  }
  EXPECT_DOUBLE_EQ(t.cost(1.04, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.cost(2.24, 0.0), 0.0);
}

TEST(TerrainSpec, HighestElementWins) {
  const TerrainSpec t = TerrainSpec::parse(kMinimal +
                                               "  - {name: high, center: [0.5, 0, 0.15],"
                                               " size: [0.4, 0.4, 0.3]}\n"
                                               "  - {name: low, center: [0.5, 0, 0.05],"
                                               " size: [0.2, 0.2, 0.1]}\n",
                                           "stack.yaml");
  EXPECT_DOUBLE_EQ(t.height(0.5, 0.0), 0.30);  // "low" is inside "high" and does not show
  EXPECT_DOUBLE_EQ(t.height(0.69, 0.0), 0.30);
  EXPECT_DOUBLE_EQ(t.height(0.71, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(t.height(-1.0, 0.5), 0.0);
  EXPECT_TRUE(std::isnan(t.height(2.1, 0.0)));
}

TEST(TerrainSpec, HeightFieldBilinearAndNormal) {
  // 3 rows (y) × 4 cols (x) over 0.6 × 0.4 m centred at (1, 0): z = 0.1 + 0.01 c + 0.03 r.
  const TerrainSpec t = TerrainSpec::parse(kMinimal +
                                               "heightfields:\n"
                                               "  - name: hf\n"
                                               "    center: [1.0, 0.0]\n"
                                               "    size: [0.6, 0.4]\n"
                                               "    base_z: 0.1\n"
                                               "    rows: 3\n"
                                               "    cols: 4\n"
                                               "    heights: [0.00, 0.01, 0.02, 0.03,\n"
                                               "              0.03, 0.04, 0.05, 0.06,\n"
                                               "              0.06, 0.07, 0.08, 0.09]\n",
                                           "hf.yaml");
  EXPECT_NEAR(t.height(0.7, -0.2), 0.10, 1e-12);                   // row 0, col 0
  EXPECT_NEAR(t.height(1.3, -0.2), 0.13, 1e-12);                   // row 0, col 3
  EXPECT_NEAR(t.height(0.7, 0.2), 0.16, 1e-12);                    // row 2, col 0
  EXPECT_NEAR(t.height(0.8, -0.1), 0.12, 1e-12);                   // (c, r) = (0.5, 0.5): bilinear
  EXPECT_NEAR(t.height(0.75, 0.1), 0.10 + 0.0025 + 0.045, 1e-12);  // (0.25, 1.5)
  // Slopes: dz/dx = 0.01 / 0.2, dz/dy = 0.03 / 0.2.
  const Vec3 n = t.normal(0.9, 0.05);
  EXPECT_TRUE(n.isApprox(Vec3(-0.05, -0.15, 1.0).normalized(), 1e-12));
  const auto data = t.mjcf_hfield_data();
  ASSERT_EQ(data.size(), 1u);
  EXPECT_EQ(data[0].name, "terrain_hf");
  EXPECT_FLOAT_EQ(data[0].data.front(), 0.0f);
  EXPECT_FLOAT_EQ(data[0].data.back(), 1.0f);
}

// ---- bad input: file, line and field in the message -----------------------------------------

TEST(TerrainSpecErrors, MalformedYaml) {
  const std::string msg = parse_error("name: t\nboxes: [\n  {name: a\n");
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed YAML"), std::string::npos) << msg;
  EXPECT_NE(parse_error("- just\n- a list\n").find("mapping"), std::string::npos);
}

TEST(TerrainSpecErrors, UnknownFieldAtAnyLevel) {
  std::string msg = parse_error(kMinimal + "colour: red\n");
  EXPECT_NE(msg.find("bad.yaml:8: colour: unknown field"), std::string::npos) << msg;
  msg = parse_error(kMinimal + "  - {name: b, center: [0, 0, 0], size: [1, 1, 1], yaw: 3}\n");
  EXPECT_NE(msg.find("bad.yaml:8: boxes[1].yaw: unknown field"), std::string::npos) << msg;
  EXPECT_NE(msg.find("yaw_deg"), std::string::npos) << msg;  // lists what is allowed
  msg = parse_error("name: t\ndescription: d\nsource: s\nstart: {x: 0, y: 0, z: 1}\n");
  EXPECT_NE(msg.find("bad.yaml:4: start.z: unknown field"), std::string::npos) << msg;
}

TEST(TerrainSpecErrors, MissingField) {
  std::string msg = parse_error("name: t\ndescription: d\nstart: {x: 0, y: 0}\n");
  EXPECT_NE(msg.find("bad.yaml:1: source: missing required field"), std::string::npos) << msg;
  msg = parse_error(kMinimal + "  - {name: b, center: [0, 0, 0]}\n");
  EXPECT_NE(msg.find("bad.yaml:8: boxes[1].size: missing"), std::string::npos) << msg;
}

TEST(TerrainSpecErrors, NegativeOrZeroSize) {
  std::string msg = parse_error(kMinimal +
                                "  - name: b\n    center: [0, 0, 0]\n"
                                "    size: [1, -0.2, 1]\n");
  EXPECT_NE(msg.find("bad.yaml:10: boxes[1].size: every extent must be positive"),
            std::string::npos)
      << msg;
  msg = parse_error(kMinimal +
                    "ramps:\n  - {name: r, from: [0, 0, 0], length: 0, width: 1,"
                    " angle_deg: 10, thickness: 0.1}\n");
  EXPECT_NE(msg.find("bad.yaml:9: ramps[0].length: must be positive"), std::string::npos) << msg;
}

TEST(TerrainSpecErrors, WrongTypeAndListLength) {
  std::string msg = parse_error(kMinimal + "friction: slippery\n");
  EXPECT_NE(msg.find("bad.yaml:8: friction: must be a number"), std::string::npos) << msg;
  msg = parse_error(kMinimal + "  - {name: b, center: [0, 0], size: [1, 1, 1]}\n");
  EXPECT_NE(msg.find("bad.yaml:8: boxes[1].center: must be a list of 3 numbers"), std::string::npos)
      << msg;
  msg = parse_error(kMinimal + "  - {name: b, center: [0, x, 0], size: [1, 1, 1]}\n");
  EXPECT_NE(msg.find("boxes[1].center[1]: must be a number"), std::string::npos) << msg;
  msg = parse_error(kMinimal + "  - {name: floor, center: [0, 0, 0], size: [1, 1, 1]}\n");
  EXPECT_NE(msg.find("boxes[1].name: 'floor' is used twice"), std::string::npos) << msg;
  msg = parse_error(kMinimal + "description: twice\n");
  EXPECT_NE(msg.find("description: appears twice"), std::string::npos) << msg;
}

TEST(TerrainSpecErrors, BadHeightFieldDimensions) {
  const std::string hf =
      "heightfields:\n  - {name: hf, center: [0, 0], size: [1, 1], base_z: 0, rows: 2,"
      " cols: 3, heights: ";
  std::string msg = parse_error(kMinimal + hf + "[0, 0, 0, 0, 0]}\n");
  EXPECT_NE(msg.find("bad.yaml:9: heightfields[0].heights: must be a list of rows * cols = 6"),
            std::string::npos)
      << msg;
  msg = parse_error(kMinimal +
                    "heightfields:\n  - {name: hf, center: [0, 0], size: [1, 1], base_z: 0,"
                    " rows: 1, cols: 3, heights: [0, 0, 0]}\n");
  EXPECT_NE(msg.find("heightfields[0].rows: must be at least 2"), std::string::npos) << msg;
}

TEST(TerrainSpecErrors, StartAreaNotOnGround) {
  // The floor ends at x = 0.2: the hind feet (x = -0.37) are off the terrain.
  std::string msg = parse_error(
      "name: t\ndescription: d\nsource: s\nstart: {x: 0, y: 0}\ngoal: {x: 1, y: 0}\n"
      "boxes:\n  - {name: floor, center: [1.2, 0, -0.05], size: [2, 2, 0.1]}\n");
  EXPECT_NE(msg.find("bad.yaml:4: start: start area not on ground"), std::string::npos) << msg;
  EXPECT_NE(msg.find("LH foot"), std::string::npos) << msg;
  // Turned by 90°, the feet at y = ±0.37 miss a 0.7 m wide floor.
  msg = parse_error(
      "name: t\ndescription: d\nsource: s\nstart: {x: 0, y: 0, yaw_deg: 90}\ngoal: {x: 1, y: 0}\n"
      "boxes:\n  - {name: floor, center: [0, 0, -0.05], size: [4, 0.7, 0.1]}\n");
  EXPECT_NE(msg.find("start area not on ground"), std::string::npos) << msg;
  // On a surface below min_allowed_height.
  msg = parse_error(kMinimal + "min_allowed_height: 0.05\n");
  EXPECT_NE(msg.find("below min_allowed_height"), std::string::npos) << msg;
  // The goal must be on the terrain too.
  msg = parse_error(
      "name: t\ndescription: d\nsource: s\nstart: {x: 0, y: 0}\ngoal: {x: 9, y: 0}\n"
      "boxes:\n  - {name: floor, center: [0, 0, -0.05], size: [4, 2, 0.1]}\n");
  EXPECT_NE(msg.find("bad.yaml:5: goal:"), std::string::npos) << msg;
}

// ---- cost: consistent with the feature functions --------------------------------------------

TEST(TerrainSpecCost, GridMatchesTheFeatureFunction) {
  for (const char* name : {"gap25", "stairs", "ramp15", "stepping_stones"}) {
    SCOPED_TRACE(name);
    const TerrainSpec t = TerrainSpec::load(name);
    const HeightDeviationParams& p = t.cost_params();
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> ix(0, t.cost_grid_nx() - 1), iy(0, t.cost_grid_ny() - 1);
    for (int k = 0; k < 200; ++k) {
      // A grid cell centre: the window of exact heights, the feature, the cost.
      const double x = t.cost_grid_origin().x() + ix(rng) * TerrainSpec::kCostCellSize;
      const double y = t.cost_grid_origin().y() + iy(rng) * TerrainSpec::kCostCellSize;
      std::vector<double> window;
      const int hw = static_cast<int>(std::lround(p.window_half / 0.02));
      for (int j = -hw; j <= hw; ++j)
        for (int i = -hw; i <= hw; ++i) window.push_back(t.height(x + 0.02 * i, y + 0.02 * j));
      double expected = height_deviation_cell_cost(t.height(x, y), height_deviation(window), p);
      // The drop rule: a neighbour within 6 cm more than 10 cm higher or lower.
      const DropParams drop;
      for (int j = -3; j <= 3; ++j)
        for (int i = -3; i <= 3; ++i) {
          const double v = t.height(x + 0.02 * i, y + 0.02 * j);
          if (std::isfinite(v) && std::isfinite(t.height(x, y)) &&
              std::abs(v - t.height(x, y)) > drop.height)
            expected = drop.max_cost;
        }
      EXPECT_NEAR(t.cost(x, y), expected, 2e-5) << x << ", " << y;
    }
  }
}

TEST(TerrainSpecCost, RampsCostLittleAndGrowWithSlope) {
  // A plane has a height deviation of tan(a) · mean|dx| over the window (0.034 m for ±0.06):
  // below f_flat up to ~16°, small above, never large on the built-in ramps.
  double prev = -1.0;
  for (const char* name : {"ramp10", "ramp15", "ramp20"}) {
    const TerrainSpec t = TerrainSpec::load(name);
    const double c = t.cost(1.6, 0.0);
    EXPECT_GE(c, prev);
    EXPECT_LT(c, 0.5);
    prev = c;
  }
  EXPECT_GT(prev, 0.0);  // the 20° ramp
}

// TerrainSpec's distance_to_cheap starts its rings at a lower bound from the costmap's cells
// (CheapCells); it must return what the plain ring search (TerrainModel's) returns, exactly, on
// every built-in terrain: random points over the grid and past it, points on grid nodes and
// cell edges, the planner's limit (the bound's, built by the first call) and another one.
TEST(TerrainSpecCost, DistanceToCheapEqualsTheRingSearch) {
  std::mt19937_64 rng(7);
  long points = 0, far = 0;
  for (const std::string& name : TerrainSpec::builtin_names()) {
    const TerrainSpec t = TerrainSpec::load(name);
    const Bounds& b = t.bounds();
    std::uniform_real_distribution<double> ux(b.min_x - 0.3, b.max_x + 0.3),
        uy(b.min_y - 0.3, b.max_y + 0.3);
    const Vec2 o = t.cost_grid_origin();
    const double cell = TerrainSpec::kCostCellSize;
    for (double limit : {0.8, 0.5, 0.8}) {
      for (int k = 0; k < 3000; ++k) {
        double x = ux(rng), y = uy(rng);
        if (k % 3 == 1) {  // a grid node
          x = o.x() + std::round((x - o.x()) / cell) * cell;
          y = o.y() + std::round((y - o.y()) / cell) * cell;
        } else if (k % 3 == 2) {  // a cell edge
          x = o.x() + std::round((x - o.x()) / cell) * cell;
        }
        const double fast = t.distance_to_cheap(x, y, limit, 0.01, 0.3);
        const double plain = t.TerrainModel::distance_to_cheap(x, y, limit, 0.01, 0.3);
        ASSERT_EQ(fast, plain) << name << " at (" << x << ", " << y << "), limit " << limit;
        ++points;
        far += plain > 0.05;
      }
    }
  }
  // The points far from every cheap cell, where the bound skips rings, are many.
  EXPECT_GT(far, points / 20) << far << " of " << points;
}

// max_height bounds height() from above over a box, on every built-in terrain: random boxes up
// to 0.4 m wide over and past each terrain, 20 random points in each; on a box over one flat top
// it is that top (so the coupled cost can skip the shin samples there).
TEST(TerrainSpec, MaxHeightBoundsTheHeightInABox) {
  std::mt19937_64 rng(5);
  long tight = 0, boxes = 0;
  for (const std::string& name : TerrainSpec::builtin_names()) {
    const TerrainSpec t = TerrainSpec::load(name);
    const Bounds& b = t.bounds();
    std::uniform_real_distribution<double> ux(b.min_x - 0.2, b.max_x + 0.2),
        uy(b.min_y - 0.2, b.max_y + 0.2), size(0.0, 0.4), unit(0.0, 1.0);
    for (int k = 0; k < 2000; ++k) {
      const double x0 = ux(rng), y0 = uy(rng), x1 = x0 + size(rng), y1 = y0 + 0.5 * size(rng);
      const double top = t.max_height(x0, y0, x1, y1);
      double highest = -std::numeric_limits<double>::infinity();
      for (int j = 0; j < 20; ++j) {
        const double x = x0 + (x1 - x0) * unit(rng), y = y0 + (y1 - y0) * unit(rng);
        const double h = t.height(x, y);
        if (std::isnan(h)) continue;
        ASSERT_LE(h, top) << name << " at (" << x << ", " << y << ")";
        highest = std::max(highest, h);
      }
      for (const auto& [x, y] : {std::pair{x0, y0}, std::pair{x1, y1}, std::pair{x0, y1}}) {
        const double h = t.height(x, y);
        if (!std::isnan(h)) {
          ASSERT_LE(h, top) << name << " corner (" << x << ", " << y << ")";
        }
      }
      ++boxes;
      tight += std::isfinite(highest) && top == highest;
    }
  }
  EXPECT_GT(tight, boxes / 4) << tight << " of " << boxes;  // often exact: a box over one top
  const TerrainSpec flat = TerrainSpec::load("flat");
  EXPECT_EQ(flat.max_height(0.5, -0.2, 0.8, 0.1), flat.height(0.6, 0.0));
}

TEST(Features, TableIBarrier) {
  const HeightDeviationParams p;
  EXPECT_DOUBLE_EQ(height_deviation_cost(0.0, p), 0.0);
  EXPECT_DOUBLE_EQ(height_deviation_cost(0.01, p), 0.0);
  EXPECT_NEAR(height_deviation_cost(0.035, p), -std::log(0.5), 1e-12);
  // Saturates at flat + (1 - e^-1)(max - flat) = 0.0416 (reference §2.1).
  EXPECT_LT(height_deviation_cost(0.0415, p), 1.0);
  EXPECT_DOUBLE_EQ(height_deviation_cost(0.0417, p), 1.0);
  EXPECT_DOUBLE_EQ(height_deviation_cost(0.5, p), 1.0);
  EXPECT_DOUBLE_EQ(slope_cost(0.5 * kDeg), 0.0);
  EXPECT_NEAR(slope_cost(35.5 * kDeg), -std::log(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(slope_cost(80 * kDeg), 1.0);
  EXPECT_DOUBLE_EQ(height_deviation_cell_cost(std::nan(""), 0.0, p), 1.0);
  HeightDeviationParams q;
  q.min_allowed_height = -0.1;
  EXPECT_DOUBLE_EQ(height_deviation_cell_cost(-0.12, 0.0, q), 1.0);
  EXPECT_DOUBLE_EQ(height_deviation_cell_cost(-0.08, 0.0, q), 0.0);
  // Mean absolute deviation, unknown samples skipped.
  const std::vector<double> h = {0.0, 0.0, 0.1, 0.1, std::nan("")};
  EXPECT_NEAR(height_deviation(h), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(height_deviation(std::vector<double>{std::nan("")}), 0.0);
}

// ---- MJCF -----------------------------------------------------------------------------------

// A tiny XML well-formedness check: balanced tags, quoted attributes.
bool well_formed(const std::string& xml, std::string* why) {
  std::vector<std::string> stack;
  size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    const size_t end = xml.find('>', i);
    if (end == std::string::npos) return *why = "unterminated tag", false;
    std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (std::count(tag.begin(), tag.end(), '"') % 2 != 0) return *why = "quote in " + tag, false;
    if (tag.starts_with("/")) {
      if (stack.empty() || stack.back() != tag.substr(1)) return *why = "mismatch " + tag, false;
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.ends_with("/");
    const std::string name = tag.substr(0, tag.find_first_of(" /"));
    if (!self_closing) stack.push_back(name);
  }
  if (!stack.empty()) return *why = "unclosed " + stack.back(), false;
  return true;
}

// MuJoCo opened at run time: the terrain library and its test target do not link MuJoCo
// (CMakeLists.txt), yet the generated MJCF should be checked by MuJoCo itself.
struct MujocoApi {
  void* lib = nullptr;
  decltype(&mj_loadXML) load_xml = nullptr;
  decltype(&mj_deleteModel) delete_model = nullptr;
  decltype(&mj_makeData) make_data = nullptr;
  decltype(&mj_deleteData) delete_data = nullptr;
  decltype(&mj_forward) forward = nullptr;
  decltype(&mj_ray) ray = nullptr;
  decltype(&mj_name2id) name2id = nullptr;

  MujocoApi() {
    for (const char* so : {"libmujoco.so.2.2.2", "libmujoco.so"})
      if ((lib = dlopen(so, RTLD_NOW | RTLD_LOCAL)) != nullptr) break;
    if (lib == nullptr) return;
    load_xml = reinterpret_cast<decltype(load_xml)>(dlsym(lib, "mj_loadXML"));
    delete_model = reinterpret_cast<decltype(delete_model)>(dlsym(lib, "mj_deleteModel"));
    make_data = reinterpret_cast<decltype(make_data)>(dlsym(lib, "mj_makeData"));
    delete_data = reinterpret_cast<decltype(delete_data)>(dlsym(lib, "mj_deleteData"));
    forward = reinterpret_cast<decltype(forward)>(dlsym(lib, "mj_forward"));
    ray = reinterpret_cast<decltype(ray)>(dlsym(lib, "mj_ray"));
    name2id = reinterpret_cast<decltype(name2id)>(dlsym(lib, "mj_name2id"));
  }
  bool ok() const {
    return load_xml && delete_model && make_data && delete_data && forward && ray && name2id;
  }
};

// Loads the terrain's MJCF in MuJoCo, then casts rays straight down and compares the hit height
// with the exact height() (away from edges, where a ray may graze a side face).
void check_in_mujoco(const MujocoApi& mj, const TerrainSpec& t) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("qs_terrain_" + t.name() + "_" + std::to_string(getpid()) + ".xml");
  std::ofstream(path) << t.mjcf_standalone();
  char err[1000] = "";
  mjModel* m = mj.load_xml(path.c_str(), nullptr, err, sizeof(err));
  std::filesystem::remove(path);
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->ngeom,
            static_cast<int>(t.boxes().size() + t.ramps().size() + t.heightfields().size()));
  for (const auto& h : t.mjcf_hfield_data()) {
    const int id = mj.name2id(m, mjOBJ_HFIELD, h.name.c_str());
    ASSERT_GE(id, 0);
    ASSERT_EQ(m->hfield_nrow[id], h.rows);
    ASSERT_EQ(m->hfield_ncol[id], h.cols);
    std::copy(h.data.begin(), h.data.end(), m->hfield_data + m->hfield_adr[id]);
  }
  for (int g = 0; g < m->ngeom; ++g) EXPECT_NEAR(m->geom_friction[3 * g], t.friction(), 1e-9);
  mjData* d = mj.make_data(m);
  mj.forward(m, d);
  std::mt19937 rng(3);
  const Bounds b = t.bounds();
  std::uniform_real_distribution<double> ux(b.min_x, b.max_x), uy(b.min_y, b.max_y);
  int compared = 0;
  for (int k = 0; k < 3000; ++k) {
    const double x = ux(rng), y = uy(rng);
    const double h = t.height(x, y);
    // Skip points within 3 mm of a height jump (edges, risers).
    bool near_edge = false;
    for (const auto& [dx, dy] : {std::pair{3e-3, 0.0}, {-3e-3, 0.0}, {0.0, 3e-3}, {0.0, -3e-3}}) {
      const double hn = t.height(x + dx, y + dy);
      near_edge |= std::isnan(hn) != std::isnan(h) || std::abs(hn - h) > 3e-3;
    }
    if (near_edge) continue;
    const mjtNum pnt[3] = {x, y, 10.0}, dir[3] = {0.0, 0.0, -1.0};
    int geom = -1;
    const mjtNum dist = mj.ray(m, d, pnt, dir, nullptr, 1, -1, &geom);
    if (std::isnan(h)) {
      EXPECT_LT(dist, 0.0) << t.name() << " at " << x << ", " << y;
    } else {
      ASSERT_GE(dist, 0.0) << t.name() << " at " << x << ", " << y;
      EXPECT_NEAR(10.0 - dist, h, 1e-6) << t.name() << " at " << x << ", " << y;
      ++compared;
    }
  }
  EXPECT_GT(compared, 1000);
  mj.delete_data(d);
  mj.delete_model(m);
}

TEST(TerrainSpecMjcf, WellFormedAndNamed) {
  for (const auto& name : TerrainSpec::builtin_names()) {
    const TerrainSpec t = TerrainSpec::load(name);
    std::string why;
    EXPECT_TRUE(well_formed(t.mjcf_standalone(), &why)) << name << ": " << why;
    const std::string wb = t.mjcf_worldbody();
    for (const auto& box : t.boxes())
      EXPECT_NE(wb.find("name=\"terrain_" + box.name + "\""), std::string::npos);
    EXPECT_NE(wb.find("contype=\"1\" conaffinity=\"1\""), std::string::npos);
    EXPECT_NE(wb.find("group=\"0\""), std::string::npos);
  }
}

TEST(TerrainSpecMjcf, MujocoLoadsEveryBuiltinAndAgreesWithHeight) {
  const MujocoApi mj;
  if (!mj.ok()) GTEST_SKIP() << "libmujoco not found at run time";
  for (const auto& name : TerrainSpec::builtin_names()) {
    SCOPED_TRACE(name);
    check_in_mujoco(mj, TerrainSpec::load(name));
  }
  // Yawed ramps and height fields (no built-in has them): the row/col layout must match MuJoCo.
  check_in_mujoco(
      mj, TerrainSpec::parse(kMinimal + "ramps:\n"
                                        "  - {name: r, from: [0.2, -0.6, 0], length: 1.2,"
                                        " width: 0.5, angle_deg: 15, yaw_deg: 60,"
                                        " thickness: 0.2}\n"
                                        "heightfields:\n"
                                        "  - {name: hf, center: [-1.0, 0.5], size: [0.6, 0.4],"
                                        " base_z: 0.1, rows: 3, cols: 4, heights: [0, 0.01,"
                                        " 0.02, 0.03, 0.03, 0.04, 0.05, 0.06, 0.06, 0.07,"
                                        " 0.08, 0.09]}\n",
                             "mixed.yaml"));
}

}  // namespace
}  // namespace quadstep::terrain

namespace quadstep::terrain {
namespace {

// Friction per element (issue 26 item 4): an element's own `friction` is what friction() reads on
// it and what its MJCF geom carries; elsewhere the terrain's; the exact costmap prices cells below
// set_min_friction at the maximum; a non-positive coefficient is an input error naming the field.
TEST(TerrainSpecFriction, AnElementsOwnFrictionIsReadWrittenAndPriced) {
  const std::string yaml = R"(name: icy
description: a floor with an icy patch
source: test
friction: 0.6
start: {x: 0.0, y: 0.0, yaw_deg: 0.0}
goal: {x: 2.0, y: 0.0}
boxes:
  - {name: floor, center: [0.5, 0.0, -0.05], size: [4.0, 2.0, 0.1]}
  - {name: ice, center: [1.5, 0.0, -0.0495], size: [0.4, 0.4, 0.1], friction: 0.1}
)";
  TerrainSpec t = TerrainSpec::parse(yaml, "icy.yaml");
  EXPECT_DOUBLE_EQ(t.friction(0.0, 0.0), 0.6);
  EXPECT_DOUBLE_EQ(t.friction(1.5, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(t.friction(9.0, 9.0), 0.6);  // off every element: the terrain's
  const std::string mjcf = t.mjcf_worldbody();
  EXPECT_NE(mjcf.find("friction=\"0.1 "), std::string::npos) << mjcf;
  EXPECT_NE(mjcf.find("friction=\"0.6 "), std::string::npos) << mjcf;
  // Flush with the floor: no height feature prices it; the friction rule does.
  EXPECT_LT(t.cost(1.5, 0.0), 0.8);
  t.set_min_friction(0.3);
  EXPECT_DOUBLE_EQ(t.cost(1.5, 0.0), 1.0);
  EXPECT_LT(t.cost(0.5, 0.0), 0.1);
  t.set_min_friction(0.0);
  EXPECT_LT(t.cost(1.5, 0.0), 0.8);
  std::string bad = yaml;
  bad.replace(bad.find("friction: 0.1"), 13, "friction: -1");
  try {
    TerrainSpec::parse(bad, "icy.yaml");
    ADD_FAILURE() << "a negative friction was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("boxes[1].friction"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadstep::terrain
