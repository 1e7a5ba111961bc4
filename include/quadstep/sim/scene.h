#pragma once
// The simulated scene: the robot's MJCF and the terrain's geoms assembled as parsed XML, and the
// MuJoCo model loaded from it. Apart from World so that the fuzz target fuzz/fuzz_mjcf.cc links
// it alone (the terrain and the core, no controller).
#include <mujoco/mujoco.h>

#include <string>

#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::sim {

// The scene: the robot MJCF text parsed as XML (tinyxml2), the terrain's geoms inserted first
// into the root's <worldbody> element and its assets into the root's <asset> (one is made before
// the worldbody if there is none); comments, attributes and anything else of the robot's are kept.
// Throws InputError naming `origin` (the robot file) if the text is not an MJCF with a
// <mujoco> root and a <worldbody>. Exposed for tests.
std::string assemble_scene(const std::string& robot_xml_text, const terrain::TerrainSpec& terrain,
                           const std::string& origin = "robot MJCF");
// MuJoCo's warnings (and the simulation's, e.g. an unstable QACC) as one line each on stderr,
// "quadstep: MuJoCo warning: ...", instead of MuJoCo's default, which also appends them to
// MUJOCO_LOG.TXT in the working directory. Installed once; World does it on construction.
void route_mujoco_warnings();
// Warnings routed so far (tests).
long mujoco_warnings();

// The MuJoCo model of an assembled scene, loaded from memory (MuJoCo's VFS) under a name beside
// `robot_xml`, so relative file references of the model resolve from the robot's folder. The
// caller owns the model (mj_deleteModel). Throws InputError "ROBOT + terrain 'NAME': MuJoCo: ...".
mjModel* load_scene(const std::string& scene_xml, const std::string& robot_xml,
                    const std::string& terrain_name);

}  // namespace quadstep::sim
