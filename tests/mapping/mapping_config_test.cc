// config/mapping.yaml holds every mapping parameter; its values are the code defaults, and bad
// values are input errors.
#include <gtest/gtest.h>

#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/mapping/depth_sensor.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/mapping/terrain_map.h"

namespace quadstep::mapping {
namespace {

TEST(MappingConfig, FileMatchesTheDefaults) {
  const Config cfg = Config::load_default();
  const DepthSensorParams s = DepthSensorParams::from_config(cfg), s0;
  EXPECT_EQ(s.width, s0.width);
  EXPECT_EQ(s.height, s0.height);
  EXPECT_NEAR(s.tilt, s0.tilt, 1e-2);
  EXPECT_NEAR(s.fov_horizontal, s0.fov_horizontal, 1e-3);
  EXPECT_NEAR(s.fov_vertical, s0.fov_vertical, 1e-3);
  EXPECT_EQ(s.max_range, s0.max_range);
  EXPECT_EQ(s.rate_hz, s0.rate_hz);
  EXPECT_NEAR(s.pan_amplitude, s0.pan_amplitude, 1e-2);
  EXPECT_NEAR(s.tilt_amplitude, s0.tilt_amplitude, 1e-2);
  EXPECT_EQ(s.noise_a, s0.noise_a);
  EXPECT_EQ(s.model, s0.model);
  EXPECT_EQ(s.outlier_fraction, s0.outlier_fraction);
  EXPECT_EQ(s.focal_px, s0.focal_px);
  EXPECT_EQ(s.disparity_step_px, s0.disparity_step_px);
  EXPECT_EQ(s.lateral_px, s0.lateral_px);
  EXPECT_NEAR(s.grazing_limit, s0.grazing_limit, 1e-3);
  EXPECT_EQ(s.edge_jump, s0.edge_jump);
  EXPECT_EQ(s.edge_dropout, s0.edge_dropout);
  const OccupancyMapParams o = OccupancyMapParams::from_config(cfg), o0;
  EXPECT_EQ(o.resolution, o0.resolution);
  EXPECT_EQ(o.clear_distance, o0.clear_distance);
  EXPECT_EQ(o.surface_margin, o0.surface_margin);
  EXPECT_EQ(o.change_tolerance, o0.change_tolerance);
  EXPECT_EQ(o.min_hits, o0.min_hits);
  const TerrainMapParams t = TerrainMapParams::from_config(cfg), t0;
  EXPECT_EQ(t.length, t0.length);
  EXPECT_EQ(t.width, t0.width);
  EXPECT_EQ(t.min_pca_points, t0.min_pca_points);
  EXPECT_EQ(t.min_support, t0.min_support);
  EXPECT_EQ(t.top_hit_ratio, t0.top_hit_ratio);
  EXPECT_EQ(t.cost.height_deviation.cost.flat, terrain::kHeightDeviationTableI.flat);
  EXPECT_EQ(t.cost.height_deviation.cost.max, terrain::kHeightDeviationTableI.max);
  EXPECT_NEAR(t.cost.slope.flat, terrain::kSlopeTableI.flat, 1e-12);
  EXPECT_NEAR(t.cost.slope.max, terrain::kSlopeTableI.max, 1e-12);
  EXPECT_EQ(t.cost.curvature.flat, t0.cost.curvature.flat);
  EXPECT_EQ(t.cost.drop_window, t0.cost.drop_window);
  EXPECT_EQ(t.cost.w_slope, t0.cost.w_slope);
}

TEST(MappingConfig, BadValuesAreInputErrors) {
  for (const char* set :
       {"mapping.sensor.width=0", "mapping.sensor.min_range=2.0", "mapping.occupancy.prob_hit=0.3",
        "mapping.terrain.pca_radius=0", "mapping.terrain.features.slope.max_deg=0.5",
        "mapping.terrain.features.drop.shadow_window=0.1",
        "mapping.terrain.features.drop.shadow_depth=-0.01", "mapping.sensor.model=realsense",
        "mapping.sensor.outlier_fraction=1.5", "mapping.sensor.xtion.edge_dropout=-0.1",
        "mapping.sensor.xtion.grazing_limit_deg=95", "mapping.sensor.xtion.baseline=0",
        "mapping.occupancy.min_hits=0", "mapping.terrain.min_support=-1",
        "mapping.terrain.top_hit_ratio=2"}) {
    Config cfg = Config::load_default();
    cfg.set(set);
    EXPECT_THROW(
        {
          DepthSensorParams::from_config(cfg);
          OccupancyMapParams::from_config(cfg);
          TerrainMapParams::from_config(cfg);
        },
        InputError)
        << set;
  }
}

}  // namespace
}  // namespace quadstep::mapping
