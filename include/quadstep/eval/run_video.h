#pragma once
// The video of a closed-loop run (`quadstep run --video FILE.mp4`): the robot rendered offscreen
// (sim::Renderer, following the trunk) at run.video.fps of simulated time, encoded by ffmpeg
// (sim::VideoWriter), with the planned footholds (spheres) and the CoM's path so far (a line)
// drawn in the scene. Built only when a video is asked for, so a run without one does no work.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/eval/touchdowns.h"
#include "quadstep/sim/runner.h"
#include "quadstep/sim/video_writer.h"

namespace quadstep::eval {

class RunVideo {
 public:
  // Parameters from config run.video (fps, width, height, crf, preset, marks).
  RunVideo(const sim::World& world, const std::filesystem::path& file, const Config& config);
  // Throws InputError when the file's folder cannot be made or the picture size is odd.
  // Empty when the video can be made, else why not (no display, no ffmpeg), one line.
  const std::string& skipped() const { return skipped_; }
  // Every physics step: the CoM path grows, `planned` (the planner's footholds so far, may be
  // null) is drawn, a frame is sent when its time has come.
  void observe(const sim::StepSample& s, const std::vector<Touchdown>* planned);
  // Finishes the file; one line for the run's output: "video: FILE, N frames, T s at F fps",
  // "video FAILED (FILE): why" (the encoder or the renderer failed on the way; no file left), or
  // "video skipped: why".
  std::string finish();
  int frames() const { return writer_->frames(); }

 private:
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::VideoWriter> writer_;
  sim::SceneMarks marks_;
  std::string skipped_;
  std::size_t planned_seen_ = 0;
  double path_step_ = 0.01;  // a path point every this far, m
};

}  // namespace quadstep::eval
