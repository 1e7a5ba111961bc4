#pragma once
// DepthSensor: the paper's RGB-D camera (Asus Xtion) on a pan/tilt unit at the front of the
// trunk, sweeping left/right and up/down at about 1 Hz (Sec. III, Fig. 2). Simulated by casting
// one MuJoCo ray per pixel into the scene (robot geoms excluded by their geom group) and adding
// depth noise; the hits are returned in the world frame through the *estimated* base pose, so
// pose-estimation error shows up in the map as it would on the robot.
#include <mujoco/mujoco.h>

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"

namespace quadstep::mapping {

// A rigid pose in the world frame (the trunk's, as MuJoCo's free joint: position + wxyz quat).
struct Pose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();
};

// Base pose from a generalized position q = [pos, quat wxyz, joints].
Pose base_pose_from_q(const VecQ& q);

// One scan: world-frame points and the (estimated) sensor origin they were seen from.
struct PointCloud {
  Vec3 origin = Vec3::Zero();
  std::vector<Vec3> points;  // capacity = rays; size = hits of the last scan
  double time = 0.0;
};

struct DepthSensorParams {
  // Mount on the trunk (base frame): the front face of HyQ's trunk box (half length 0.5 m).
  Vec3 mount_position{0.5, 0.0, 0.05};
  double tilt = 0.96;             // [rad] centre of the tilt, positive looks down (55°)
  double fov_horizontal = 1.012;  // [rad] 58° (Asus Xtion)
  double fov_vertical = 0.785;    // [rad] 45° (Asus Xtion)
  int width = 160;                // pixels (rays) per row
  int height = 120;               // rows
  double min_range = 0.2;         // [m]
  double max_range = 1.5;         // [m] the authors' octomap_server max_range
  double rate_hz = 20.0;          // scans per second
  // Pan/tilt unit: pan(t) = A_pan sin(2π f_pan t), tilt(t) = tilt + A_tilt cos(2π f_tilt t).
  double pan_amplitude = 0.52;   // [rad] 30°
  double pan_frequency = 1.0;    // [Hz] the paper's 1 Hz sweep
  double tilt_amplitude = 0.17;  // [rad] 10°
  double tilt_frequency = 1.0;   // [Hz]
  // Depth error model (config/mapping.yaml `mapping.sensor.model`, sources there):
  //  - kKinect: axial noise σ(d) = scale (a + b (d - c)²) along the ray (Nguyen et al. 2012
  //    Kinect model, the default of elevation_mapping's KinectSensorProcessor), nothing else;
  //  - kXtion: the Asus Xtion PRO Live of the paper (PrimeSense PS1080, the Kinect's depth
  //    engine): the same axial noise on the depth z (along the optical axis) with Nguyen's
  //    incidence-angle term, quantized in disparity steps (Khoshelham & Elberink 2012), lateral
  //    per-pixel noise (Nguyen 2012), no return at grazing incidence and (with a probability) on
  //    depth discontinuities.
  // Both: a fraction of the returns replaced by a random depth along the ray (outliers).
  // scale 0 = an ideal sensor (exact depths, every return, no outlier).
  enum class Model { kKinect, kXtion };
  Model model = Model::kXtion;
  double noise_scale = 1.0;
  double noise_a = 0.0012, noise_b = 0.0019, noise_c = 0.4;
  // Xtion: depth camera focal length [px, VGA], projector-camera baseline [m], disparity step
  // [px]: depth z = f b / disparity, so one step is Δz = z² step / (f b).
  double focal_px = 570.3, baseline = 0.075, disparity_step_px = 0.125;
  // Xtion: Nguyen's angle term of the axial σ, k / √z · θ² / (π/2 - θ)² [m], θ the incidence.
  double noise_angle_k = 0.0001;
  // Xtion: lateral σ_L = (l0 + l1 θ / (π/2 - θ)) z / f [px → m] (Nguyen 2012).
  double lateral_px = 0.8, lateral_angle_px = 0.035;
  // Xtion: no return beyond this incidence angle (the surface normal from the neighbouring
  // pixels) [rad]; a pixel whose depth differs from a 4-neighbour's by more than
  // edge_jump · depth is on a discontinuity and returns nothing with probability edge_dropout.
  double grazing_limit = 1.309;  // 75°
  double edge_jump = 0.03, edge_dropout = 0.5;
  // Both: share of the returns that are outliers (depth uniform in [min_range, max_range]).
  double outlier_fraction = 0.001;
  uint32_t seed = 1;
  // mj_ray geom-group mask: the robot's geoms are group 2 (models/hyq/hyq.xml).
  std::array<mjtByte, mjNGROUP> geom_groups{1, 1, 0, 1, 1, 1};

  // Reads mapping.sensor.* (throws InputError on a missing or bad value).
  static DepthSensorParams from_config(const Config& cfg);
};

class DepthSensor {
 public:
  explicit DepthSensor(const DepthSensorParams& p);

  int rays() const { return p_.width * p_.height; }
  double period() const { return 1.0 / p_.rate_hz; }
  const DepthSensorParams& params() const { return p_; }

  // Sensor pose in the world at time t for a given base pose (mount + pan/tilt).
  Pose sensor_pose(const Pose& base, double t) const;

  // Casts every ray from the true base pose into the scene (`d` must hold the kinematics of the
  // current state, i.e. after mj_forward/mj_step), keeps hits within [min_range, max_range],
  // adds noise and writes world points through `base_estimate` into `out` (no allocation once
  // `out` has held a scan). Returns the number of points.
  int scan(const mjModel* m, const mjData* d, const Pose& base_true, const Pose& base_estimate,
           double t, PointCloud& out);
  int scan(const mjModel* m, const mjData* d, const Pose& base, double t, PointCloud& out) {
    return scan(m, d, base, base, t, out);
  }

 private:
  // The measured depth of pixel i (true distance `dist` along the ray) under the Xtion model;
  // returns false when the pixel gives no return.
  bool xtion_depth(int i, double dist, Vec3& point_s);
  // The incidence angle at pixel i from the true hits of its 4-neighbours (NaN if unknown) and
  // whether a neighbour's depth jumps (a discontinuity).
  void incidence(int i, double& theta, bool& edge) const;

  DepthSensorParams p_;
  std::vector<Vec3> dirs_;    // unit ray directions in the sensor frame (x forward, z up)
  std::vector<double> dist_;  // per pixel: the true ray distance of the last scan, < 0 no hit
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace quadstep::mapping
