// `quadstep run --video FILE.mp4` (issue 24): the video of a run, rendered offscreen at 30 fps of
// simulated time and encoded by ffmpeg, plays: ffprobe reads its codec, duration and frame count,
// which match the simulated time. Without a display the run still succeeds and says in one line
// that it skipped the video.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.h"

namespace quadstep {
namespace {

using cli_testing::run;

std::filesystem::path out_dir(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("quadstep_video_" + name + "_" + std::to_string(getpid()));
}

// A short walk on flat ground at a small picture size (the run is the same at any size).
const char* const kShortRun =
    "run --terrain flat --map exact --duration 2.5 --no-pictures "
    "--set run.video.width=320 --set run.video.height=240";

// ffprobe's JSON for the file's video stream (frames counted by decoding them all).
nlohmann::json probe(const std::filesystem::path& file) {
  const std::string cmd =
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,pix_fmt,width,height,nb_read_frames,r_frame_rate:format=duration -of "
      "json '" +
      file.string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, p) != nullptr) out += buf;
  EXPECT_EQ(pclose(p), 0) << out;
  return nlohmann::json::parse(out, nullptr, false);
}

TEST(Video, RunWritesAVideoThatPlays) {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') GTEST_SKIP() << "no DISPLAY: no video to render";
  const auto dir = out_dir("plays");
  const auto file = dir / "flat.mp4";
  const auto r =
      run(std::string(kShortRun) + " --out " + dir.string() + " --video " + file.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("video: " + file.string()), std::string::npos) << r.out;
  ASSERT_TRUE(std::filesystem::exists(file)) << r.out;
  std::ifstream in(dir / "metrics.json");
  const double sim_time = nlohmann::json::parse(in)["sim_time_s"].get<double>();
  const nlohmann::json j = probe(file);
  ASSERT_FALSE(j.is_discarded());
  const nlohmann::json& s = j["streams"][0];
  EXPECT_EQ(s["codec_name"], "h264");
  EXPECT_EQ(s["pix_fmt"], "yuv420p");
  EXPECT_EQ(s["width"], 320);
  EXPECT_EQ(s["height"], 240);
  EXPECT_EQ(s["r_frame_rate"], "30/1");
  const double duration = std::stod(j["format"]["duration"].get<std::string>());
  const long frames = std::stol(s["nb_read_frames"].get<std::string>());
  std::printf("video: %ld frames, %.3f s (simulated %.3f s)\n", frames, duration, sim_time);
  // The duration is the simulated time within one frame; 30 frames per second of it.
  EXPECT_NEAR(duration, sim_time, 1.0 / 30.0);
  EXPECT_NEAR(static_cast<double>(frames), 30.0 * duration, 1.0);
  // Nothing half-written left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

TEST(Video, WithoutADisplayTheRunSucceedsAndSaysItSkippedTheVideo) {
  const auto dir = out_dir("skipped");
  const auto file = dir / "flat.mp4";
  // The run inherits this process's environment: without DISPLAY for it, restored after.
  const char* display = std::getenv("DISPLAY");
  const std::string saved = display ? display : "";
  unsetenv("DISPLAY");
  const auto r =
      run("run --terrain flat --controller stand --map exact --duration 0.3 --no-pictures --out " +
          dir.string() + " --video " + file.string());
  if (!saved.empty()) setenv("DISPLAY", saved.c_str(), 1);
  ASSERT_EQ(r.code, 0) << r.out;
  // One line about the video, nothing else.
  std::size_t lines = 0;
  std::istringstream out(r.out);
  for (std::string line; std::getline(out, line);) lines += line.rfind("video", 0) == 0;
  EXPECT_EQ(lines, 1u) << r.out;
  EXPECT_NE(r.out.find("video skipped: no $DISPLAY"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(file));
  EXPECT_TRUE(std::filesystem::exists(dir / "metrics.json"));
  std::filesystem::remove_all(dir);
}

// Bad input is a one-line error and exit code 2, before anything runs: a file whose folder cannot
// be made, an odd picture size (yuv420p halves the chroma in both directions).
TEST(Video, BadInputIsAOneLineError) {
  const auto dir = out_dir("bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a_file") << "not a folder\n";
  const std::string stand =
      "run --terrain flat --controller stand --map exact --duration 0.3 --no-pictures --out " +
      dir.string();
  const auto r = run(stand + " --video " + (dir / "a_file" / "v.mp4").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--video"), std::string::npos) << r.out;
  const auto odd =
      run(stand + " --video " + (dir / "v.mp4").string() + " --set run.video.width=321");
  EXPECT_EQ(odd.code, 2) << odd.out;
  EXPECT_NE(odd.out.find("run.video.width"), std::string::npos) << odd.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "v.mp4"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quadstep
