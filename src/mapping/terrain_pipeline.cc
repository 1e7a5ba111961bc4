#include "quadstep/mapping/terrain_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "quadstep/core/error.h"

namespace quadstep::mapping {

TerrainMapParams terrain_map_params(const Config& cfg, const terrain::TerrainSpec& course) {
  TerrainMapParams p = TerrainMapParams::from_config(cfg);
  if (!cfg.has("mapping.terrain.features.height_deviation.min_allowed_height") &&
      course.min_allowed_height())
    p.cost.height_deviation.min_allowed_height = *course.min_allowed_height();
  return p;
}

TerrainPipelineParams TerrainPipelineParams::from_config(const Config& cfg,
                                                         const terrain::TerrainSpec* course) {
  TerrainPipelineParams p;
  p.sensor = DepthSensorParams::from_config(cfg);
  p.occupancy = OccupancyMapParams::from_config(cfg);
  p.terrain = course ? terrain_map_params(cfg, *course) : TerrainMapParams::from_config(cfg);
  p.scan_period = cfg.get_positive("mapping.loop.scan_period");
  p.start_scan_time = cfg.get<double>("mapping.loop.start_scan_time");
  p.start_floor = cfg.get<bool>("mapping.loop.start_floor");
  p.start_floor_margin = cfg.get<double>("mapping.loop.start_floor_margin");
  p.start_floor_ahead = cfg.get<double>("mapping.loop.start_floor_ahead");
  p.unknown_margin = cfg.get<double>("mapping.loop.unknown_margin");
  if (!(p.unknown_margin >= 0.0 && p.unknown_margin <= 0.5))
    throw_input_error(cfg.file_of("mapping.loop"), 0, "mapping.loop.unknown_margin",
                      "must be in [0, 0.5] m");
  if (!(p.start_floor_margin >= 0.0 && p.start_floor_margin <= 1.0))
    throw_input_error(cfg.file_of("mapping.loop"), 0, "mapping.loop.start_floor_margin",
                      "must be in [0, 1] m");
  if (!(p.start_floor_ahead >= 0.0 && p.start_floor_ahead <= 1.0))
    throw_input_error(cfg.file_of("mapping.loop"), 0, "mapping.loop.start_floor_ahead",
                      "must be in [0, 1] m");
  if (!(p.start_scan_time >= 0.0 && p.start_scan_time <= 60.0))
    throw_input_error(cfg.file_of("mapping.loop"), 0, "mapping.loop.start_scan_time",
                      "must be in [0, 60] s");
  return p;
}

TerrainPipeline::TerrainPipeline(const TerrainPipelineParams& p)
    : p_(p),
      sensor_(p.sensor),
      occ_(p.occupancy),
      map_(p.terrain),
      planning_(map_, p.unknown_margin) {
  cloud_.points.reserve(static_cast<size_t>(sensor_.rays()));
}

int TerrainPipeline::scan(const mjModel* m, const mjData* d, const Pose& base_true,
                          const Pose& base_estimate, double t) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = sensor_.scan(m, d, base_true, base_estimate, t, cloud_);
  Vec3 shift = Vec3::Zero();
  if (correction_) {
    const auto c0 = std::chrono::steady_clock::now();
    shift = correction_(cloud_, base_estimate);
    if (shift.allFinite() && shift.squaredNorm() > 0.0) {
      for (Vec3& p : cloud_.points) p += shift;
      cloud_.origin += shift;
    }
    last_correction_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
    max_correction_ms_ = std::max(max_correction_ms_, last_correction_ms_);
  }
  occ_.insert(cloud_);
  // The area of interest follows the robot (as the robot knows it: the estimate).
  map_.move_to(base_estimate.position.x() + shift.x(), base_estimate.position.y() + shift.y());
  map_.update(occ_);
  last_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  max_ms_ = std::max(max_ms_, last_ms_);
  total_ms_ += last_ms_;
  ++scans_;
  points_ += n;
  return n;
}

bool TerrainPipeline::maybe_scan(const mjModel* m, const mjData* d, const Pose& base_true,
                                 const Pose& base_estimate, double t) {
  if (next_scan_ >= 0.0 && t + 1e-9 < next_scan_) return false;
  scan(m, d, base_true, base_estimate, t);
  // On the schedule, not from the last scan, so the rate does not drift with the tick rate.
  next_scan_ = next_scan_ < 0.0 ? t + p_.scan_period : next_scan_ + p_.scan_period;
  if (next_scan_ <= t) next_scan_ = t + p_.scan_period;
  return true;
}

int TerrainPipeline::scan_standing(const mjModel* m, const mjData* d, const Pose& base, double t0,
                                   double duration) {
  const int n = static_cast<int>(std::floor(duration / sensor_.period() + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) scan(m, d, base, base, t0 + k * sensor_.period());
  return n;
}

int TerrainPipeline::initialize_floor(const FootArray<Vec3>& contacts, const Pose& base) {
  // Least-squares plane z = a + b x + c y through the contacts.
  Eigen::Matrix<double, kNumLegs, 3> A;
  Eigen::Matrix<double, kNumLegs, 1> z;
  for (int i = 0; i < kNumLegs; ++i) {
    A.row(i) << 1.0, contacts[i].x(), contacts[i].y();
    z[i] = contacts[i].z();
  }
  const Vec3 plane = A.colPivHouseholderQr().solve(z);
  // The feet's rectangle in the base's yaw frame, grown by the margin.
  const Vec3 fwd = base.orientation * Vec3::UnitX();
  const double yaw = std::atan2(fwd.y(), fwd.x());
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec2 o = base.position.head<2>();
  Vec2 lo = Vec2::Constant(1e9), hi = Vec2::Constant(-1e9);
  for (const Vec3& f : contacts) {
    const Vec2 w = f.head<2>() - o;
    const Vec2 h(c * w.x() + s * w.y(), -s * w.x() + c * w.y());
    lo = lo.cwiseMin(h);
    hi = hi.cwiseMax(h);
  }
  lo.array() -= p_.start_floor_margin;
  hi.array() += p_.start_floor_margin;
  hi.x() += p_.start_floor_ahead;  // under the trunk's front, ahead of the front feet
  const double step = 0.5 * occ_.resolution();
  cloud_.points.clear();
  cloud_.origin = base.position;
  cloud_.time = 0.0;
  for (double u = lo.x(); u <= hi.x() + 1e-9; u += step)
    for (double v = lo.y(); v <= hi.y() + 1e-9; v += step) {
      const double x = o.x() + c * u - s * v, y = o.y() + s * u + c * v;
      cloud_.points.emplace_back(x, y, plane[0] + plane[1] * x + plane[2] * y);
    }
  // As often as a voxel must be hit to count (occupancy.min_hits): the floor is known, not an
  // isolated return.
  for (int k = 0; k < occ_.params().min_hits; ++k) occ_.insert(cloud_);
  map_.move_to(base.position.x(), base.position.y());
  map_.update(occ_);
  return static_cast<int>(cloud_.points.size());
}

}  // namespace quadstep::mapping
