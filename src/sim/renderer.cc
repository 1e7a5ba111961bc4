#include "quadstep/sim/renderer.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <mutex>

#include "quadstep/viz/png.h"

namespace quadstep::sim {
namespace {

// GLFW reports errors through a callback; keep the last one for unavailable_reason() instead
// of letting anything print.
std::string& last_glfw_error() {
  static std::string e;
  return e;
}
void on_glfw_error(int code, const char* description) {
  last_glfw_error() = std::to_string(code) + " " + (description ? description : "");
}

// GLFW is process-wide: initialized by the first renderer and kept for the process. Terminating
// it after the last renderer closed the last X connection, and Xvfb (as xvfb-run starts it)
// resets when its last client leaves: the next renderer's glfwInit then failed ("Failed to open
// display") while the server regenerated.
// The display GLFW was initialized on; empty before. GLFW cannot move to another display.
std::string& glfw_display() {
  static std::string d;
  return d;
}

// MuJoCo errors on the rendering path (a too-old OpenGL, a framebuffer the driver refuses, a
// failed allocation) become an unavailable renderer, not an exit. mju_error must not return
// (MuJoCo 2.2 API reference, mju_user_error: "it must exit the program ... If it does [return],
// the behavior of the software is undefined"), and a C++ exception thrown from the handler would
// unwind through MuJoCo's C frames, which is undefined too. So the handler copies the message
// and longjmps back to the setjmp in call_catching_mujoco_error: between the two there are only
// MuJoCo's C frames and `call`, which must own no object with a destructor, the case in which the
// C++ standard gives longjmp its C meaning ([csetjmp.syn]). What MuJoCo made before the error is
// freed by the caller (mjr_freeContext and mjv_freeScene take a partly made context or scene).
// The handler is installed once, process-wide; outside a guarded call on the calling thread it
// does what an uninstalled one would: the handler found before it, else print and exit.
thread_local std::jmp_buf* t_mujoco_jump = nullptr;
thread_local char t_mujoco_message[1024];
void (*g_previous_mujoco_error)(const char*) = nullptr;

extern "C" void quadstep_on_mujoco_error(const char* msg) {
  if (t_mujoco_jump == nullptr) {
    if (g_previous_mujoco_error != nullptr) g_previous_mujoco_error(msg);
    std::fprintf(stderr, "MuJoCo error: %s\n", msg ? msg : "");
    std::exit(EXIT_FAILURE);
  }
  // One line: MuJoCo's messages may carry newlines.
  std::size_t n = 0;
  for (const char* c = msg ? msg : ""; *c != '\0' && n + 1 < sizeof(t_mujoco_message); ++c)
    t_mujoco_message[n++] = (*c == '\n' || *c == '\r') ? ' ' : *c;
  while (n > 0 && t_mujoco_message[n - 1] == ' ') --n;
  t_mujoco_message[n] = '\0';
  std::longjmp(*t_mujoco_jump, 1);
}

void install_mujoco_error_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    g_previous_mujoco_error = mju_user_error;
    mju_user_error = quadstep_on_mujoco_error;
  });
}

}  // namespace

std::string call_catching_mujoco_error(void (*call)(void*), void* context) {
  install_mujoco_error_handler();
  std::jmp_buf jump;
  std::jmp_buf* const outer = t_mujoco_jump;  // nested guarded calls
  if (setjmp(jump) == 0) {
    t_mujoco_jump = &jump;
    call(context);
    t_mujoco_jump = outer;
    return {};
  }
  t_mujoco_jump = outer;
  return std::string(t_mujoco_message[0] != '\0' ? t_mujoco_message : "unnamed MuJoCo error");
}

Renderer::Renderer(const mjModel* model) : Renderer(model, Options{}) {}

Renderer::Renderer(const mjModel* model, const Options& options) : m_(model), opt_(options) {
  mjv_defaultScene(&scn_);
  mjr_defaultContext(&con_);
  mjv_defaultCamera(&cam_);
  mjv_defaultOption(&vopt_);
  init();
}

void Renderer::init() {
  if (m_ == nullptr) {
    reason_ = "no model";
    return;
  }
  // Detect first: GLFW without a display would only fail anyway.
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    reason_ = "no $DISPLAY (run under xvfb-run for rendered frames)";
    return;
  }
  glfwSetErrorCallback(on_glfw_error);
  if (glfw_display().empty()) {
    if (glfwInit() != GLFW_TRUE) {
      reason_ = "glfwInit failed: " + last_glfw_error();
      return;
    }
    glfw_display() = display;
  } else if (glfw_display() != display) {
    reason_ = "GLFW runs on display " + glfw_display() + ", not on $DISPLAY " + display;
    return;
  }
  // A hidden single-buffered window only to own a GL context; pictures go to the offscreen FBO.
  glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
  glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_FALSE);
  window_ = glfwCreateWindow(64, 64, "quadstep offscreen", nullptr, nullptr);
  glfwDefaultWindowHints();
  if (window_ == nullptr) {
    reason_ = "cannot create a GL context: " + last_glfw_error();
    return;
  }
  glfwMakeContextCurrent(window_);
  const std::string error = catch_mujoco_error([this] {
    mjv_makeScene(m_, &scn_, 4000);
    mjr_makeContext(m_, &con_, mjFONTSCALE_150);
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  });
  if (!error.empty()) {
    // Free what was made before the error (the destructor frees the scene).
    mjr_freeContext(&con_);
    reason_ = "MuJoCo rendering context: " + error;
    return;
  }
  context_made_ = true;
  if (con_.currentBuffer != mjFB_OFFSCREEN) {
    reason_ = "no offscreen framebuffer";
    return;
  }
  width_ = std::min(opt_.width, con_.offWidth);
  height_ = std::min(opt_.height, con_.offHeight);
  if (width_ <= 0 || height_ <= 0) {
    reason_ = "offscreen buffer has no size";
    return;
  }
  track_body_ = mj_name2id(m_, mjOBJ_BODY, opt_.track_body.c_str());
  if (track_body_ < 0) track_body_ = m_->nbody > 1 ? 1 : 0;
  rgb_.resize(static_cast<std::size_t>(width_) * height_ * 3);
  ready_ = true;
}

Renderer::~Renderer() {
  if (window_ != nullptr) glfwMakeContextCurrent(window_);
  if (context_made_) mjr_freeContext(&con_);
  mjv_freeScene(&scn_);
  if (window_ != nullptr) glfwDestroyWindow(window_);
}

bool Renderer::render(const mjData* data, viz::Image& out) { return render(data, out, nullptr); }

// User geoms after the model's: mjv_initGeom (MuJoCo 2.2.2's API) sets the defaults (no label, no
// texture), the category mjCAT_DECOR keeps them out of picking.
void Renderer::add_marks(const SceneMarks& marks) {
  const mjtNum size[3] = {marks.sphere_radius, marks.sphere_radius, marks.sphere_radius};
  for (const auto& p : marks.spheres) {
    if (scn_.ngeom >= scn_.maxgeom) return;
    mjvGeom* g = scn_.geoms + scn_.ngeom++;
    mjv_initGeom(g, mjGEOM_SPHERE, size, p.data(), nullptr, marks.sphere_rgba.data());
    g->category = mjCAT_DECOR;
  }
  const int segments = static_cast<int>(marks.path.size()) - 1;
  const int room = scn_.maxgeom - scn_.ngeom;
  if (segments <= 0 || room <= 0) return;
  // Every stride-th point when the whole path does not fit, and always the last one.
  const int stride = (segments + room - 1) / room;
  for (int i = 0; i < segments && scn_.ngeom < scn_.maxgeom; i += stride) {
    const auto& a = marks.path[i];
    const auto& b = marks.path[std::min(i + stride, segments)];
    // A thin box from a to b: its x axis along the segment, y horizontal across it (a box is
    // a few triangles; a capsule, hundreds, which software GL draws ten times slower).
    mjtNum x[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const mjtNum length = mju_normalize3(x);
    if (length <= 0) continue;
    mjtNum y[3] = {-x[1], x[0], 0};
    if (mju_normalize3(y) < 1e-9) y[0] = 1, y[1] = y[2] = 0;
    mjtNum z[3];
    mju_cross(z, x, y);
    const mjtNum mat[9] = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
    const mjtNum size[3] = {0.5 * length, marks.path_width, marks.path_width};
    const mjtNum pos[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    mjvGeom* g = scn_.geoms + scn_.ngeom++;
    mjv_initGeom(g, mjGEOM_BOX, size, pos, mat, marks.path_rgba.data());
    g->category = mjCAT_DECOR;
  }
}

bool Renderer::render(const mjData* data, viz::Image& out, const SceneMarks* marks) {
  if (!ready_ || data == nullptr) return false;
  glfwMakeContextCurrent(window_);
  // Free camera placed every frame on the tracked body: no smoothing lag in the pictures.
  cam_.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam_.lookat[i] = data->xpos[3 * track_body_ + i];
  cam_.distance = opt_.distance;
  cam_.azimuth = opt_.azimuth_deg;
  cam_.elevation = opt_.elevation_deg;
  const mjrRect viewport{0, 0, width_, height_};
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "t = %.2f s", data->time);
  const std::string error = catch_mujoco_error([&] {
    // mjv_updateScene takes mjData* but only reads it.
    mjv_updateScene(m_, const_cast<mjData*>(data), &vopt_, nullptr, &cam_, mjCAT_ALL, &scn_);
    if (marks != nullptr) add_marks(*marks);
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
    mjr_render(viewport, &scn_, &con_);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, stamp, nullptr, &con_);
    mjr_readPixels(rgb_.data(), nullptr, viewport, &con_);
  });
  if (!error.empty()) {
    // A renderer MuJoCo has failed in once is not trusted again.
    ready_ = false;
    reason_ = "MuJoCo rendering: " + error;
    return false;
  }
  // OpenGL's rows start at the bottom; Image's at the top.
  if (out.width() != width_ || out.height() != height_) out = viz::Image(width_, height_);
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y)
    std::copy_n(rgb_.data() + (height_ - 1 - y) * row, row, out.mutable_data() + y * row);
  return true;
}

FrameWriter::FrameWriter(Renderer& renderer, std::filesystem::path dir, double period)
    : renderer_(renderer), dir_(std::move(dir)), period_(period) {
  std::filesystem::create_directories(dir_);
}

bool FrameWriter::maybe_write(const mjData* data) {
  if (!renderer_.available() || data == nullptr) return false;
  if (next_ >= 0.0 && data->time + 1e-9 < next_) return false;
  // The next frame time, never in the past (a late call does not cause a burst of frames).
  next_ = (next_ < 0.0 ? data->time : next_) + std::max(period_, 0.0);
  if (period_ > 0.0 && next_ <= data->time) next_ = data->time + period_;
  if (!renderer_.render(data, frame_)) return false;
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%04d.png", count_);
  viz::write_png(dir_ / name, frame_);
  ++count_;
  return true;
}

}  // namespace quadstep::sim
