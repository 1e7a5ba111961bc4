// Offscreen rendering: one frame of the robot on flat ground shows the robot (the frame differs
// from the same view without it where the robot stands, and only there), rows the right way up;
// the frames written to PNG are those pictures. Without a display the renderer says so instead of
// failing; with one (DISPLAY set, as under the Release suite's xvfb-run) a renderer that is not
// available is a failure, not a skip. MuJoCo errors on the rendering path come back as a one-line
// reason, not an exit or an exception through MuJoCo's C frames.
#include "quadstep/sim/renderer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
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

bool display_given() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

// A renderer that cannot render: a skip without a display, a failure with one.
#define REQUIRE_RENDERER(renderer)                                              \
  do {                                                                          \
    if (!(renderer).available()) {                                              \
      if (display_given())                                                      \
        FAIL() << "DISPLAY is set but the renderer is unavailable: "            \
               << (renderer).unavailable_reason();                              \
      GTEST_SKIP() << "no rendering here: " << (renderer).unavailable_reason(); \
    }                                                                           \
  } while (0)

// Pixels differing by more than 30 (sum over the channels) between two images in a box.
int differing(const viz::Image& a, const viz::Image& b, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const viz::Color c = a.at(x, y), d = b.at(x, y);
      n += (std::abs(c.r - d.r) + std::abs(c.g - d.g) + std::abs(c.b - d.b) > 30) ? 1 : 0;
    }
  return n;
}

int distinct_colors(const viz::Image& img) {
  std::set<int> seen;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const viz::Color c = img.at(x, y);
      seen.insert((c.r << 16) | (c.g << 8) | c.b);
    }
  return static_cast<int>(seen.size());
}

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
  REQUIRE_RENDERER(renderer);
  EXPECT_TRUE(renderer.unavailable_reason().empty());
  viz::Image img;
  ASSERT_TRUE(renderer.render(world.data(), img));
  EXPECT_EQ(img.width(), 1280);
  EXPECT_EQ(img.height(), 720);
  // A picture, not a cleared buffer: shading gives many colours.
  EXPECT_GT(distinct_colors(img), 100);
  // The sky is the top rows (the camera looks down at the trunk); the robot is at the centre.
  const viz::Color sky = img.at(img.width() / 2, 2);
  const int w = img.width(), h = img.height();
  const int centre = differing(img, sky, w / 2 - 100, h / 2 - 60, w / 2 + 100, h / 2 + 60);
  EXPECT_GT(centre, 201 * 121 / 4) << "the centre looks like the sky";
  // The bottom rows are ground, not sky: the image is the right way up and the floor is there.
  EXPECT_GT(differing(img, sky, 0, h - 20, w - 1, h - 1), w * 20 / 2);

  // The robot is what the centre shows: the same camera (fixed at the origin, where the trunk
  // is) with the robot moved 50 m away changes the centre, and leaves the sky as it was.
  {
    Renderer::Options fixed;
    fixed.track_body = "world";
    Renderer fixed_view(world.model(), fixed);
    REQUIRE_RENDERER(fixed_view);
    mjData* d = mj_makeData(world.model());
    mj_copyData(d, world.model(), world.data());
    // The trunk above the origin, where the camera looks.
    viz::Image with_robot, without_robot;
    d->qpos[0] = 0.0;
    d->qpos[1] = 0.0;
    mj_forward(world.model(), d);
    ASSERT_TRUE(fixed_view.render(d, with_robot));
    d->qpos[0] = 50.0;
    mj_forward(world.model(), d);
    ASSERT_TRUE(fixed_view.render(d, without_robot));
    mj_deleteData(d);
    const int robot_px =
        differing(with_robot, without_robot, w / 2 - 150, h / 2 - 150, w / 2 + 150, h / 2 + 150);
    std::printf("robot moved away: %d of %d centre pixels changed\n", robot_px, 301 * 301);
    EXPECT_GT(robot_px, 301 * 301 / 10) << "moving the robot away changes little at the centre";
    EXPECT_LT(differing(with_robot, without_robot, 0, 0, w - 1, 40), w * 41 / 100)
        << "the sky changed too";
  }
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
  EXPECT_TRUE(std::filesystem::exists(dir / "frame_0002.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "frame_0003.png"));
  // The first frame is the picture of the start state rendered above (same state, same time
  // stamp), read back from its PNG; the later ones are pictures too.
  const viz::Image first = viz::read_png(dir / "frame_0000.png");
  ASSERT_EQ(first.width(), 1280);
  ASSERT_EQ(first.height(), 720);
  EXPECT_LT(differing(first, img, 0, 0, w - 1, h - 1), w * h / 1000);
  const viz::Image second = viz::read_png(dir / "frame_0001.png");
  EXPECT_GT(distinct_colors(second), 100);
  EXPECT_GT(differing(second, sky, w / 2 - 100, h / 2 - 60, w / 2 + 100, h / 2 + 60),
            201 * 121 / 4);
  std::filesystem::remove_all(dir);
}

// A MuJoCo error while making the context: an offscreen buffer wider than any OpenGL
// renderbuffer (<visual><global offwidth>) makes mjr_makeContext raise "Offscreen framebuffer is
// not complete". The renderer is unavailable with that one-line reason, the process goes on,
// and the next renderer works.
TEST(Renderer, MujocoErrorMakingTheContextIsAOneLineReason) {
  if (!display_given()) GTEST_SKIP() << "no DISPLAY: no GL context to fail in";
  const auto terrain = terrain::TerrainSpec::load("flat");
  World world(terrain, robot_xml());
  world.reset(robot::RobotModel(robot_xml()).default_posture());  // a state to draw
  mjModel* wide = mj_copyModel(nullptr, world.model());
  wide->vis.global.offwidth = 1 << 17;  // above GL_MAX_RENDERBUFFER_SIZE of any driver here
  wide->vis.global.offheight = 64;
  {
    Renderer renderer(wide);
    EXPECT_FALSE(renderer.available());
    const std::string& why = renderer.unavailable_reason();
    EXPECT_EQ(why.rfind("MuJoCo rendering context: ", 0), 0u) << why;
    EXPECT_NE(why.find("framebuffer"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
    viz::Image img(3, 3);
    EXPECT_FALSE(renderer.render(world.data(), img));
    EXPECT_EQ(img.width(), 3);
  }
  mj_deleteModel(wide);
  Renderer good(world.model());
  REQUIRE_RENDERER(good);
  viz::Image img;
  EXPECT_TRUE(good.render(world.data(), img));
  EXPECT_GT(distinct_colors(img), 100);
}

// The guard itself, without a display (so it runs in the sanitizer suite too): a MuJoCo error
// (the stack of an mjData overflowing) comes back as its message, nested guards each catch their
// own, the mjData stays usable, and outside a guard an error still ends the process (MuJoCo's
// handler must not return) with the message on one line.
TEST(MujocoError, ComesBackAsItsMessageAndLeavesTheDataUsable) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  World world(terrain, robot_xml());
  world.reset(robot::RobotModel(robot_xml()).default_posture());
  mjData* d = world.data();
  const auto stack_top = d->pstack;
  EXPECT_EQ(catch_mujoco_error([&] { mj_stackAlloc(d, 10); }), "");
  d->pstack = stack_top;
  const std::string e = catch_mujoco_error([&] { mj_stackAlloc(d, d->nstack + 1); });
  EXPECT_NE(e.find("Stack overflow"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(d->pstack, stack_top);
  std::string inner;
  const std::string outer = catch_mujoco_error([&] {
    inner = catch_mujoco_error([&] { mj_stackAlloc(d, d->nstack + 1); });
    mj_stackAlloc(d, d->nstack + 2);
  });
  EXPECT_NE(inner.find("Stack overflow"), std::string::npos) << inner;
  EXPECT_NE(outer.find("Stack overflow"), std::string::npos) << outer;
  d->pstack = stack_top;
  // The simulation goes on.
  const double t0 = world.time();
  world.step(VecJ::Zero());
  EXPECT_GT(world.time(), t0);
  GTEST_FLAG_SET(death_test_style, "threadsafe");  // MuJoCo, GL and gtest threads may run
  EXPECT_EXIT(mju_error("quadstep test: unguarded"), ::testing::ExitedWithCode(EXIT_FAILURE),
              "MuJoCo error: quadstep test: unguarded");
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

// Marks in the scene (the video's planned footholds and CoM path): a sphere where the camera
// looks shows in the picture's centre in its colour; a path longer than the scene has room for is
// thinned, not overflowing it.
TEST(Renderer, DrawsMarksIntoTheScene) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  World world(terrain, robot_xml());
  robot::RobotModel model(robot_xml());
  world.reset(model.default_posture());
  Renderer::Options fixed;
  fixed.track_body = "world";  // the camera looks at the origin
  fixed.width = 320;
  fixed.height = 240;
  Renderer renderer(world.model(), fixed);
  REQUIRE_RENDERER(renderer);
  // The robot out of the picture: only the ground and what we draw.
  mjData* d = mj_makeData(world.model());
  mj_copyData(d, world.model(), world.data());
  d->qpos[0] = 50.0;
  mj_forward(world.model(), d);
  viz::Image plain, marked, long_path;
  ASSERT_TRUE(renderer.render(d, plain));
  SceneMarks marks;
  marks.spheres = {{0.0, 0.0, 0.0}};
  marks.sphere_radius = 0.15;
  marks.sphere_rgba = {0.0f, 1.0f, 0.0f, 1.0f};
  ASSERT_TRUE(renderer.render(d, marked, &marks));
  const int w = plain.width(), h = plain.height();
  EXPECT_EQ(differing(plain, plain, 0, 0, w - 1, h - 1), 0);
  EXPECT_GT(differing(plain, marked, w / 2 - 10, h / 2 - 10, w / 2 + 10, h / 2 + 10), 21 * 21 / 2)
      << "no sphere where the camera looks";
  const viz::Color c = marked.at(w / 2, h / 2);
  EXPECT_GT(c.g, c.r + 40) << "the sphere is not green";
  EXPECT_GT(c.g, c.b + 40) << "the sphere is not green";
  // Ten thousand path points (more than the scene's 4000 geoms): drawn thinned, and the path is
  // in the picture (a line across the ground through the origin), wider with a wider line.
  SceneMarks path;
  for (int i = 0; i < 10000; ++i) path.path.push_back({-1.0 + 2e-4 * i, 0.0, 0.02});
  path.path_width = 0.005;
  ASSERT_TRUE(renderer.render(d, long_path, &path));
  const int thin = differing(plain, long_path, 0, 0, w - 1, h - 1);
  path.path_width = 0.03;
  ASSERT_TRUE(renderer.render(d, long_path, &path));
  const int wide = differing(plain, long_path, 0, 0, w - 1, h - 1);
  EXPECT_GT(thin, 50);
  EXPECT_GT(wide, 3 * thin);
  mj_deleteData(d);
}

}  // namespace
}  // namespace quadstep::sim
