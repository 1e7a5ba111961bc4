// libFuzzer target: the scene assembly (sim::assemble_scene) and its load into MuJoCo
// (sim::load_scene), as World builds every simulation: the input is the robot's MJCF text (what
// sim.robot_model names), the terrain the built-in stepping stones (boxes) or, when the first
// byte is odd, the 15-degree ramp (a ramp geom). The robot file's name is the real
// model's, so relative references resolve as they do for it.
// Seeds: models/hyq/hyq.xml and fuzz/corpus/mjcf/ (small valid and broken models).
#include <mujoco/mujoco.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "quadstep/core/paths.h"
#include "quadstep/sim/scene.h"
#include "quadstep/terrain/terrain_spec.h"

namespace {
const quadstep::terrain::TerrainSpec* g_terrain[2] = {nullptr, nullptr};
std::string g_robot_path;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  static const auto stones = quadstep::terrain::TerrainSpec::load("stepping_stones");
  static const auto ramps = quadstep::terrain::TerrainSpec::load("ramp15");
  g_terrain[0] = &stones;
  g_terrain[1] = &ramps;
  g_robot_path = quadstep::data_path("models/hyq/hyq.xml").string();
  quadstep::sim::route_mujoco_warnings();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& terrain = *g_terrain[data[0] & 1];
  const std::string robot(reinterpret_cast<const char*>(data + 1), size - 1);
  quadstep::fuzz::expect_input_errors_only([&] {
    const std::string scene = quadstep::sim::assemble_scene(robot, terrain, g_robot_path);
    mjModel* m = quadstep::sim::load_scene(scene, g_robot_path, terrain.name());
    mj_deleteModel(m);
  });
  return 0;
}
