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
  // Axial depth noise σ(d) = scale (a + b (d - c)²) (Nguyen et al. 2012 Kinect model, the
  // default of elevation_mapping's KinectSensorProcessor). scale 0 = exact depths.
  double noise_scale = 1.0;
  double noise_a = 0.0012, noise_b = 0.0019, noise_c = 0.4;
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
  DepthSensorParams p_;
  std::vector<Vec3> dirs_;  // unit ray directions in the sensor frame (x forward, z up)
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace quadstep::mapping
