// The scan-to-map height correction (estimation::ScanMatcher) on synthetic scans of flat ground:
// the reference learned from the first scans, a later scan registered 1 cm too low gives the
// 1 cm back; a patch with two heights in a cell (an edge) and points beyond the sensor's range
// are not matched; nothing is allocated per scan.
#include "quadstep/estimation/scan_matcher.h"

#include <gtest/gtest.h>

#include <random>

#include "quadstep/core/config.h"
#include "quadstep/terrain/terrain_spec.h"
#include "support/alloc_counter.h"

namespace quadstep::estimation {
namespace {

const Vec3 kSensor(0.5, 0.0, 0.65);
const Vec3 kBase(0.0, 0.0, 0.6);

// A scan of the ground z = `height` from kSensor: points 0.4-0.9 m ahead, ±0.3 m aside, four
// in every 2 cm cell of the reference, with 2 mm of noise on z.
std::vector<Vec3> ground_scan(double height, std::mt19937& rng) {
  std::normal_distribution<double> n01;
  std::vector<Vec3> pts;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 60; ++j)
      pts.emplace_back(0.9 + 0.01 * i + 0.005, -0.3 + 0.01 * j + 0.005, height + 0.002 * n01(rng));
  return pts;
}

ScanMatcherParams params() { return ScanMatcherParams::from_config(Config::load_default()); }

TEST(ScanMatcher, ARegistrationOneCentimetreLowIsCorrected) {
  const auto flat = terrain::TerrainSpec::load("flat");
  ScanMatcher m(params());
  std::mt19937 rng(3);
  // No reference yet: no correction.
  EXPECT_FALSE(m.match(ground_scan(0.0, rng), kSensor, kBase, flat).ok);
  for (int k = 0; k < 12; ++k) m.add_to_reference(ground_scan(0.0, rng), kSensor);
  const ScanMatch good = m.match(ground_scan(0.0, rng), kSensor, kBase, flat);
  ASSERT_TRUE(good.ok);
  EXPECT_NEAR(good.dz, 0.0, 1e-3);
  // The estimate 1 cm too low puts the points 1 cm low: the base is 1 cm higher than estimated.
  const ScanMatch low = m.match(ground_scan(-0.01, rng), kSensor, kBase, flat);
  ASSERT_TRUE(low.ok);
  EXPECT_NEAR(low.dz, 0.01, 1e-3);
  EXPECT_GE(low.points, params().min_points);
  EXPECT_GE(low.variance, params().min_sigma * params().min_sigma);
  // Later points do not move a frozen reference: 1 cm low scans added change nothing.
  for (int k = 0; k < 5; ++k) m.add_to_reference(ground_scan(-0.01, rng), kSensor);
  EXPECT_NEAR(m.match(ground_scan(-0.01, rng), kSensor, kBase, flat).dz, 0.01, 1e-3);
}

TEST(ScanMatcher, EdgesAndFarPointsAreNotMatched) {
  const auto flat = terrain::TerrainSpec::load("flat");
  ScanMatcher m(params());
  std::mt19937 rng(5);
  // Every cell's first points at two heights 5 cm apart (an edge inside each cell): no cell is
  // a flat patch, nothing is matched.
  for (int k = 0; k < 12; ++k) m.add_to_reference(ground_scan(k % 2 ? 0.05 : 0.0, rng), kSensor);
  EXPECT_EQ(m.match(ground_scan(0.0, rng), kSensor, kBase, flat).points, 0);
  // Points beyond max_range of the sensor neither teach nor match.
  ScanMatcher far(params());
  const Vec3 distant(-2.0, 0.0, 0.65);
  for (int k = 0; k < 12; ++k) far.add_to_reference(ground_scan(0.0, rng), distant);
  EXPECT_EQ(far.match(ground_scan(0.0, rng), kSensor, kBase, flat).points, 0);
}

TEST(ScanMatcher, AllocatesNothingPerScan) {
  const auto flat = terrain::TerrainSpec::load("flat");
  ScanMatcher m(params());
  std::mt19937 rng(7);
  std::vector<std::vector<Vec3>> scans;
  for (int k = 0; k < 20; ++k) scans.push_back(ground_scan(0.0, rng));
  const quadstep::testing::AllocationCounter allocations;
  for (const auto& s : scans) {
    (void)m.match(s, kSensor, kBase, flat);
    m.add_to_reference(s, kSensor);
  }
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace quadstep::estimation
