#include "quadstep/mapping/depth_sensor.h"

#include <cmath>
#include <numbers>

#include "quadstep/core/error.h"

namespace quadstep::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Rotation about +y by `down` (positive turns the forward axis x towards -z) after a pan about +z.
Mat3 pan_tilt(double pan, double down) {
  return (Eigen::AngleAxisd(pan, Vec3::UnitZ()) * Eigen::AngleAxisd(down, Vec3::UnitY()))
      .toRotationMatrix();
}

}  // namespace

Pose base_pose_from_q(const VecQ& q) {
  Pose p;
  p.position = q.head<3>();
  p.orientation = Quat(q[3], q[4], q[5], q[6]).normalized();
  return p;
}

DepthSensorParams DepthSensorParams::from_config(const Config& cfg) {
  DepthSensorParams p;
  const std::string s = "mapping.sensor.";
  const auto mount = cfg.get_list(s + "mount_position", 3);
  p.mount_position = Vec3(mount[0], mount[1], mount[2]);
  p.tilt = cfg.get<double>(s + "tilt_deg") * kDeg;
  p.fov_horizontal = cfg.get_positive(s + "fov_horizontal_deg") * kDeg;
  p.fov_vertical = cfg.get_positive(s + "fov_vertical_deg") * kDeg;
  p.width = cfg.get<int>(s + "width");
  p.height = cfg.get<int>(s + "height");
  p.min_range = cfg.get<double>(s + "min_range");
  p.max_range = cfg.get_positive(s + "max_range");
  p.rate_hz = cfg.get_positive(s + "rate_hz");
  p.pan_amplitude = cfg.get<double>(s + "pan_amplitude_deg") * kDeg;
  p.pan_frequency = cfg.get<double>(s + "pan_frequency_hz");
  p.tilt_amplitude = cfg.get<double>(s + "tilt_amplitude_deg") * kDeg;
  p.tilt_frequency = cfg.get<double>(s + "tilt_frequency_hz");
  p.noise_scale = cfg.get<double>(s + "noise_scale");
  const auto noise = cfg.get_list(s + "noise_abc", 3);
  p.noise_a = noise[0];
  p.noise_b = noise[1];
  p.noise_c = noise[2];
  p.seed = cfg.get<uint32_t>(s + "seed");
  const std::string file = cfg.file_of(s + "width");
  auto bad = [&](const std::string& field, const std::string& why) {
    throw_input_error(file, 0, s + field, why);
  };
  if (p.width < 1 || p.height < 1 || p.width * p.height > 1'000'000)
    bad("width", "width and height must be >= 1 with at most 1e6 rays");
  if (p.fov_horizontal >= std::numbers::pi || p.fov_vertical >= std::numbers::pi)
    bad("fov_horizontal_deg", "a field of view must be below 180°");
  if (p.min_range < 0 || p.min_range >= p.max_range)
    bad("min_range", "must satisfy 0 <= min_range < max_range");
  if (p.noise_scale < 0) bad("noise_scale", "must be >= 0");
  if (p.pan_frequency < 0 || p.tilt_frequency < 0) bad("pan_frequency_hz", "must be >= 0");
  return p;
}

DepthSensor::DepthSensor(const DepthSensorParams& p) : p_(p), rng_(p.seed) {
  // A pinhole camera: pixels uniform in the image plane (tangent of the angle), as an RGB-D
  // sensor samples; the frame is x forward, y left, z up.
  dirs_.reserve(rays());
  const double th = std::tan(p_.fov_horizontal / 2), tv = std::tan(p_.fov_vertical / 2);
  for (int r = 0; r < p_.height; ++r) {
    const double v = p_.height == 1 ? 0.0 : tv * (1.0 - 2.0 * r / (p_.height - 1));
    for (int c = 0; c < p_.width; ++c) {
      const double u = p_.width == 1 ? 0.0 : th * (1.0 - 2.0 * c / (p_.width - 1));
      dirs_.push_back(Vec3(1.0, u, v).normalized());
    }
  }
}

Pose DepthSensor::sensor_pose(const Pose& base, double t) const {
  const double w = 2.0 * std::numbers::pi;
  const double pan = p_.pan_amplitude * std::sin(w * p_.pan_frequency * t);
  const double tilt = p_.tilt + p_.tilt_amplitude * std::cos(w * p_.tilt_frequency * t);
  Pose s;
  s.position = base.position + base.orientation * p_.mount_position;
  s.orientation = Quat(base.orientation.toRotationMatrix() * pan_tilt(pan, tilt));
  return s;
}

int DepthSensor::scan(const mjModel* m, const mjData* d, const Pose& base_true,
                      const Pose& base_estimate, double t, PointCloud& out) {
  const Pose st = sensor_pose(base_true, t);
  const Pose se = sensor_pose(base_estimate, t);
  const Mat3 rt = st.orientation.toRotationMatrix();
  const Mat3 re = se.orientation.toRotationMatrix();
  out.points.resize(dirs_.size());  // no reallocation after the first scan
  out.origin = se.position;
  out.time = t;
  int n = 0;
  mjtNum pnt[3] = {st.position.x(), st.position.y(), st.position.z()};
  for (const Vec3& dir_s : dirs_) {
    const Vec3 dir = rt * dir_s;
    mjtNum vec[3] = {dir.x(), dir.y(), dir.z()};
    int geom = -1;
    // flg_static = 1: the terrain's geoms are static; bodyexclude = -1 (the group mask does it).
    double dist = mj_ray(m, d, pnt, vec, p_.geom_groups.data(), 1, -1, &geom);
    if (dist < 0 || geom < 0 || dist < p_.min_range || dist > p_.max_range) continue;
    if (p_.noise_scale > 0) {
      const double e = dist - p_.noise_c;
      dist += p_.noise_scale * (p_.noise_a + p_.noise_b * e * e) * normal_(rng_);
    }
    // The measurement is a depth along the ray in the sensor frame; the world point follows from
    // the estimated sensor pose.
    out.points[n++] = se.position + re * (dir_s * dist);
  }
  out.points.resize(n);
  return n;
}

}  // namespace quadstep::mapping
