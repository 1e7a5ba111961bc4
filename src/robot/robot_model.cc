#include "quadstep/robot/robot_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "quadstep/core/error.h"

namespace quadstep::robot {
namespace {

constexpr std::array<const char*, 3> kJointSuffix = {"haa", "hfe", "kfe"};

// Fact-sheet standing posture (ERD SRDF "standing"), used when the MJCF has no "stand" key.
constexpr double kStandHaa = -0.2, kStandHfe = 0.75, kStandKfe = -1.5;

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

int require_id(const mjModel* m, const std::string& file, mjtObj type, const std::string& name,
               const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw_input_error(file, 0, name, std::string("missing ") + what);
  return id;
}

}  // namespace

RobotModel::RobotModel(const std::string& mjcf_path, double trunk_mass_scale) {
  if (!(trunk_mass_scale > 0.0) || !std::isfinite(trunk_mass_scale)) {
    throw_input_error(mjcf_path, 0, "trunk_mass_scale", "must be positive and finite");
  }
  char err[1024] = "";
  m_ = mj_loadXML(mjcf_path.c_str(), nullptr, err, sizeof(err));
  if (m_ == nullptr) throw_input_error(mjcf_path, 0, "mjcf", err[0] ? err : "cannot load");
  // The destructor does not run for a half-built object: free the model and data on a throw.
  try {
    if (m_->nq != kNq || m_->nv != kNv || m_->nu != kNumJoints) {
      throw_input_error(mjcf_path, 0, "mjcf",
                        "expected a floating-base quadruped with nq 19, nv 18, nu 12; got nq " +
                            std::to_string(m_->nq) + ", nv " + std::to_string(m_->nv) + ", nu " +
                            std::to_string(m_->nu));
    }
    d_ = mj_makeData(m_);
    d_leg_ = mj_makeData(m_);

    // The trunk carries the free joint and is the root of the robot's subtree.
    trunk_body_ = require_id(m_, mjcf_path, mjOBJ_BODY, "trunk", "body");
    if (m_->body_jntnum[trunk_body_] != 1 ||
        m_->jnt_type[m_->body_jntadr[trunk_body_]] != mjJNT_FREE ||
        m_->jnt_qposadr[m_->body_jntadr[trunk_body_]] != 0) {
      throw_input_error(mjcf_path, 0, "trunk", "needs a free joint first in qpos");
    }

    // Model-error experiments scale the trunk's mass and, with it, its inertia (same density);
    // mj_setConst refreshes the derived constants (subtree masses, invweights).
    if (trunk_mass_scale != 1.0) {
      m_->body_mass[trunk_body_] *= trunk_mass_scale;
      for (int k = 0; k < 3; ++k) m_->body_inertia[3 * trunk_body_ + k] *= trunk_mass_scale;
      mj_setConst(m_, d_);
    }

    // Joints, actuators and feet by name; their addresses must follow the documented order
    // (joint 3*leg + k at qpos 7 + 3*leg + k, dof 6 + 3*leg + k, actuator 3*leg + k).
    for (Foot f : kFeet) {
      const int l = idx(f);
      const std::string leg(foot_name(f));
      for (int k = 0; k < 3; ++k) {
        const int i = 3 * l + k;
        const std::string jname = leg + "_" + kJointSuffix[k] + "_joint";
        const int j = require_id(m_, mjcf_path, mjOBJ_JOINT, jname, "joint");
        if (m_->jnt_qposadr[j] != 7 + i || m_->jnt_dofadr[j] != 6 + i ||
            m_->jnt_type[j] != mjJNT_HINGE || !m_->jnt_limited[j]) {
          throw_input_error(mjcf_path, 0, jname, "must be a limited hinge in LF,RF,LH,RH order");
        }
        q_min_[i] = m_->jnt_range[2 * j];
        q_max_[i] = m_->jnt_range[2 * j + 1];
        const std::string aname = leg + "_" + kJointSuffix[k];
        const int a = require_id(m_, mjcf_path, mjOBJ_ACTUATOR, aname, "actuator");
        if (a != i || m_->actuator_trntype[a] != mjTRN_JOINT || m_->actuator_trnid[2 * a] != j ||
            !m_->actuator_ctrllimited[a]) {
          throw_input_error(mjcf_path, 0, aname,
                            "must be a ctrl-limited joint actuator on " + jname + " in order");
        }
        // Torque limit = control limit times gear (motor actuators: force = gear * ctrl).
        const double c = std::min(std::abs(m_->actuator_ctrlrange[2 * a]),
                                  std::abs(m_->actuator_ctrlrange[2 * a + 1]));
        tau_max_[i] = c * std::abs(m_->actuator_gear[6 * a]);
      }
      foot_site_[l] = require_id(m_, mjcf_path, mjOBJ_SITE, leg + "_foot", "site");
      foot_body_[l] = m_->site_bodyid[foot_site_[l]];
      const int geom = require_id(m_, mjcf_path, mjOBJ_GEOM, leg + "_foot", "geom");
      if (m_->geom_type[geom] != mjGEOM_SPHERE) {
        throw_input_error(mjcf_path, 0, leg + "_foot", "foot geom must be a sphere");
      }
      foot_radius_ = m_->geom_size[3 * geom];
    }

    // MuJoCo has no joint velocity limit: the MJCF records it as a custom numeric.
    const int vel_id = mj_name2id(m_, mjOBJ_NUMERIC, "joint_velocity_limit");
    const double qd_max = (vel_id >= 0 && m_->numeric_size[vel_id] >= 1)
                              ? m_->numeric_data[m_->numeric_adr[vel_id]]
                              : kDefaultVelocityLimit;
    qd_max_.setConstant(qd_max);
    total_mass_ = mj_getTotalmass(m_);

    // Default posture: the "stand" keyframe if present, otherwise the fact-sheet values.
    const int key = mj_name2id(m_, mjOBJ_KEY, "stand");
    if (key >= 0) {
      for (int i = 0; i < kNumJoints; ++i) q_default_[i] = m_->key_qpos[key * m_->nq + 7 + i];
    } else {
      for (Foot f : kFeet) {
        const double front = is_front(f) ? 1.0 : -1.0;
        q_default_.segment<3>(3 * idx(f)) << kStandHaa, front * kStandHfe, front * kStandKfe;
      }
    }

    // Leg geometry for the analytic leg kinematics, read off the kinematic tree.
    for (Foot f : kFeet) {
      const int l = idx(f);
      const int lower = foot_body_[l];
      const int upper = m_->body_parentid[lower];
      const int hip = m_->body_parentid[upper];
      if (m_->body_parentid[hip] != trunk_body_) {
        throw_input_error(mjcf_path, 0, std::string(foot_name(f)) + "_foot",
                          "foot must sit on the third body below the trunk");
      }
      haa_origin_[l] = Vec3(m_->body_pos + 3 * hip);
      side_sign_[l] = haa_origin_[l].y() >= 0 ? 1.0 : -1.0;
      knee_sign_[l] = (q_min_[3 * l + 2] + q_max_[3 * l + 2]) >= 0 ? 1.0 : -1.0;
      if (l == 0) {
        l_hip_ = m_->body_pos[3 * upper];
        l_thigh_ = m_->body_pos[3 * lower];
        l_shin_ = m_->site_pos[3 * foot_site_[l]];
      }
    }

    // Base-frame FK with MuJoCo at the default posture (identity base pose) gives the stance
    // frame and the standing height; a second posture checks that the analytic leg FK matches
    // the model (it assumes HyQ's joint layout).
    auto mj_feet_in_base = [&](const VecJ& qj, FootArray<Vec3>& out) {
      mju_zero(d_leg_->qpos, m_->nq);
      d_leg_->qpos[3] = 1.0;
      for (int i = 0; i < kNumJoints; ++i) d_leg_->qpos[7 + i] = qj[i];
      mj_kinematics(m_, d_leg_);
      for (Foot f : kFeet) out[idx(f)] = Vec3(d_leg_->site_xpos + 3 * foot_site_[idx(f)]);
    };
    mj_feet_in_base(q_default_, default_foot_base_);
    double min_z = 0;
    for (const Vec3& p : default_foot_base_) min_z = std::min(min_z, p.z());
    default_base_height_ = -min_z + foot_radius_;
    VecJ q_check = 0.5 * (q_min_ + q_max_) + 0.1 * (q_max_ - q_min_);
    FootArray<Vec3> check_feet;
    mj_feet_in_base(q_check, check_feet);
    for (Foot f : kFeet) {
      const double e1 =
          (leg_fk(f, q_default_.segment<3>(3 * idx(f))) - default_foot_base_[idx(f)]).norm();
      const double e2 = (leg_fk(f, q_check.segment<3>(3 * idx(f))) - check_feet[idx(f)]).norm();
      if (e1 > 1e-9 || e2 > 1e-9) {
        throw_input_error(mjcf_path, 0, std::string(foot_name(f)) + "_foot",
                          "leg kinematics do not match the HyQ joint layout of the analytic IK");
      }
    }

    update(VecQ(Eigen::Map<const VecQ>(key >= 0 ? m_->key_qpos + key * m_->nq : m_->qpos0)),
           VecV::Zero());
  } catch (...) {
    if (d_leg_) mj_deleteData(d_leg_);
    if (d_) mj_deleteData(d_);
    mj_deleteModel(m_);
    throw;
  }
}

RobotModel::~RobotModel() {
  mj_deleteData(d_leg_);
  mj_deleteData(d_);
  mj_deleteModel(m_);
}

void RobotModel::update(const VecQ& q, const VecV& v) {
  mju_copy(d_->qpos, q.data(), kNq);
  mju_copy(d_->qvel, v.data(), kNv);
  mju_zero(d_->qacc, kNv);

  // Positions, CoM frames and the joint-space inertia M(q) of eq. (15). mj_fullM writes the
  // symmetric dense matrix, so row-major and column-major storage coincide.
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
  mj_crb(m_, d_);
  mj_fullM(m_, M_.data(), d_->qM);

  // Bias h(q, v) of eq. (15): RNE with zero acceleration (Coriolis, centrifugal, gravity).
  // Joint damping (passive, 0.1 N m s/rad) is not part of h.
  mj_comVel(m_, d_);
  mj_rne(m_, d_, 0, h_.data());

  // J̇ v: body accelerations at q̈ = 0. MuJoCo's cacc starts from the world "accelerating"
  // at -gravity, so the site acceleration is J̇ v - g; add g back.
  mj_rnePostConstraint(m_, d_);
  const Vec3 g(m_->opt.gravity);
  mjtNum acc[6];

  // Feet: position, Jacobian (row-major into column-major, fixed size: no allocation),
  // velocity and J̇ v.
  for (int l = 0; l < kNumLegs; ++l) {
    const int site = foot_site_[l];
    foot_pos_[l] = Vec3(d_->site_xpos + 3 * site);
    foot_rot_[l] = Eigen::Map<const RowMat3>(d_->xmat + 9 * foot_body_[l]);
    mj_jacSite(m_, d_, jac_rm_.data(), nullptr, site);
    foot_jac_[l] = jac_rm_;
    foot_vel_[l].noalias() = foot_jac_[l] * v;
    mj_objectAcceleration(m_, d_, mjOBJ_SITE, site, acc, 0);
    foot_dJdq_[l] = Vec3(acc + 3) + g;
  }

  // Base pose.
  base_pos_ = Vec3(d_->xpos + 3 * trunk_body_);
  base_rot_ = Eigen::Map<const RowMat3>(d_->xmat + 9 * trunk_body_);

  // CoM of the whole robot (the trunk is the subtree root) and its Jacobian.
  com_pos_ = Vec3(d_->subtree_com + 3 * trunk_body_);
  mj_jacSubtreeCom(m_, d_, jac_rm_.data(), trunk_body_);
  com_jac_ = jac_rm_;
  com_vel_.noalias() = com_jac_ * v;

  // Centroidal rotational inertia I_rc of eq. (18): each body's inertia rotated to the world
  // frame plus its parallel-axis term about the robot CoM.
  centroidal_inertia_.setZero();
  for (int b = 1; b < m_->nbody; ++b) {
    const double mass = m_->body_mass[b];
    const Eigen::Map<const RowMat3> R(d_->ximat + 9 * b);
    const Vec3 diag(m_->body_inertia + 3 * b);
    const Vec3 r = Vec3(d_->xipos + 3 * b) - com_pos_;
    centroidal_inertia_.noalias() += R * diag.asDiagonal() * R.transpose();
    centroidal_inertia_ += mass * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  }
}

// Analytic leg FK in the base frame. With X = l_hip + l_thigh cos(q2) + l_shin cos(q2 + q3)
// and Z = l_thigh sin(q2) + l_shin sin(q2 + q3) (the leg's sagittal plane), the HAA frames of
// the HyQ URDF (axis along -x on the left, +x on the right) give
// p = o + (-Z, -side X sin(q1), -X cos(q1)).
Vec3 RobotModel::leg_fk(Foot f, const Vec3& q_leg) const {
  const int l = idx(f);
  const double s1 = std::sin(q_leg[0]), c1 = std::cos(q_leg[0]);
  const double x = l_hip_ + l_thigh_ * std::cos(q_leg[1]) + l_shin_ * std::cos(q_leg[1] + q_leg[2]);
  const double z = l_thigh_ * std::sin(q_leg[1]) + l_shin_ * std::sin(q_leg[1] + q_leg[2]);
  return haa_origin_[l] + Vec3(-z, -side_sign_[l] * x * s1, -x * c1);
}

Vec3 RobotModel::hip_in_base(Foot f, const Vec3& q_leg) const {
  const int l = idx(f);
  return haa_origin_[l] +
         Vec3(0.0, -side_sign_[l] * l_hip_ * std::sin(q_leg[0]), -l_hip_ * std::cos(q_leg[0]));
}

Vec3 RobotModel::knee_in_base(Foot f, const Vec3& q_leg) const {
  const int l = idx(f);
  const double s1 = std::sin(q_leg[0]), c1 = std::cos(q_leg[0]);
  const double x = l_hip_ + l_thigh_ * std::cos(q_leg[1]);
  const double z = l_thigh_ * std::sin(q_leg[1]);
  return haa_origin_[l] + Vec3(-z, -side_sign_[l] * x * s1, -x * c1);
}

// Derivatives of leg_fk.
Mat3 RobotModel::leg_jacobian(Foot f, const Vec3& q_leg) const {
  const int l = idx(f);
  const double sd = side_sign_[l];
  const double s1 = std::sin(q_leg[0]), c1 = std::cos(q_leg[0]);
  const double s2 = std::sin(q_leg[1]), c2 = std::cos(q_leg[1]);
  const double s23 = std::sin(q_leg[1] + q_leg[2]), c23 = std::cos(q_leg[1] + q_leg[2]);
  const double x = l_hip_ + l_thigh_ * c2 + l_shin_ * c23;
  const double dx2 = -l_thigh_ * s2 - l_shin_ * s23, dx3 = -l_shin_ * s23;
  const double dz2 = l_thigh_ * c2 + l_shin_ * c23, dz3 = l_shin_ * c23;
  Mat3 J;
  J << 0.0, -dz2, -dz3,                              //
      -sd * x * c1, -sd * s1 * dx2, -sd * s1 * dx3,  //
      x * s1, -c1 * dx2, -c1 * dx3;
  return J;
}

// Closed-form IK: HAA from the foot's direction in the y-z plane, then the planar two-link
// thigh/shin problem with the knee bent the way the KFE range allows (front backward, hind
// forward). The closed form needs no initial guess; q_leg's input is ignored.
bool RobotModel::leg_ik(Foot f, const Vec3& foot_in_base, Vec3& q_leg) const {
  const int l = idx(f);
  const Vec3 d = foot_in_base - haa_origin_[l];
  const double x = std::hypot(d.y(), d.z());
  const double q1 = std::atan2(-side_sign_[l] * d.y(), -d.z());
  const double u = x - l_hip_, w = -d.x();
  const double r2 = u * u + w * w;
  const double c3 = (r2 - l_thigh_ * l_thigh_ - l_shin_ * l_shin_) / (2.0 * l_thigh_ * l_shin_);
  bool ok = c3 >= -1.0 && c3 <= 1.0;
  const double q3 = knee_sign_[l] * std::acos(std::clamp(c3, -1.0, 1.0));
  const double q2 =
      std::atan2(w, u) - std::atan2(l_shin_ * std::sin(q3), l_thigh_ + l_shin_ * std::cos(q3));
  q_leg << q1, q2, q3;
  // Off the joint ranges: report failure and return the solution clamped to them.
  for (int k = 0; k < 3; ++k) {
    const double lo = q_min_[3 * l + k], hi = q_max_[3 * l + k];
    if (q_leg[k] < lo || q_leg[k] > hi) {
      ok = false;
      q_leg[k] = std::clamp(q_leg[k], lo, hi);
    }
  }
  return ok;
}

}  // namespace quadstep::robot
