#pragma once
// Renderer: offscreen MuJoCo pictures of a World (the robot on its terrain) through a hidden
// GLFW window and MuJoCo's offscreen framebuffer, with a camera that follows the trunk. Where
// there is no display or no OpenGL context (a headless CI machine without Xvfb), or MuJoCo
// raises an error while making its context or drawing, available() is false,
// unavailable_reason() says why in one line and render() draws nothing: a run still succeeds
// and can say it skipped its frames.
#include <mujoco/mujoco.h>

#include <array>
#include <filesystem>
#include <string>
#include <type_traits>
#include <vector>

#include "quadstep/viz/image.h"

struct GLFWwindow;

namespace quadstep::sim {

// Runs call(context), MuJoCo calls that may raise mju_error, and returns MuJoCo's error message
// (one line) if one was raised, else "". The error does not exit the process: the handler
// longjmps back here (see renderer.cc for why not an exception), so `call` must own no object
// with a destructor: only MuJoCo calls on data that outlives it. What MuJoCo allocated before
// the error is the caller's to free. MuJoCo state touched by the failed call is unreliable.
std::string call_catching_mujoco_error(void (*call)(void*), void* context);
// The same for a lambda (capturing by reference, nothing else): catch_mujoco_error([&] { ... }).
template <class F>
std::string catch_mujoco_error(F&& f) {
  return call_catching_mujoco_error(
      [](void* c) { (*static_cast<std::remove_reference_t<F>*>(c))(); }, &f);
}

// Marks drawn into the scene over the model (MuJoCo user geoms appended to the mjvScene after
// mjv_updateScene; they cast no shadow and are not picked): spheres (e.g. the planned footholds)
// and a polyline of thin boxes (e.g. the CoM's path), world frame. Marks beyond the scene's room
// (maxgeom) are left out, the polyline thinned to fit.
struct SceneMarks {
  std::vector<std::array<double, 3>> spheres;
  double sphere_radius = 0.03;  // m
  std::array<float, 4> sphere_rgba{0.2f, 0.9f, 0.3f, 0.8f};
  std::vector<std::array<double, 3>> path;
  double path_width = 0.008;  // half-width of its boxes, m
  std::array<float, 4> path_rgba{1.0f, 0.55f, 0.1f, 1.0f};
};

class Renderer {
 public:
  struct Options {
    // Picture size; clamped to the model's offscreen buffer (<visual><global offwidth/offheight>).
    int width = 1280, height = 720;
    // Tracking camera around the tracked body: distance [m], azimuth [deg] (0 = looking along
    // +x, from behind; 90 = looking along +y, from the right side), elevation [deg] (< 0 looks
    // down).
    double distance = 2.8;
    double azimuth_deg = 50.0;
    double elevation_deg = -22.0;
    std::string track_body = "trunk";  // body 1 if there is none by that name
  };

  // Never throws for a missing display or GL context: check available().
  explicit Renderer(const mjModel* model);
  Renderer(const mjModel* model, const Options& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  bool available() const { return ready_; }
  // Why not available ("no $DISPLAY", "glfwInit failed: ...", ...); empty when available.
  const std::string& unavailable_reason() const { return reason_; }
  int width() const { return width_; }
  int height() const { return height_; }
  Options& options() { return opt_; }

  // Renders the state in `data` (of the model given at construction) into `out` (resized),
  // top row first. Returns false, leaving `out` alone, when not available; a MuJoCo error while
  // drawing makes the renderer unavailable from then on (unavailable_reason() names it).
  bool render(const mjData* data, viz::Image& out);
  // The same with `marks` drawn into the scene (none when null).
  bool render(const mjData* data, viz::Image& out, const SceneMarks* marks);

 private:
  const mjModel* m_;
  Options opt_;
  bool ready_ = false;
  std::string reason_;
  int width_ = 0, height_ = 0;
  int track_body_ = 1;
  GLFWwindow* window_ = nullptr;
  bool context_made_ = false;
  mjvScene scn_;
  mjrContext con_;
  mjvCamera cam_;
  mjvOption vopt_;
  std::vector<unsigned char> rgb_;
  void init();
  void add_marks(const SceneMarks& marks);
};

// Writes frame_0000.png, frame_0001.png, ... into a folder every `period` seconds of simulated
// time: call maybe_write(data) after every physics step.
class FrameWriter {
 public:
  // Creates `dir`. A non-positive period writes every call.
  FrameWriter(Renderer& renderer, std::filesystem::path dir, double period);
  // Renders and writes a frame if the simulated time reached the next frame time and the
  // renderer is available. Returns whether a frame was written. Throws InputError if the PNG
  // cannot be written.
  bool maybe_write(const mjData* data);
  int frames_written() const { return count_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  Renderer& renderer_;
  std::filesystem::path dir_;
  double period_;
  double next_ = -1.0;  // first call writes
  int count_ = 0;
  viz::Image frame_;
};

}  // namespace quadstep::sim
