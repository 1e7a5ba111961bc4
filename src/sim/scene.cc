#include "quadstep/sim/scene.h"

#include <tinyxml2.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "quadstep/core/error.h"

namespace quadstep::sim {

std::string assemble_scene(const std::string& robot, const terrain::TerrainSpec& terrain,
                           const std::string& origin) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(robot.c_str(), robot.size()) != tinyxml2::XML_SUCCESS)
    throw_input_error(origin, doc.ErrorLineNum(), "",
                      std::string("not valid XML: ") + doc.ErrorStr());
  tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "mujoco") != 0)
    throw_input_error(origin, 0, "", "the root element is not <mujoco>");
  tinyxml2::XMLElement* world = root->FirstChildElement("worldbody");
  if (!world) throw_input_error(origin, 0, "", "no <worldbody> to add the terrain to");
  // The terrain's MJCF fragments, parsed the same way (they are ours: an error here is a bug).
  auto parse_fragment = [](tinyxml2::XMLDocument& frag, const std::string& text) {
    const std::string wrapped = "<fragment>" + text + "</fragment>";
    if (frag.Parse(wrapped.c_str(), wrapped.size()) != tinyxml2::XML_SUCCESS)
      throw std::logic_error(std::string("terrain MJCF is not valid XML: ") + frag.ErrorStr());
    return frag.RootElement();
  };
  // Terrain geoms first in the worldbody, in their order.
  tinyxml2::XMLDocument geoms;
  tinyxml2::XMLNode* after = nullptr;
  for (const tinyxml2::XMLNode* n = parse_fragment(geoms, terrain.mjcf_worldbody())->FirstChild();
       n; n = n->NextSibling()) {
    tinyxml2::XMLNode* copy = n->DeepClone(&doc);
    after = after ? world->InsertAfterChild(after, copy) : world->InsertFirstChild(copy);
  }
  // Assets into the robot's <asset> (or a new one before the worldbody).
  const std::string assets_text = terrain.mjcf_assets();
  if (!assets_text.empty()) {
    tinyxml2::XMLElement* asset = root->FirstChildElement("asset");
    if (!asset) {
      asset = doc.NewElement("asset");
      const tinyxml2::XMLNode* prev = world->PreviousSibling();
      if (prev)
        root->InsertAfterChild(const_cast<tinyxml2::XMLNode*>(prev), asset);
      else
        root->InsertFirstChild(asset);
    }
    tinyxml2::XMLDocument assets;
    for (const tinyxml2::XMLNode* n = parse_fragment(assets, assets_text)->FirstChild(); n;
         n = n->NextSibling())
      asset->InsertEndChild(n->DeepClone(&doc));
  }
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return std::string(out.CStr(), static_cast<size_t>(std::max(0, out.CStrSize() - 1)));
}

namespace {
std::atomic<long> g_mujoco_warnings{0};
// At most this many lines; then one saying how many more are counted.
constexpr long kMaxWarningLines = 20;

void on_mujoco_warning(const char* msg) {
  const long n = ++g_mujoco_warnings;
  if (n <= kMaxWarningLines)
    std::fprintf(stderr, "quadstep: MuJoCo warning: %s\n", msg);
  else if (n == kMaxWarningLines + 1)
    std::fprintf(stderr, "quadstep: more MuJoCo warnings follow; counted, not printed\n");
}
}  // namespace

void route_mujoco_warnings() {
  static std::once_flag once;
  std::call_once(once, [] { mju_user_warning = on_mujoco_warning; });
}

long mujoco_warnings() { return g_mujoco_warnings.load(); }

mjModel* load_scene(const std::string& scene_xml, const std::string& robot_xml,
                    const std::string& terrain_name) {
  route_mujoco_warnings();
  // Load from memory through MuJoCo's virtual file system; the struct is large, keep it on the
  // heap. The scene is named as if it sat beside the robot's file, so relative file references
  // of the model (meshes, includes) resolve from the robot's folder, as when the controller's
  // RobotModel loads that file itself, not from the working directory.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string scene_name =
      (std::filesystem::path(robot_xml).parent_path() / "quadstep_scene.xml").string();
  const char* kName = scene_name.c_str();
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(scene_xml.size())) != 0)
    throw InputError("scene: MuJoCo VFS is full");
  const int fi = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[fi], scene_xml.data(), scene_xml.size());
  char err[1024] = "";
  mjModel* m = mj_loadXML(kName, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (m == nullptr)
    throw InputError(robot_xml + " + terrain '" + terrain_name + "': MuJoCo: " + err);
  return m;
}

}  // namespace quadstep::sim
