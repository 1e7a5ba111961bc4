#include "quadstep/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include <Eigen/Eigenvalues>

#include <atomic>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "quadstep/core/error.h"
#include "quadstep/core/input_limits.h"

namespace quadstep::sim {

World::World(const terrain::TerrainSpec& terrain, const std::string& robot_xml)
    : terrain_(terrain) {
  route_mujoco_warnings();
  scene_xml_ = assemble_scene(read_input_file(robot_xml), terrain, robot_xml);
  m_ = load_scene(scene_xml_, robot_xml, terrain.name());
  // Height fields: MuJoCo 2.2.2 has no inline elevation data, so copy the samples in.
  for (const auto& hf : terrain.mjcf_hfield_data()) {
    const int id = mj_name2id(m_, mjOBJ_HFIELD, hf.name.c_str());
    if (id < 0 || m_->hfield_nrow[id] * m_->hfield_ncol[id] != static_cast<int>(hf.data.size()))
      throw InputError("terrain '" + terrain.name() + "': height field '" + hf.name +
                       "' does not match its asset");
    std::copy(hf.data.begin(), hf.data.end(), m_->hfield_data + m_->hfield_adr[id]);
  }
  d_ = mj_makeData(m_);

  trunk_body_ = mj_name2id(m_, mjOBJ_BODY, "trunk");
  if (trunk_body_ < 0) throw InputError(robot_xml + ": no body named 'trunk'");
  first_robot_body_ = trunk_body_;
  for (Foot f : kFeet) {
    const std::string n = std::string(foot_name(f)) + "_foot";
    foot_geom_[idx(f)] = mj_name2id(m_, mjOBJ_GEOM, n.c_str());
    if (foot_geom_[idx(f)] < 0) throw InputError(robot_xml + ": no geom named '" + n + "'");
  }
  // Map each joint (LF..RH × HAA, HFE, KFE) to the motor that drives it.
  static constexpr const char* kJoint[3] = {"haa", "hfe", "kfe"};
  for (Foot f : kFeet)
    for (int k = 0; k < 3; ++k) {
      const std::string jn = std::string(foot_name(f)) + "_" + kJoint[k] + "_joint";
      const int jid = mj_name2id(m_, mjOBJ_JOINT, jn.c_str());
      int act = -1;
      for (int a = 0; a < m_->nu; ++a)
        if (m_->actuator_trntype[a] == mjTRN_JOINT && m_->actuator_trnid[2 * a] == jid) act = a;
      if (jid < 0 || act < 0) throw InputError(robot_xml + ": no motor for joint '" + jn + "'");
      actuator_of_joint_[3 * idx(f) + k] = act;
    }
}

World::~World() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void World::reset(const VecJ& q_joints) {
  mj_resetData(m_, d_);
  // Base at the start pose, its roll and pitch aligned with the ground under it (level on the
  // built-in start areas, parallel to the slope when a terrain starts on one).
  const auto& start = terrain_.start();
  Vec3 n = terrain_.normal(start.x, start.y);
  if (!n.allFinite() || n.z() <= 0.1) n = Vec3::UnitZ();
  const Vec3 heading(std::cos(start.yaw), std::sin(start.yaw), 0.0);
  const Vec3 x_axis = (heading - heading.dot(n) * n).normalized();
  Mat3 R;
  R.col(0) = x_axis;
  R.col(1) = n.cross(x_axis);
  R.col(2) = n;
  const Quat quat(R);
  d_->qpos[0] = start.x;
  d_->qpos[1] = start.y;
  d_->qpos[2] = 0.0;
  d_->qpos[3] = quat.w();
  d_->qpos[4] = quat.x();
  d_->qpos[5] = quat.y();
  d_->qpos[6] = quat.z();
  for (int j = 0; j < kNumJoints; ++j) d_->qpos[7 + j] = q_joints[j];
  mj_kinematics(m_, d_);
  // Lift the base so that the lowest foot sphere just touches the terrain under it.
  double lift = -1e9;
  for (Foot f : kFeet) {
    const int g = foot_geom_[idx(f)];
    const double* p = d_->geom_xpos + 3 * g;
    const double ground = terrain_.height(p[0], p[1]);
    if (std::isfinite(ground)) lift = std::max(lift, ground + m_->geom_size[3 * g] - p[2]);
  }
  d_->qpos[2] = (lift > -1e8 ? lift : 0.6) + 1e-4;
  mj_forward(m_, d_);
  cache_foot_contacts();
  mj_step1(m_, d_);
}

// The step is split as MuJoCo recommends for control: after mj_step1 every kinematic quantity
// (and the contact list) belongs to the current state, so the controller and the observers read
// a consistent snapshot; the contact forces solved in mj_step2 are cached before moving on.
void World::step(const VecJ& tau) {
  for (int j = 0; j < kNumJoints; ++j) d_->ctrl[actuator_of_joint_[j]] = tau[j];
  mj_step2(m_, d_);
  cache_foot_contacts();
  mj_step1(m_, d_);
}

Vec3 World::foot_position(Foot f) const {
  const double* p = d_->geom_xpos + 3 * foot_geom_[idx(f)];
  return {p[0], p[1], p[2]};
}

Vec3 World::com_position() const {
  const double* c = d_->subtree_com + 3 * trunk_body_;
  return {c[0], c[1], c[2]};
}

void World::apply_model_error(const ModelError& e) {
  // Every robot body (1.. : 0 is the world; the terrain's geoms belong to it) scaled.
  for (int b = 1; b < m_->nbody; ++b) {
    m_->body_mass[b] *= e.mass_scale;
    for (int k = 0; k < 3; ++k) m_->body_inertia[3 * b + k] *= e.mass_scale;
  }
  if (e.payload_kg > 0.0) {
    // The trunk's inertia about its CoM in the body frame, I = R diag(i) Rᵀ (R from body_iquat),
    // then the payload as a point mass: the parallel-axis terms of both about the new CoM.
    const int t = trunk_body_;
    const double m0 = m_->body_mass[t], mp = e.payload_kg;
    const Vec3 c0(m_->body_ipos[3 * t], m_->body_ipos[3 * t + 1], m_->body_ipos[3 * t + 2]);
    const Vec3 p = c0 + e.payload_offset;
    const Vec3 c = (m0 * c0 + mp * p) / (m0 + mp);
    const double* q = m_->body_iquat + 4 * t;
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    const Vec3 i0(m_->body_inertia[3 * t], m_->body_inertia[3 * t + 1], m_->body_inertia[3 * t + 2]);
    auto point = [](double m, const Vec3& d) {
      return Eigen::Matrix3d(m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
    };
    const Eigen::Matrix3d I = R * i0.asDiagonal() * R.transpose() + point(m0, c0 - c) + point(mp, p - c);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d V = eig.eigenvectors();
    if (V.determinant() < 0) V.col(2) = -V.col(2);
    const Eigen::Quaterniond qn(V);
    m_->body_mass[t] = m0 + mp;
    for (int k = 0; k < 3; ++k) {
      m_->body_ipos[3 * t + k] = c[k];
      m_->body_inertia[3 * t + k] = eig.eigenvalues()[k];
    }
    m_->body_iquat[4 * t] = qn.w();
    m_->body_iquat[4 * t + 1] = qn.x();
    m_->body_iquat[4 * t + 2] = qn.y();
    m_->body_iquat[4 * t + 3] = qn.z();
  }
  // The derived constants (subtree masses, the constant part of the mass matrix).
  mj_setConst(m_, d_);
}

double World::robot_mass() const {
  double m = 0.0;
  for (int b = 1; b < m_->nbody; ++b) m += m_->body_mass[b];
  return m;
}

void World::set_trunk_force(const Vec3& force) {
  for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * trunk_body_ + k] = force[k];
}

control::RobotState World::state() const {
  control::RobotState s;
  s.t = d_->time;
  for (int i = 0; i < kNq; ++i) s.q[i] = d_->qpos[i];
  for (int i = 0; i < kNv; ++i) s.v[i] = d_->qvel[i];
  return s;
}

void World::cache_foot_contacts() {
  FootArray<FootContact>& out = contacts_;
  out = FootArray<FootContact>{};
  FootArray<double> best{};
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    for (Foot f : kFeet) {
      const int g = foot_geom_[idx(f)];
      if (c.geom1 != g && c.geom2 != g) continue;
      mjtNum cf[6];
      mj_contactForce(m_, d_, i, cf);
      // cf is in the contact frame (rows of c.frame: normal, tangent1, tangent2); the normal points
      // from geom1 to geom2, so cf is the force on geom2. Flip it when the foot is geom1.
      const Vec3 n(c.frame[0], c.frame[1], c.frame[2]);
      const Vec3 t1(c.frame[3], c.frame[4], c.frame[5]);
      const Vec3 t2(c.frame[6], c.frame[7], c.frame[8]);
      Vec3 force = cf[0] * n + cf[1] * t1 + cf[2] * t2;
      Vec3 normal = n;
      if (c.geom1 == g) {
        force = -force;
        normal = -normal;
      }
      FootContact& fc = out[idx(f)];
      fc.active = true;
      fc.force += force;
      if (cf[0] > best[idx(f)]) {
        best[idx(f)] = cf[0];
        fc.normal = normal;
        fc.friction = c.friction[0];
        // Velocity of the foot's material point at the contact: v_centre + ω × (p_c − centre).
        mjtNum vel[6];
        mj_objectVelocity(m_, d_, mjOBJ_GEOM, g, vel, 0);
        const Vec3 w(vel[0], vel[1], vel[2]), v(vel[3], vel[4], vel[5]);
        const Vec3 arm =
            Vec3(c.pos[0], c.pos[1], c.pos[2]) -
            Vec3(d_->geom_xpos[3 * g], d_->geom_xpos[3 * g + 1], d_->geom_xpos[3 * g + 2]);
        const Vec3 vc = v + w.cross(arm);
        fc.slip_velocity = vc - vc.dot(normal) * normal;
      }
    }
  }
}

bool World::body_contact() const { return !body_contact_description().empty(); }

std::string World::body_contact_description() const {
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    for (int g : {c.geom1, c.geom2}) {
      const int body = m_->geom_bodyid[g];
      if (body < first_robot_body_) continue;  // a terrain (world) geom
      bool is_foot = false;
      for (Foot f : kFeet) is_foot |= (g == foot_geom_[idx(f)]);
      if (!is_foot) {
        const char* name = mj_id2name(m_, mjOBJ_BODY, body);
        char buf[160];
        std::snprintf(buf, sizeof buf, "%s at (%.3f, %.3f, %.3f)", name ? name : "body", c.pos[0],
                      c.pos[1], c.pos[2]);
        return buf;
      }
    }
  }
  return {};
}

bool World::diverged() const {
  // MuJoCo resets the state itself on a bad qpos/qvel/qacc and only leaves a warning behind.
  for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC})
    if (d_->warning[w].number > 0) return true;
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) return true;
  for (int i = 0; i < m_->nv; ++i)
    if (!std::isfinite(d_->qvel[i])) return true;
  return false;
}

}  // namespace quadstep::sim
