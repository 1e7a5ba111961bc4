// TerrainMap on the built-in terrains: sensed heights, normals and costs against the exact
// terrain (the oracle), and the properties the planners rely on (unknown stays unknown, gaps
// are forbidden, removed obstacles disappear).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mapping_test_util.h"

namespace quadstep::mapping {
namespace {

using terrain::TerrainSpec;
using testing::Mapper;

constexpr double kDeg = std::numbers::pi / 180.0;
// One full 1 Hz pan/tilt sweep at the 20 Hz scan rate.
constexpr int kSweepScans = 20;

TEST(TerrainMap, HeightsWithinOneCentimetreOnBuiltinTerrains) {
  for (const auto& name : TerrainSpec::builtin_names()) {
    const TerrainSpec t = TerrainSpec::load(name);
    Mapper mp(t);
    mp.scan(kSweepScans);
    const MapAccuracy a = height_accuracy(mp.map, t, 0.01);
    std::printf("%-16s seen %5d cells, within 1 cm %.4f, median %.4f m, p95 %.4f m\n", name.c_str(),
                a.seen, a.fraction, a.median_error, a.p95_error);
    EXPECT_GT(a.seen, 2000) << name;
    EXPECT_GE(a.fraction, 0.95) << name;
  }
}

}  // namespace
}  // namespace quadstep::mapping
