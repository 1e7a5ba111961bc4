#include "quadstep/eval/run_video.h"

#include <cmath>
#include <cstdio>

#include "quadstep/core/error.h"

namespace quadstep::eval {
namespace {

std::array<float, 4> rgba(const Config& cfg, const std::string& key) {
  const auto v = cfg.get<std::vector<double>>(key);
  if (v.size() != 4)
    throw_input_error(cfg.file_of(key), 0, key, "must be four numbers (red, green, blue, alpha)");
  return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]),
          static_cast<float>(v[3])};
}

}  // namespace

RunVideo::RunVideo(const sim::World& world, const std::filesystem::path& file, const Config& cfg) {
  // The folder of the file, made now: one that cannot be made is bad input, before the run.
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  if (ec || (file.has_parent_path() && !std::filesystem::is_directory(file.parent_path())))
    throw_input_error("--video", 0, "",
                      "'" + file.parent_path().string() + "' cannot be created as a folder");
  sim::Renderer::Options ro;
  for (const char* key : {"run.video.width", "run.video.height"}) {
    const double v = cfg.get_positive(key);
    if (v != std::floor(v) || static_cast<long>(v) % 2 != 0)
      throw_input_error(cfg.file_of(key), 0, key,
                        "must be an even whole number of pixels (H.264 in yuv420p)");
  }
  ro.width = static_cast<int>(cfg.get_positive("run.video.width"));
  ro.height = static_cast<int>(cfg.get_positive("run.video.height"));
  renderer_ = std::make_unique<sim::Renderer>(world.model(), ro);
  sim::VideoWriter::Options vo;
  vo.fps = cfg.get_positive("run.video.fps");
  vo.crf = cfg.get<int>("run.video.crf");
  vo.preset = cfg.get<std::string>("run.video.preset");
  writer_ = std::make_unique<sim::VideoWriter>(*renderer_, file, vo);
  marks_.sphere_radius = cfg.get_positive("run.video.foothold_radius");
  marks_.sphere_rgba = rgba(cfg, "run.video.foothold_rgba");
  marks_.path_width = cfg.get_positive("run.video.path_width");
  marks_.path_rgba = rgba(cfg, "run.video.path_rgba");
  path_step_ = cfg.get_positive("run.video.path_step");
  skipped_ = writer_->reason();
}

void RunVideo::observe(const sim::StepSample& s, const std::vector<Touchdown>* planned) {
  if (!writer_->available()) return;
  // The CoM path: a point every path_step of travel.
  const Vec3 c = s.world.com_position();
  if (marks_.path.empty() ||
      (c - Vec3(marks_.path.back()[0], marks_.path.back()[1], marks_.path.back()[2])).norm() >=
          path_step_)
    marks_.path.push_back({c.x(), c.y(), c.z()});
  // The planner's footholds, as it commits them.
  if (planned != nullptr && planned->size() != planned_seen_) {
    marks_.spheres.clear();
    for (const Touchdown& td : *planned)
      marks_.spheres.push_back({td.pos.x(), td.pos.y(), td.pos.z()});
    planned_seen_ = planned->size();
  }
  writer_->maybe_write(s.world.data(), &marks_);
}

std::string RunVideo::finish() {
  const std::string file = writer_->file().string();
  if (!writer_->available() && writer_->frames() == 0) return "video skipped: " + writer_->reason();
  const std::string error = writer_->finish();
  char line[512];
  if (!error.empty())
    std::snprintf(line, sizeof line, "video FAILED (%s): %s", file.c_str(), error.c_str());
  else
    std::snprintf(line, sizeof line, "video: %s, %d frames, %.2f s at %.0f fps", file.c_str(),
                  writer_->frames(), writer_->frames() / writer_->fps(), writer_->fps());
  return line;
}

}  // namespace quadstep::eval
