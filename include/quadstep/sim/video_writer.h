#pragma once
// VideoWriter: a video of a run at a fixed rate of simulated time (frame k shows the first state
// at or after k / fps), rendered offscreen by a Renderer and encoded by ffmpeg (Debian package
// `ffmpeg`): raw RGB frames over a pipe (popen), H.264 (libx264, yuv420p) in MP4, written to a
// temporary name (core/paths.h temporary_name) and renamed when ffmpeg has finished, so a
// failed or cut run never leaves a half-written video. Without a renderer (no display) or
// without ffmpeg on the PATH, available() is false and reason() says why in one line: the run
// still succeeds and can say it skipped the video.
#include <cstdio>
#include <filesystem>
#include <string>

#include "quadstep/sim/renderer.h"

namespace quadstep::sim {

class VideoWriter {
 public:
  struct Options {
    double fps = 30.0;                // frames per second of simulated time
    int crf = 23;                     // libx264 quality (its default)
    std::string preset = "veryfast";  // libx264 speed/size trade-off
  };

  VideoWriter(Renderer& renderer, std::filesystem::path file, const Options& options);
  ~VideoWriter();  // an unfinished video is abandoned: ffmpeg closed, the temporary removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  bool available() const { return reason_.empty(); }
  const std::string& reason() const { return reason_; }

  // Call after every physics step: when the simulated time reached the next frame time, renders
  // `data` (with `marks`) and sends the frame to ffmpeg (starting it at the first frame). Returns
  // whether a frame was sent.
  bool maybe_write(const mjData* data, const SceneMarks* marks = nullptr);
  // Closes the encoder and renames the temporary to the file. "" on success, else the error in
  // one line (the temporary removed).
  std::string finish();

  int frames() const { return frames_; }
  double fps() const { return opt_.fps; }
  const std::filesystem::path& file() const { return file_; }

 private:
  Renderer& renderer_;
  std::filesystem::path file_, temporary_;
  Options opt_;
  std::string reason_;
  FILE* pipe_ = nullptr;
  bool failed_ = false;
  int frames_ = 0;
  viz::Image frame_;
  bool start();
  void abandon();
};

// The full path of `program` on $PATH, empty if none is there.
std::filesystem::path find_on_path(const std::string& program);

}  // namespace quadstep::sim
