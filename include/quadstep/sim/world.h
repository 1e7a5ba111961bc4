#pragma once
// World: the MuJoCo physics of one scene (the HyQ model with the terrain's geoms spliced into
// it), stepped at the model's timestep (1 kHz). It owns its mjModel/mjData; the controller has
// its own RobotModel, so model errors can be simulated.
#include <mujoco/mujoco.h>

#include <string>

#include "quadstep/control/controller.h"
#include "quadstep/core/types.h"
#include "quadstep/sim/scene.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::sim {

// Per-foot contact as MuJoCo measured it: the summed force the terrain exerts on the foot
// (world frame) and the contact normal of the largest contact.
struct FootContact {
  bool active = false;
  Vec3 force = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  double friction = 0.0;
  // Tangential velocity of the foot's material point at the contact (world frame): zero when the
  // sphere sticks or rolls, non-zero when it slides. (The sphere centre moves while it rolls, so
  // the centre's motion is not slip.)
  Vec3 slip_velocity = Vec3::Zero();
};

class World {
 public:
  // Builds the scene from models/hyq/hyq.xml (or `robot_xml`) and the terrain. Throws InputError.
  World(const terrain::TerrainSpec& terrain, const std::string& robot_xml);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Puts the robot at the terrain's start pose in joint posture `q_joints`, with the lowest
  // foot touching the ground, at rest.
  void reset(const VecJ& q_joints);
  // One physics step with joint torques `tau` (applied to the motor actuators).
  void step(const VecJ& tau);
  // An external force (N, world frame) on the trunk CoM until cleared (zero).
  void set_trunk_force(const Vec3& force);

  // A model error the controller does not know (issue 26 item 5), in the simulated robot only:
  // every body's mass and inertia scaled by mass_scale, then a point payload of payload_kg at
  // payload_offset (trunk frame, from the trunk's CoM) added to the trunk (its mass, CoM and
  // inertia about the new CoM, re-diagonalized). Call before reset(); throws InputError on a
  // non-finite or out-of-range value.
  struct ModelError {
    double mass_scale = 1.0;
    double payload_kg = 0.0;
    Vec3 payload_offset = Vec3::Zero();
  };
  void apply_model_error(const ModelError& e);
  double robot_mass() const;  // the simulated robot's total mass, kg

  control::RobotState state() const;
  double time() const { return d_->time; }
  double timestep() const { return m_->opt.timestep; }
  // Foot contact forces from mj_contactForce (what the terrain does to each foot) in the last step.
  const FootArray<FootContact>& foot_contacts() const { return contacts_; }
  // Foot sphere centres and the whole-robot CoM (world frame) at the current state.
  Vec3 foot_position(Foot f) const;
  Vec3 com_position() const;
  // True if a robot geom other than a foot touches the terrain (trunk or shin on the ground).
  bool body_contact() const;
  // The first such contact, for a report: "<body> at (x, y, z)" (empty if none).
  std::string body_contact_description() const;
  // Whether the state holds NaN/Inf (MuJoCo diverged).
  bool diverged() const;

  mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  const terrain::TerrainSpec& terrain() const { return terrain_; }
  // The assembled scene MJCF (for rendering and debugging).
  const std::string& scene_xml() const { return scene_xml_; }

 private:
  const terrain::TerrainSpec& terrain_;
  std::string scene_xml_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int trunk_body_ = -1;
  FootArray<int> foot_geom_{};
  int first_robot_body_ = 1;
  int actuator_of_joint_[kNumJoints];
  FootArray<FootContact> contacts_;
  void cache_foot_contacts();
};

}  // namespace quadstep::sim
