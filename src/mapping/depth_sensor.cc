#include "quadstep/mapping/depth_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  const std::string file = cfg.file_of(s + "width");
  auto bad = [&](const std::string& field, const std::string& why) {
    throw_input_error(file, 0, s + field, why);
  };
  const std::string model = cfg.get<std::string>(s + "model");
  if (model == "kinect")
    p.model = DepthSensorParams::Model::kKinect;
  else if (model == "xtion")
    p.model = DepthSensorParams::Model::kXtion;
  else
    bad("model", "must be xtion or kinect, not '" + model + "'");
  p.noise_scale = cfg.get<double>(s + "noise_scale");
  const auto noise = cfg.get_list(s + "noise_abc", 3);
  p.noise_a = noise[0];
  p.noise_b = noise[1];
  p.noise_c = noise[2];
  p.outlier_fraction = cfg.get<double>(s + "outlier_fraction");
  const std::string x = s + "xtion.";
  p.focal_px = cfg.get_positive(x + "focal_px");
  p.baseline = cfg.get_positive(x + "baseline");
  p.disparity_step_px = cfg.get<double>(x + "disparity_step_px");
  p.noise_angle_k = cfg.get<double>(x + "noise_angle_k");
  p.lateral_px = cfg.get<double>(x + "lateral_px");
  p.lateral_angle_px = cfg.get<double>(x + "lateral_angle_px");
  p.grazing_limit = cfg.get_positive(x + "grazing_limit_deg") * kDeg;
  p.edge_jump = cfg.get_positive(x + "edge_jump");
  p.edge_dropout = cfg.get<double>(x + "edge_dropout");
  p.seed = cfg.get<uint32_t>(s + "seed");
  if (p.width < 1 || p.height < 1 || p.width * p.height > 1'000'000)
    bad("width", "width and height must be >= 1 with at most 1e6 rays");
  if (p.fov_horizontal >= std::numbers::pi || p.fov_vertical >= std::numbers::pi)
    bad("fov_horizontal_deg", "a field of view must be below 180°");
  if (p.min_range < 0 || p.min_range >= p.max_range)
    bad("min_range", "must satisfy 0 <= min_range < max_range");
  if (p.noise_scale < 0) bad("noise_scale", "must be >= 0");
  if (!(p.outlier_fraction >= 0 && p.outlier_fraction <= 1))
    bad("outlier_fraction", "must lie in [0, 1]");
  if (!(p.edge_dropout >= 0 && p.edge_dropout <= 1))
    bad("xtion.edge_dropout", "must lie in [0, 1]");
  if (!(p.grazing_limit <= std::numbers::pi / 2)) bad("xtion.grazing_limit_deg", "must be <= 90°");
  if (p.disparity_step_px < 0 || p.noise_angle_k < 0 || p.lateral_px < 0 || p.lateral_angle_px < 0)
    bad("xtion", "disparity_step_px, noise_angle_k, lateral_px, lateral_angle_px must be >= 0");
  if (p.pan_frequency < 0 || p.tilt_frequency < 0) bad("pan_frequency_hz", "must be >= 0");
  return p;
}

DepthSensor::DepthSensor(const DepthSensorParams& p) : p_(p), rng_(p.seed) {
  // A pinhole camera: pixels uniform in the image plane (tangent of the angle), as an RGB-D
  // sensor samples; the frame is x forward, y left, z up.
  dirs_.reserve(rays());
  dist_.assign(rays(), -1.0);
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
  mjtNum pnt[3] = {st.position.x(), st.position.y(), st.position.z()};
  // 1. The image: every ray from the true pose, its true distance (< 0: no hit). The Xtion model
  // reads the neighbouring pixels (incidence angle, discontinuities), so this pass comes first.
  for (size_t i = 0; i < dirs_.size(); ++i) {
    const Vec3 dir = rt * dirs_[i];
    mjtNum vec[3] = {dir.x(), dir.y(), dir.z()};
    int geom = -1;
    // flg_static = 1: the terrain's geoms are static; bodyexclude = -1 (the group mask does it).
    const double dist = mj_ray(m, d, pnt, vec, p_.geom_groups.data(), 1, -1, &geom);
    dist_[i] = geom < 0 ? -1.0 : dist;
  }
  // 2. The returns within range, through the error model. The measurement is a point in the
  // sensor frame; the world point follows from the estimated sensor pose.
  const bool ideal = p_.noise_scale <= 0;
  int n = 0;
  for (size_t i = 0; i < dirs_.size(); ++i) {
    double dist = dist_[i];
    if (dist < 0 || dist < p_.min_range || dist > p_.max_range) continue;
    const Vec3& dir_s = dirs_[i];
    Vec3 ps;
    if (ideal) {
      ps = dir_s * dist;
    } else if (p_.model == DepthSensorParams::Model::kXtion) {
      if (!xtion_depth(static_cast<int>(i), dist, ps)) continue;
    } else if (p_.outlier_fraction > 0 && uniform_(rng_) < p_.outlier_fraction) {
      ps = dir_s * (p_.min_range + (p_.max_range - p_.min_range) * uniform_(rng_));
    } else {
      // Kinect model: σ(d) on the distance along the ray.
      const double e = dist - p_.noise_c;
      dist += p_.noise_scale * (p_.noise_a + p_.noise_b * e * e) * normal_(rng_);
      ps = dir_s * dist;
    }
    out.points[n++] = se.position + re * ps;
  }
  out.points.resize(n);
  return n;
}

void DepthSensor::incidence(int i, double& theta, bool& edge) const {
  // The true hits of the pixel and its 4-neighbours in the sensor frame; a neighbour whose
  // distance jumps by more than edge_jump of this one lies across a discontinuity: it marks the
  // edge and is left out of the tangents (one-sided differences, as an integral-image normal).
  const int w = p_.width, h = p_.height, r = i / w, c = i % w;
  const double di = dist_[i];
  const Vec3 pi = dirs_[i] * di;
  edge = false;
  auto usable = [&](int j) {
    const double dj = dist_[j];
    if (dj < 0) return false;
    if (std::abs(dj - di) > p_.edge_jump * di) {
      edge = true;
      return false;
    }
    return true;
  };
  auto tangent = [&](int lo, int hi, bool has_lo, bool has_hi, Vec3& t) {
    const bool a = has_lo && usable(lo), b = has_hi && usable(hi);
    if (a && b)
      t = dirs_[hi] * dist_[hi] - dirs_[lo] * dist_[lo];
    else if (b)
      t = dirs_[hi] * dist_[hi] - pi;
    else if (a)
      t = pi - dirs_[lo] * dist_[lo];
    return a || b;
  };
  Vec3 tu, tv;
  const bool hu = tangent(i - 1, i + 1, c > 0, c + 1 < w, tu);
  const bool hv = tangent(i - w, i + w, r > 0, r + 1 < h, tv);
  theta = std::numeric_limits<double>::quiet_NaN();
  if (!hu || !hv) return;
  const Vec3 nrm = tu.cross(tv);
  const double len = nrm.norm();
  if (len < 1e-12) return;
  theta = std::acos(std::min(1.0, std::abs(nrm.dot(dirs_[i])) / len));
}

bool DepthSensor::xtion_depth(int i, double dist, Vec3& ps) {
  const Vec3& dir = dirs_[i];
  double theta = 0.0;
  bool edge = false;
  incidence(i, theta, edge);
  // Missing returns: on a discontinuity (with a probability) and at grazing incidence.
  if (edge && p_.edge_dropout > 0 && uniform_(rng_) < p_.edge_dropout) return false;
  if (theta > p_.grazing_limit) return false;
  // Outliers: a depth anywhere along the ray.
  if (p_.outlier_fraction > 0 && uniform_(rng_) < p_.outlier_fraction) {
    ps = dir * (p_.min_range + (p_.max_range - p_.min_range) * uniform_(rng_));
    return true;
  }
  // Axial noise on the depth z (along the optical axis): Nguyen's σ_z(z, θ) = a + b (z - c)²
  // + k / √z · θ² / (π/2 - θ)² (θ unknown: taken as 0).
  const double th = std::isfinite(theta) ? theta : 0.0;
  const double g = th / (std::numbers::pi / 2 - th);
  double z = dist * dir.x();
  const double e = z - p_.noise_c;
  const double sigma = p_.noise_a + p_.noise_b * e * e + p_.noise_angle_k / std::sqrt(z) * g * g;
  z += p_.noise_scale * sigma * normal_(rng_);
  // Disparity quantization: z = f b / disparity, the disparity in steps of disparity_step_px.
  const double fb = p_.focal_px * p_.baseline;
  if (p_.disparity_step_px > 0 && z > 0) {
    const double steps = std::max(1.0, std::round(fb / z / p_.disparity_step_px));
    z = fb / (steps * p_.disparity_step_px);
  }
  if (!(z > 0)) return false;
  // Lateral noise: the pixel's image coordinates (u, v) = (y, z) / x jitter by σ_L / f.
  const double sl = p_.noise_scale * (p_.lateral_px + p_.lateral_angle_px * g) / p_.focal_px;
  const double u = dir.y() / dir.x() + sl * normal_(rng_);
  const double v = dir.z() / dir.x() + sl * normal_(rng_);
  ps = Vec3(z, u * z, v * z);
  return true;
}

}  // namespace quadstep::mapping
