#include "quadstep/sim/renderer.h"

#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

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

// GLFW is process-wide: initialized by the first renderer, terminated after the last.
int& glfw_users() {
  static int n = 0;
  return n;
}

// mju_error would exit the process; while making the GL context, turn it into an exception so a
// machine with a too-old OpenGL just has no renderer.
struct MujocoErrorThrows {
  void (*saved)(const char*) = nullptr;
  MujocoErrorThrows() : saved(mju_user_error) {
    mju_user_error = [](const char* msg) { throw std::runtime_error(msg); };
  }
  ~MujocoErrorThrows() { mju_user_error = saved; }
};

}  // namespace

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
  if (glfw_users() == 0 && glfwInit() != GLFW_TRUE) {
    reason_ = "glfwInit failed: " + last_glfw_error();
    return;
  }
  ++glfw_users();
  glfw_initialized_ = true;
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
  try {
    MujocoErrorThrows guard;
    mjv_makeScene(m_, &scn_, 4000);
    mjr_makeContext(m_, &con_, mjFONTSCALE_150);
    context_made_ = true;
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  } catch (const std::exception& e) {
    reason_ = std::string("MuJoCo rendering context: ") + e.what();
    return;
  }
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
  if (glfw_initialized_ && --glfw_users() == 0) glfwTerminate();
}

bool Renderer::render(const mjData* data, viz::Image& out) {
  if (!ready_ || data == nullptr) return false;
  glfwMakeContextCurrent(window_);
  // Free camera placed every frame on the tracked body: no smoothing lag in the pictures.
  cam_.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam_.lookat[i] = data->xpos[3 * track_body_ + i];
  cam_.distance = opt_.distance;
  cam_.azimuth = opt_.azimuth_deg;
  cam_.elevation = opt_.elevation_deg;
  // mjv_updateScene takes mjData* but only reads it.
  mjv_updateScene(m_, const_cast<mjData*>(data), &vopt_, nullptr, &cam_, mjCAT_ALL, &scn_);
  const mjrRect viewport{0, 0, width_, height_};
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  mjr_render(viewport, &scn_, &con_);
  char stamp[32];
  std::snprintf(stamp, sizeof(stamp), "t = %.2f s", data->time);
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, stamp, nullptr, &con_);
  mjr_readPixels(rgb_.data(), nullptr, viewport, &con_);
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
