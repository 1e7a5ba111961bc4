#include "quadstep/sim/video_writer.h"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <sstream>

#include "quadstep/core/paths.h"

namespace quadstep::sim {
namespace {

// A path quoted for sh: in single quotes, each ' written as '\''.
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::filesystem::path find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::filesystem::path p = std::filesystem::path(dir.empty() ? "." : dir) / program;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

VideoWriter::VideoWriter(Renderer& renderer, std::filesystem::path file, const Options& options)
    : renderer_(renderer), file_(std::move(file)), opt_(options) {
  temporary_ = temporary_name(file_);
  if (!renderer_.available())
    reason_ = renderer_.unavailable_reason();
  else if (find_on_path("ffmpeg").empty())
    reason_ = "ffmpeg not found on $PATH (Debian package ffmpeg)";
  else if (renderer_.width() % 2 != 0 || renderer_.height() % 2 != 0)
    reason_ = "yuv420p needs an even picture size, not " + std::to_string(renderer_.width()) + "x" +
              std::to_string(renderer_.height());
}

VideoWriter::~VideoWriter() { abandon(); }

// ffmpeg reads raw RGB frames of the renderer's size from stdin at `fps` and encodes them with
// libx264 into yuv420p (the pixel format every player decodes), MP4 with its index at the front
// (+faststart: plays while loading). Quiet unless something fails.
bool VideoWriter::start() {
  std::filesystem::create_directories(file_.has_parent_path() ? file_.parent_path() : ".");
  std::ostringstream cmd;
  cmd << "ffmpeg -nostdin -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -video_size "
      << renderer_.width() << "x" << renderer_.height() << " -framerate " << opt_.fps
      << " -i - -an -c:v libx264 -preset " << shell_quote(opt_.preset) << " -crf " << opt_.crf
      << " -pix_fmt yuv420p -movflags +faststart -f mp4 " << shell_quote(temporary_.string());
  // A dying ffmpeg must make fwrite fail, not kill the run with SIGPIPE.
  std::signal(SIGPIPE, SIG_IGN);
  pipe_ = ::popen(cmd.str().c_str(), "w");
  if (pipe_ == nullptr) {
    failed_ = true;
    reason_ = "cannot start ffmpeg";
    return false;
  }
  return true;
}

bool VideoWriter::maybe_write(const mjData* data, const SceneMarks* marks) {
  if (!available() || failed_ || data == nullptr) return false;
  // Frame k at the first state at or after k / fps (no drift: the time of frame k is computed,
  // not accumulated).
  if (data->time + 1e-9 < frames_ / opt_.fps) return false;
  if (pipe_ == nullptr && !start()) return false;
  if (!renderer_.render(data, frame_, marks)) {
    failed_ = true;
    reason_ = renderer_.unavailable_reason();
    return false;
  }
  const std::size_t bytes = static_cast<std::size_t>(frame_.width()) * frame_.height() * 3;
  // A step longer than a frame period (not at 1 kHz) repeats the frame, keeping the timeline.
  do {
    if (std::fwrite(frame_.data().data(), 1, bytes, pipe_) != bytes) {
      failed_ = true;
      reason_ = "ffmpeg stopped reading frames";
      return false;
    }
    ++frames_;
  } while (data->time + 1e-9 >= frames_ / opt_.fps);
  return true;
}

std::string VideoWriter::finish() {
  if (pipe_ == nullptr) return reason_.empty() ? "no frame was rendered" : reason_;
  const int status = ::pclose(pipe_);
  pipe_ = nullptr;
  if (!failed_ && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    failed_ = true;
    reason_ = "ffmpeg failed (exit status " +
              std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
  }
  std::error_code ec;
  if (!failed_) std::filesystem::rename(temporary_, file_, ec);
  if (!failed_ && ec) {
    failed_ = true;
    reason_ = "cannot rename " + temporary_.string() + ": " + ec.message();
  }
  if (failed_) std::filesystem::remove(temporary_, ec);
  return failed_ ? reason_ : std::string();
}

void VideoWriter::abandon() {
  if (pipe_ == nullptr) return;
  ::pclose(pipe_);
  pipe_ = nullptr;
  std::error_code ec;
  std::filesystem::remove(temporary_, ec);
}

}  // namespace quadstep::sim
