// DepthSensor's error models (config/mapping.yaml mapping.sensor.*, docs/mapping.md#sensor-model):
// each effect of the Xtion model alone against the exact depths of the same rays, and the model
// as a whole: seeded, deterministic, allocation-free after warm-up, selectable in config.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "mapping/mapping_test_util.h"
#include "quadstep/core/config.h"
#include "support/alloc_counter.h"

namespace quadstep::mapping {
namespace {

using terrain::TerrainSpec;
using Model = DepthSensorParams::Model;

// The Xtion model with every effect off (then switched on one by one).
DepthSensorParams quiet_xtion() {
  DepthSensorParams p;
  p.model = Model::kXtion;
  p.noise_a = p.noise_b = 0.0;
  p.noise_angle_k = 0.0;
  p.disparity_step_px = 0.0;
  p.lateral_px = p.lateral_angle_px = 0.0;
  p.grazing_limit = std::numbers::pi / 2;
  p.edge_dropout = 0.0;
  p.outlier_fraction = 0.0;
  return p;
}

// Depth along the optical axis of world points seen from the sensor pose at t.
std::vector<double> depths(const DepthSensor& s, const Pose& base, double t,
                           const PointCloud& cloud) {
  const Pose sp = s.sensor_pose(base, t);
  std::vector<double> z;
  for (const Vec3& q : cloud.points)
    z.push_back((sp.orientation.inverse() * (q - sp.position)).x());
  return z;
}

struct Flat {
  TerrainSpec t = TerrainSpec::load("flat");
  testing::Scene scene{t};
  Pose base = testing::start_pose(t);
  PointCloud exact, noisy;
  // The same rays through an ideal sensor and through `p`.
  void scan(const DepthSensorParams& p, double time = 0.0) {
    DepthSensorParams ideal = p;
    ideal.noise_scale = 0.0;
    DepthSensor a(ideal), b(p);
    a.scan(scene.m(), scene.d(), base, time, exact);
    b.scan(scene.m(), scene.d(), base, time, noisy);
  }
};

// Axial noise: with quantization, lateral noise, dropouts and outliers off, pixel for pixel the
// depth error has the model's σ_z(z) = a + b (z - c)² (flat ground: the incidence term is off
// here), measured per 0.2 m depth bin (those with 500 pixels or more) within 10 %. At t = 0.5 s
// the tilt is at its highest, so the depths reach about 1.3 m.
TEST(DepthSensor, XtionAxialNoiseHasTheModelsSigma) {
  Flat f;
  DepthSensorParams p = quiet_xtion();
  p.noise_a = 0.0012;
  p.noise_b = 0.0019;
  f.scan(p, 0.5);
  DepthSensor s(p);
  const auto z0 = depths(s, f.base, 0.5, f.exact), z1 = depths(s, f.base, 0.5, f.noisy);
  ASSERT_EQ(z0.size(), z1.size());
  int bins = 0;
  for (double lo = 0.4; lo < 1.4; lo += 0.2) {
    double sum2 = 0, model2 = 0;
    int n = 0;
    for (size_t i = 0; i < z0.size(); ++i) {
      if (z0[i] < lo || z0[i] >= lo + 0.2) continue;
      const double e = z0[i] - p.noise_c, sigma = p.noise_a + p.noise_b * e * e;
      sum2 += (z1[i] - z0[i]) * (z1[i] - z0[i]);
      model2 += sigma * sigma;
      ++n;
    }
    if (n < 500) continue;
    ++bins;
    const double ratio = std::sqrt(sum2 / model2);
    std::printf("depth %.2f-%.2f m: %d pixels, measured/model sigma %.3f\n", lo, lo + 0.2, n,
                ratio);
    EXPECT_NEAR(ratio, 1.0, 0.1) << lo;
  }
  EXPECT_GE(bins, 3);
}

// Disparity quantization alone: every depth is f b / (k step) for a whole k, and the exact depth
// is within half a step of it (Khoshelham & Elberink 2012: 2.9 mm steps at 1 m).
TEST(DepthSensor, XtionDepthsComeInDisparitySteps) {
  Flat f;
  DepthSensorParams p = quiet_xtion();
  p.disparity_step_px = 0.125;
  f.scan(p);
  DepthSensor s(p);
  const auto z0 = depths(s, f.base, 0.0, f.exact), z1 = depths(s, f.base, 0.0, f.noisy);
  ASSERT_EQ(z0.size(), z1.size());
  const double fb = p.focal_px * p.baseline;
  for (size_t i = 0; i < z1.size(); ++i) {
    const double k = fb / z1[i] / p.disparity_step_px;
    ASSERT_NEAR(k, std::round(k), 1e-6) << i;
    const double step = z0[i] * z0[i] * p.disparity_step_px / fb;
    ASSERT_LE(std::abs(z1[i] - z0[i]), 0.5 * step + 1e-9) << i;
  }
  EXPECT_NEAR(1.0 * 1.0 * p.disparity_step_px / fb, 0.0029, 0.0001);  // the step at 1 m
}

// Lateral noise alone (Nguyen 2012: σ_L = 0.8 px z / f): the depth along the optical axis is
// the exact one, and the point moves in the image plane by σ_L per axis (measured over the scan
// within 5 %).
TEST(DepthSensor, XtionLateralNoiseMovesPointsInTheImagePlane) {
  Flat f;
  DepthSensorParams p = quiet_xtion();
  p.lateral_px = 0.8;
  f.scan(p);
  ASSERT_EQ(f.exact.points.size(), f.noisy.points.size());
  DepthSensor s(p);
  const auto z0 = depths(s, f.base, 0.0, f.exact), z1 = depths(s, f.base, 0.0, f.noisy);
  double moved2 = 0, model2 = 0;
  for (size_t i = 0; i < z0.size(); ++i) {
    ASSERT_NEAR(z1[i], z0[i], 1e-9) << i;
    moved2 += (f.noisy.points[i] - f.exact.points[i]).squaredNorm();
    const double sl = p.lateral_px * z0[i] / p.focal_px;
    model2 += 2 * sl * sl;  // two image axes
  }
  const double ratio = std::sqrt(moved2 / model2);
  std::printf("lateral: measured/model displacement %.3f\n", ratio);
  EXPECT_NEAR(ratio, 1.0, 0.05);
}

// Grazing incidence: with a 50° limit, no return from the ground beyond 50° to its normal (the
// ideal sensor sees some: at t = 0.5 s, the tilt at its highest, the ground is seen at up to the
// 1.5 m range, 64°), and every nearer one still there.
TEST(DepthSensor, XtionLosesReturnsAtGrazingIncidence) {
  Flat f;
  DepthSensorParams p = quiet_xtion();
  p.grazing_limit = 50.0 * std::numbers::pi / 180.0;
  f.scan(p, 0.5);
  auto incidence = [&](const Vec3& q) {
    const Vec3 ray = (q - f.exact.origin).normalized();
    return std::acos(std::abs(ray.z()));
  };
  int beyond = 0, within = 0;
  for (const Vec3& q : f.exact.points) {
    beyond += incidence(q) > p.grazing_limit + 0.01;
    within += incidence(q) < p.grazing_limit - 0.01;
  }
  ASSERT_GT(beyond, 1000);
  int kept_beyond = 0;
  for (const Vec3& q : f.noisy.points) kept_beyond += incidence(q) > p.grazing_limit + 0.01;
  EXPECT_EQ(kept_beyond, 0);
  EXPECT_GE(static_cast<int>(f.noisy.points.size()), within);
  std::printf("grazing: %d of %zu returns beyond 50 deg dropped\n", beyond, f.exact.points.size());
}

// Depth discontinuities: on the stepping stones (their far edges occlude the floor 16 cm below),
// edge_dropout 1 removes the pixels next to a depth jump, and nothing on flat ground; 0.5 about
// half of them (within 4 binomial σ).
TEST(DepthSensor, XtionLosesReturnsOnDepthDiscontinuities) {
  for (const char* name : {"flat", "stepping_stones"}) {
    const TerrainSpec t = TerrainSpec::load(name);
    testing::Scene scene(t);
    const Pose base = testing::start_pose(t);
    PointCloud cloud;
    int n[3];
    const double drop[3] = {0.0, 0.5, 1.0};
    for (int k = 0; k < 3; ++k) {
      DepthSensorParams p = quiet_xtion();
      p.edge_dropout = drop[k];
      DepthSensor s(p);
      n[k] = s.scan(scene.m(), scene.d(), base, 0.0, cloud);
    }
    std::printf("%s: returns with edge dropout 0 / 0.5 / 1: %d / %d / %d\n", name, n[0], n[1],
                n[2]);
    if (std::string(name) == "flat") {
      EXPECT_EQ(n[2], n[0]);
    } else {
      const int edge = n[0] - n[2];
      EXPECT_GT(edge, 50);
      EXPECT_NEAR(n[0] - n[1], edge / 2.0, 4.0 * std::sqrt(edge / 4.0) + 1);
    }
  }
}

// Outliers: the configured share of returns is replaced by a random depth along the ray (off the
// ground by more than 5 cm), at a rate within 4 binomial σ of 1 %.
TEST(DepthSensor, OutliersReplaceTheConfiguredShareOfReturns) {
  for (const Model model : {Model::kXtion, Model::kKinect}) {
    Flat f;
    DepthSensorParams p = quiet_xtion();
    p.model = model;
    if (model == Model::kKinect) p.noise_scale = 1.0;  // the Kinect noise is then a + b = 0
    p.outlier_fraction = 0.01;
    int off = 0, n = 0;
    for (int k = 0; k < 5; ++k) {
      f.scan(p, 0.05 * k);
      ASSERT_EQ(f.noisy.points.size(), f.exact.points.size());
      for (const Vec3& q : f.noisy.points) off += std::abs(q.z()) > 0.05;
      n += static_cast<int>(f.noisy.points.size());
    }
    const double rate = static_cast<double>(off) / n;
    std::printf("outliers: %d of %d returns (%.3f %%)\n", off, n, 100 * rate);
    // A few outliers land within 5 cm of the ground: slightly below 1 %.
    EXPECT_NEAR(rate, 0.0095, 4 * std::sqrt(0.01 * 0.99 / n) + 0.0005);
  }
}

// The whole Xtion model (the config default): the same seed gives the same scan, another seed
// another one, and after the first scan it allocates nothing (AllocationCounter).
TEST(DepthSensor, XtionModelIsSeededAndAllocatesNothingAfterWarmUp) {
  const TerrainSpec t = TerrainSpec::load("stepping_stones");
  testing::Scene scene(t);
  const Pose base = testing::start_pose(t);
  DepthSensorParams p = DepthSensorParams::from_config(Config::load_default());
  ASSERT_EQ(p.model, Model::kXtion);
  PointCloud a, b, c;
  DepthSensor s1(p), s2(p);
  DepthSensorParams q = p;
  q.seed = p.seed + 1;
  DepthSensor s3(q);
  for (int k = 0; k < 3; ++k) {
    s1.scan(scene.m(), scene.d(), base, 0.05 * k, a);
    s2.scan(scene.m(), scene.d(), base, 0.05 * k, b);
    s3.scan(scene.m(), scene.d(), base, 0.05 * k, c);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
    EXPECT_TRUE(a.points.size() != c.points.size() || a.points[100] != c.points[100]);
  }
  long allocs = 0;
  for (int k = 3; k < 13; ++k) {
    quadstep::testing::AllocationCounter counter;
    s1.scan(scene.m(), scene.d(), base, 0.05 * k, a);
    allocs += counter.count();
  }
  EXPECT_EQ(allocs, 0);
}

// Config: the model is selectable and the noise must-show of issue 22 (σ = 1 cm constant depth
// noise and 1 % outliers) is two overrides (bad values: MappingConfig.BadValuesAreInputErrors).
TEST(DepthSensor, ModelAndNoiseFromConfig) {
  Config cfg = Config::load_default();
  for (const char* set : {"mapping.sensor.model=kinect", "mapping.sensor.noise_abc=[0.01,0,0.4]",
                          "mapping.sensor.outlier_fraction=0.01"})
    cfg.set(set);
  const DepthSensorParams p = DepthSensorParams::from_config(cfg);
  EXPECT_EQ(p.model, Model::kKinect);
  EXPECT_EQ(p.noise_a, 0.01);
  EXPECT_EQ(p.noise_b, 0.0);
  EXPECT_EQ(p.outlier_fraction, 0.01);
}

}  // namespace
}  // namespace quadstep::mapping
