// Offscreen rendering: one frame of the robot on flat ground shows the robot against the sky,
// rows the right way up; without a display the renderer says so instead of failing.
#include "quadstep/sim/renderer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "quadstep/core/paths.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"
#include "quadstep/viz/png.h"

// Per process: ctest runs test cases in parallel processes.
static std::string noframes_dir() { return "quadstep_noframes_" + std::to_string(getpid()); }

namespace quadstep::sim {
namespace {

std::string robot_xml() { return data_path("models/hyq/hyq.xml").string(); }

int differing(const viz::Image& img, viz::Color ref, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const viz::Color c = img.at(x, y);
      n += (std::abs(c.r - ref.r) + std::abs(c.g - ref.g) + std::abs(c.b - ref.b) > 30) ? 1 : 0;
    }
  return n;
}

TEST(Renderer, RendersTheRobotOnFlatGround) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  World world(terrain, robot_xml());
  robot::RobotModel model(robot_xml());
  world.reset(model.default_posture());
  Renderer renderer(world.model());
  if (!renderer.available()) GTEST_SKIP() << "no rendering here: " << renderer.unavailable_reason();
  EXPECT_TRUE(renderer.unavailable_reason().empty());
  viz::Image img;
  ASSERT_TRUE(renderer.render(world.data(), img));
  EXPECT_EQ(img.width(), 1280);
  EXPECT_EQ(img.height(), 720);
  // The sky is the top rows (the camera looks down at the trunk); the robot is at the centre.
  const viz::Color sky = img.at(img.width() / 2, 2);
  const int w = img.width(), h = img.height();
  const int centre = differing(img, sky, w / 2 - 100, h / 2 - 60, w / 2 + 100, h / 2 + 60);
  EXPECT_GT(centre, 201 * 121 / 4) << "the centre looks like the sky";
  // The bottom rows are ground, not sky: the image is the right way up and the floor is there.
  EXPECT_GT(differing(img, sky, 0, h - 20, w - 1, h - 1), w * 20 / 2);
  // For a person to look at: one frame per built-in terrain.
  if (const char* dir = std::getenv("QUADSTEP_VIZ_DEMO_DIR"); dir != nullptr && *dir != '\0') {
    viz::write_png(std::filesystem::path(dir) / "render_flat.png", img);
    for (const auto& name : terrain::TerrainSpec::builtin_names()) {
      const auto t = terrain::TerrainSpec::load(name);
      World w(t, robot_xml());
      w.reset(model.default_posture());
      Renderer r(w.model());
      viz::Image frame;
      if (r.render(w.data(), frame))
        viz::write_png(std::filesystem::path(dir) / ("render_" + name + ".png"), frame);
    }
  }

  // Frames every 0.05 s of simulated time over 0.12 s: at 0, 0.05 and 0.10.
  const auto dir =
      std::filesystem::temp_directory_path() / ("quadstep_frames_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  FrameWriter frames(renderer, dir, 0.05);
  VecJ tau = VecJ::Zero();
  while (world.time() < 0.12) {
    frames.maybe_write(world.data());
    world.step(tau);
  }
  EXPECT_EQ(frames.frames_written(), 3);
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_0000.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_0002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_0003.png"));
  EXPECT_EQ(viz::read_png(dir / "frame_0001.png").width(), 1280);
  std::filesystem::remove_all(dir);
}

TEST(Renderer, WithoutDisplayIsUnavailableAndQuiet) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  World world(terrain, robot_xml());
  const char* saved = std::getenv("DISPLAY");
  const std::string keep = saved ? saved : "";
  unsetenv("DISPLAY");
  {
    Renderer renderer(world.model());
    EXPECT_FALSE(renderer.available());
    EXPECT_NE(renderer.unavailable_reason().find("DISPLAY"), std::string::npos);
    viz::Image img(3, 3);
    EXPECT_FALSE(renderer.render(world.data(), img));
    EXPECT_EQ(img.width(), 3);
    FrameWriter frames(renderer, std::filesystem::temp_directory_path() / noframes_dir(), 0.1);
    EXPECT_FALSE(frames.maybe_write(world.data()));
    EXPECT_EQ(frames.frames_written(), 0);
    std::filesystem::remove_all(std::filesystem::temp_directory_path() / noframes_dir());
  }
  // A display name that leads nowhere: glfwInit fails, still no crash.
  setenv("DISPLAY", ":987", 1);
  {
    Renderer renderer(world.model());
    EXPECT_FALSE(renderer.available());
    EXPECT_FALSE(renderer.unavailable_reason().empty());
  }
  if (saved) {
    setenv("DISPLAY", keep.c_str(), 1);
  } else {
    unsetenv("DISPLAY");
  }
}

}  // namespace
}  // namespace quadstep::sim
