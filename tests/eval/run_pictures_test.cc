// Run pictures from a log: a synthetic log.csv gives the three PNGs with sensible sizes, the
// touch-downs are found from the contact columns, and malformed logs are input errors.
#include "quadstep/eval/run_pictures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/terrain/terrain_spec.h"
#include "quadstep/viz/colormap.h"
#include "quadstep/viz/png.h"

namespace quadstep::eval {
namespace {

// A 2 s crawl-like log in the RunRecorder layout: the CoM moves 0.4 m along x, each foot
// lifts once for 0.3 s and lands 0.1 m further on.
std::string synthetic_csv(bool with_feet) {
  std::string csv =
      "t,base_x,base_y,base_z,roll,pitch,yaw,com_x,com_y,com_z,com_ref_x,com_ref_y,com_ref_z,"
      "contact_lf,contact_rf,contact_lh,contact_rh";
  for (const char* l : {"lf", "rf", "lh", "rh"})
    for (const char* j : {"haa", "hfe", "kfe"}) csv += std::string(",tau_") + l + "_" + j;
  for (const char* l : {"lf", "rf", "lh", "rh"}) csv += std::string(",fz_") + l;
  if (with_feet)
    for (const char* l : {"lf", "rf", "lh", "rh"})
      for (const char* a : {"x", "y", "z"}) csv += std::string(",foot_") + l + "_" + a;
  csv += "\n";
  const double fx[4] = {0.37, 0.37, -0.37, -0.37}, fy[4] = {0.33, -0.33, 0.33, -0.33};
  char buf[64];
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    auto add = [&](double v) {
      std::snprintf(buf, sizeof(buf), ",%.6g", v);
      csv += buf;
    };
    std::snprintf(buf, sizeof(buf), "%.4f", t);
    csv += buf;
    const double x = 0.2 * t;
    for (double v : {x, 0.0, 0.6, 0.0, 0.0, 0.0, x + 0.01, 0.005 * std::sin(3 * t), 0.58}) add(v);
    // No reference for the first 0.2 s (NaN, as the recorder writes before the plan starts).
    for (double v : {x, 0.0, 0.58}) add(t < 0.2 ? NAN : v);
    bool contact[4];
    for (int f = 0; f < 4; ++f) {
      const double lift = 0.2 + 0.45 * f;
      contact[f] = !(t >= lift && t < lift + 0.3);
      add(contact[f] ? 1 : 0);
    }
    for (int j = 0; j < 12; ++j) add(120 * std::sin(2 * t + j));
    for (int f = 0; f < 4; ++f) add(contact[f] ? 200 : 0);
    if (with_feet) {
      for (int f = 0; f < 4; ++f) {
        const double lift = 0.2 + 0.45 * f;
        const double step = t >= lift + 0.3 ? 0.1 : (t >= lift ? 0.1 * (t - lift) / 0.3 : 0.0);
        add(fx[f] + step);
        add(fy[f]);
        add(contact[f] ? 0.02 : 0.1);
      }
    }
    csv += "\n";
  }
  return csv;
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("quadstep_pictures_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(RunPictures, SyntheticLogGivesTheThreePictures) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  const char* keep = std::getenv("QUADSTEP_VIZ_DEMO_DIR");
  const auto dir = keep != nullptr && *keep != '\0' ? std::filesystem::path(keep) / "synthetic"
                                                    : temp_dir("synthetic");
  const auto written = write_run_pictures(dir, synthetic_csv(true), terrain, 150.0);
  EXPECT_EQ(written.size(), 4u);
  for (const char* name : {"tracking.png", "torques.png", "top_view.png", "top_view_height.png"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(std::filesystem::exists(dir / name));
    const viz::Image img = viz::read_png(dir / name);
    EXPECT_GE(img.width(), 400);
    EXPECT_GE(img.height(), 300);
    EXPECT_LE(img.width(), 4000);
    EXPECT_LE(img.height(), 4000);
  }
  // The top view shows the leg colours of the touch-down markers (LF blue).
  const viz::Image top = viz::read_png(dir / "top_view.png");
  int lf = 0;
  for (int y = 0; y < top.height(); ++y)
    for (int x = 0; x < top.width(); ++x) lf += top.at(x, y) == viz::Color{31, 119, 180} ? 1 : 0;
  EXPECT_GT(lf, 50);
  // No temporaries left.
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_NE(e.path().filename().string().front(), '.') << e.path();
  if (keep == nullptr || *keep == '\0') std::filesystem::remove_all(dir);
}

TEST(RunPictures, TouchDownsFromContactTransitions) {
  const RunLog log = RunLog::parse(synthetic_csv(true));
  EXPECT_EQ(log.rows(), 201u);
  const auto tds = touch_downs(log);
  // Each foot: in contact at the first row, then one landing after its swing.
  ASSERT_EQ(tds.size(), 8u);
  int landings = 0;
  for (const TouchDown& td : tds) {
    if (td.t == 0.0) continue;
    ++landings;
    const double lift = 0.2 + 0.45 * idx(td.foot);
    EXPECT_NEAR(td.t, lift + 0.3, 0.011);
    EXPECT_NEAR(td.position.x(), (is_front(td.foot) ? 0.37 : -0.37) + 0.1, 1e-6);
  }
  EXPECT_EQ(landings, 4);
  EXPECT_TRUE(touch_downs(RunLog::parse(synthetic_csv(false))).empty());
}

// A map known only for x < 0.2 (cost 0.5 there): top_view_sensed.png shows its known cells in
// the grey scale and the rest in the unknown colour.
class HalfKnownMap final : public terrain::TerrainModel {
 public:
  double height(double x, double) const override { return x < 0.2 ? 0.0 : NAN; }
  Vec3 normal(double, double) const override { return Vec3::UnitZ(); }
  double cost(double x, double) const override { return x < 0.2 ? 0.5 : 1.0; }
  bool known(double x, double) const override { return x < 0.2; }
};

TEST(RunPictures, SensedMapGivesItsOwnTopView) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  const auto dir = temp_dir("sensed");
  const HalfKnownMap sensed;
  RunPictureOptions o;
  o.sensed_map = &sensed;
  const auto written = write_run_pictures(dir, synthetic_csv(true), terrain, o);
  EXPECT_EQ(written.size(), 5u);
  ASSERT_TRUE(std::filesystem::exists(dir / "top_view_sensed.png"));
  const viz::Image img = viz::read_png(dir / "top_view_sensed.png");
  int unknown = 0, grey = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const viz::Color c = img.at(x, y);
      unknown += c == viz::kUnknownColor ? 1 : 0;
      grey += c.r == c.g && c.g == c.b && c.r > 100 && c.r < 155 ? 1 : 0;
    }
  EXPECT_GT(unknown, 10000);
  EXPECT_GT(grey, 10000);
  // Without a sensed map there is none.
  const auto dir2 = temp_dir("exact");
  EXPECT_EQ(write_run_pictures(dir2, synthetic_csv(true), terrain, RunPictureOptions{}).size(), 4u);
  EXPECT_FALSE(std::filesystem::exists(dir2 / "top_view_sensed.png"));
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(dir2);
}

TEST(RunPictures, LogWithoutFeetStillDrawsTheTopView) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  const auto dir = temp_dir("nofeet");
  RunPictureOptions o;
  o.height_view = false;
  const auto written = write_run_pictures(dir, synthetic_csv(false), terrain, o);
  EXPECT_EQ(written.size(), 3u);
  EXPECT_TRUE(std::filesystem::exists(dir / "top_view.png"));
  std::filesystem::remove_all(dir);
}

TEST(RunPictures, MalformedLogsAreInputErrors) {
  const auto terrain = terrain::TerrainSpec::load("flat");
  const auto dir = temp_dir("bad");
  EXPECT_THROW(write_run_pictures(dir, "", terrain, 150.0), InputError);
  try {
    RunLog::parse("t,com_x\n0,1\n0.1\n");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("log.csv:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RunLog::parse("t,com_x\n0,abc\n"), InputError);
  // Columns the pictures need are checked before anything is written.
  EXPECT_THROW(write_run_pictures(dir, "t,com_x\n0,1\n", terrain, 150.0), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir));
}

// A real (short) closed-loop log: RunRecorder's columns, foot positions included, feed the
// pictures. With QUADSTEP_VIZ_DEMO_DIR set it crawls with the WBC for a few seconds instead and
// keeps the pictures there, for a person to look at.
TEST(RunPictures, FromARecordedRun) {
  const char* keep = std::getenv("QUADSTEP_VIZ_DEMO_DIR");
  const bool demo = keep != nullptr && *keep != '\0';
  const Config cfg = Config::load_default();
  ScenarioOptions o;
  o.terrain = "flat";
  o.controller = demo ? "wbc" : "stand";
  o.planner = demo ? "scripted" : "none";
  o.duration = demo ? 6.0 : 0.3;
  Scenario scenario(o, cfg);
  const ScenarioResult r = scenario.run();
  const RunLog log = RunLog::parse(r.csv);
  EXPECT_GT(log.rows(), 10u);
  EXPECT_TRUE(log.has("foot_rh_z"));
  // Standing feet are on the ground at about their start positions.
  EXPECT_NEAR(log.column("foot_lf_x").front(), terrain::TerrainSpec::kStanceHalfLength, 0.1);
  EXPECT_FALSE(touch_downs(log).empty());
  const auto dir = demo ? std::filesystem::path(keep) / "run" : temp_dir("run");
  EXPECT_EQ(write_run_pictures(dir, r.csv, scenario.terrain(), 150.0).size(), 4u);
  if (!demo) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace quadstep::eval
