#include "apps/commands.h"

#include "apps/input_checks.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/eval/run_pictures.h"
#include "quadstep/eval/run_video.h"
#include "quadstep/eval/report.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/eval/touchdowns.h"
#include "quadstep/planners/registry.h"
#include "quadstep/sim/renderer.h"
#include "quadstep/terrain/terrain_family.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::apps {
namespace {

int g_exit_code = 0;

// A suite record's walking speed (the paper's: first lift-off to last touch-down), m/s; 0 when
// the run took no step (null in the record).
double walking_speed(const nlohmann::json& j) {
  const auto it = j.find("walking_speed_mps");
  return it != j.end() && it->is_number() ? it->get<double>() : 0.0;
}

// Options every subcommand that loads parameters shares.
struct CommonOptions {
  std::string config_dir;
  std::vector<std::string> sets;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--config", config_dir, "Parameter folder (default: config/ of the data root)");
    cmd->add_option("--set", sets, "Override one parameter: section.key=value (repeatable)");
  }
  Config load() const { return load_config(config_dir, sets); }
};

// Model error and disturbances of the simulated robot (issue 26 item 5), given as options and
// passed on as the parameters they set (so that `bench`'s runs in other processes get them too):
// --payload KG[,X,Y,Z] → sim.model_error.payload_kg / payload_offset, --mass-error S →
// sim.model_error.mass_scale, and with `bench` --pushes N --push-force F → bench.pushes.count /
// force. Ranges are checked where the parameters are read.
//
// Also the state the loop reads (issue 25): --estimator truth|ekf → estimation.estimator; and the
// commanded walking speed (issue 27): --speed V → coupled.horizon.speed.
struct DisturbanceOptions {
  std::string estimator;
  std::string speed;
  std::string payload;
  std::string mass_error;
  std::string pushes;
  std::string push_force;
  void add_to(CLI::App* cmd, bool with_pushes) {
    cmd->add_option("--speed", speed,
                    "Commanded walking speed along the course, m/s: the coupled planner's velocity "
                    "cost (10) aims at it and chooses the step durations (default: "
                    "coupled.horizon.speed; the decoupled planner's durations are its own)");
    cmd->add_option("--estimator", estimator,
                    "The state the controller and the planners read: truth (the simulator's) or "
                    "ekf (the state estimator on the simulated IMU, encoders and torques; default: "
                    "estimation.estimator)");
    cmd->add_option("--payload", payload,
                    "A payload the controller does not know: KG[,X,Y,Z] (kg; m from the trunk's "
                    "CoM, trunk frame), on the simulated robot only");
    cmd->add_option("--mass-error", mass_error,
                    "Scale every link's mass and inertia of the simulated robot by S (the "
                    "controller keeps its model)");
    if (!with_pushes) return;
    cmd->add_option("--pushes", pushes,
                    "Pushes per run on the trunk at random times and directions (seeded by the "
                    "run's seed; bench.pushes.*)");
    cmd->add_option("--push-force", push_force, "Force of each push, N (default: bench.pushes.force)");
  }
  static std::string number(const std::string& text, const std::string& option) {
    try {
      size_t used = 0;
      const double v = std::stod(text, &used);
      if (used == text.size() && std::isfinite(v)) return text;
    } catch (const std::exception&) {
    }
    throw_input_error(option, 0, "", "'" + text + "' is not a finite number");
  }
  // The --set entries, after the user's own (so an option wins over a --set of the same key).
  void append_sets(std::vector<std::string>& sets) const {
    if (!speed.empty()) {
      if (!(std::stod(number(speed, "--speed")) > 0.0))
        throw_input_error("--speed", 0, "", "'" + speed + "' is not a positive speed (m/s)");
      sets.push_back("coupled.horizon.speed=" + speed);
    }
    if (!estimator.empty()) {
      if (estimator != "truth" && estimator != "ekf")
        throw_input_error("--estimator", 0, "",
                          "'" + estimator + "' is not truth or ekf (the state the loop reads)");
      sets.push_back("estimation.estimator=" + estimator);
    }
    if (!payload.empty()) {
      std::vector<std::string> parts;
      std::stringstream ss(payload);
      for (std::string item; std::getline(ss, item, ',');) parts.push_back(number(item, "--payload"));
      if (parts.size() != 1 && parts.size() != 4)
        throw_input_error("--payload", 0, "", "'" + payload + "' is not KG or KG,X,Y,Z");
      sets.push_back("sim.model_error.payload_kg=" + parts[0]);
      if (parts.size() == 4)
        sets.push_back("sim.model_error.payload_offset=[" + parts[1] + "," + parts[2] + "," +
                       parts[3] + "]");
    }
    if (!mass_error.empty())
      sets.push_back("sim.model_error.mass_scale=" + number(mass_error, "--mass-error"));
    if (!pushes.empty()) sets.push_back("bench.pushes.count=" + number(pushes, "--pushes"));
    if (!push_force.empty())
      sets.push_back("bench.pushes.force=" + number(push_force, "--push-force"));
  }
};

// A limit of config/run.yaml (run.limits.NAME).
double limit(const Config& cfg, const std::string& name) {
  return cfg.get_positive("run.limits." + name);
}

// "T,FX,FY,DURATION" → a push on the trunk: T in [0, run.limits.max_duration], DURATION in
// (0, max_duration], each force within ±run.limits.max_push_force.
sim::Push parse_push(const std::string& text, const Config& cfg) {
  std::stringstream ss(text);
  std::vector<double> v;
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw_input_error("--push", 0, "", "'" + text + "' is not T,FX,FY,DURATION (numbers)");
    }
  }
  if (v.size() != 4)
    throw_input_error("--push", 0, "", "'" + text + "' is not T,FX,FY,DURATION (4 numbers)");
  const double t_max = limit(cfg, "max_duration"), f_max = limit(cfg, "max_push_force");
  require_in("--push " + text + ": T", v[0], 0.0, t_max, false, "s", "run.limits.max_duration");
  require_in("--push " + text + ": FX", v[1], -f_max, f_max, false, "N", "run.limits.max_push_force");
  require_in("--push " + text + ": FY", v[2], -f_max, f_max, false, "N", "run.limits.max_push_force");
  require_in("--push " + text + ": DURATION", v[3], 0.0, t_max, true, "s",
             "run.limits.max_duration");
  sim::Push p;
  p.start = v[0];
  p.force = Vec3(v[1], v[2], 0.0);
  p.duration = v[3];
  return p;
}

void print_metrics_line(const eval::RunMetrics& m) {
  std::printf("%-16s fell=%-5s base height %.3f..%.3f m  RTF %.1f  sim %.2f s  (%s)\n",
              m.terrain.c_str(), m.fell ? "true" : "false", m.base_height_min, m.base_height_max,
              m.real_time_factor, m.sim_time, m.stop_reason.c_str());
}

// A run's output folder, created before anything runs: a folder that cannot be made is bad input.
void prepare_out_dir(const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir))
    throw_input_error("--out", 0, "", "'" + out_dir + "' cannot be created as a folder");
}

// The time limit of a walking run without --duration: run.time_base + run.time_per_metre × the
// course length (the terrain's start to the goal line's point at x `goal_x`), s.
double walking_time_limit(const Config& cfg, const terrain::TerrainSpec& spec, double goal_x) {
  return eval::course_duration(spec, cfg, goal_x);
}

// What `run` and `demo` do: one closed-loop run with a progress line every `progress_period`
// simulated seconds; metrics.json, log.csv and the pictures in `out_dir` (and frames every
// `frames_period` s under a display); a terrain-aware planner's run judged by the course bar
// (eval::CourseRecorder, as `bench` and the closed-loop tests); a video into `video_file` when one
// is named (eval::RunVideo). Returns the exit code: 3 if the robot fell or a judged course failed
// (unless it only ran out of a time the user set), else 0.
int walk_and_report(const eval::ScenarioOptions& opt, const Config& cfg, const std::string& out_dir,
                    double frames_period, bool pictures, double progress_period, bool user_duration,
                    const std::string& video_file = "") {
  // Every parameter the end of the run reads, read now: a bad value is found before the run.
  const double goal_margin = cfg.get_positive("bench.goal_margin");
  prepare_out_dir(out_dir);
  eval::Scenario scenario(opt, cfg);
  const bool judged = planners::has_planner(opt.planner) && opt.controller == "wbc";
  std::optional<eval::CourseRecorder> course;
  if (judged) course.emplace(scenario, opt, cfg);
  // Rendered frames, when a display is there.
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<sim::FrameWriter> frames;
  if (frames_period > 0) {
    renderer = std::make_unique<sim::Renderer>(scenario.world().model());
    if (renderer->available())
      frames = std::make_unique<sim::FrameWriter>(
          *renderer, std::filesystem::path(out_dir) / "frames", frames_period);
    else
      std::printf("frames skipped: %s\n", renderer->unavailable_reason().c_str());
  }
  std::unique_ptr<eval::RunVideo> video;
  if (!video_file.empty()) {
    video = std::make_unique<eval::RunVideo>(scenario.world(), video_file, cfg);
    if (!video->skipped().empty()) std::printf("video skipped: %s\n", video->skipped().c_str());
  }
  std::printf("%s: %s controller, planner %s, map %s, at most %.0f s simulated\n",
              scenario.terrain().name().c_str(), opt.controller.c_str(), opt.planner.c_str(),
              planners::has_planner(opt.planner) ? opt.map.c_str() : "-", opt.duration);
  std::fflush(stdout);
  // Executed footholds, costed on the exact terrain (as the closed-loop tests count them).
  eval::TouchdownDetector touchdowns(scenario.terrain());
  const auto wall0 = std::chrono::steady_clock::now();
  double next_progress = progress_period;
  char goal_text[32] = "";
  if (course) std::snprintf(goal_text, sizeof goal_text, " of %.2f", course->goal_x());
  eval::ScenarioResult r = scenario.run([&](const sim::StepSample& s) {
    if (frames) frames->maybe_write(s.world.data());
    if (video) video->observe(s, course ? &course->planned() : nullptr);
    if (course)
      course->observe(s);
    else
      touchdowns.update(s.state.t, s.world);
    if (progress_period > 0 && s.state.t >= next_progress) {
      next_progress += progress_period;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::printf("  t %5.1f s  CoM x %5.2f%s m  touch-downs %3zu  (wall %.1f s)\n", s.state.t,
                  s.world.com_position().x(), goal_text,
                  course ? course->touchdowns() : touchdowns.touchdowns().size(), wall);
      std::fflush(stdout);
    }
  });
  eval::RunMetrics metrics;
  std::optional<eval::CourseRun> run;
  if (course) {
    run = course->finish(std::move(r), goal_margin);
    metrics = run->result.metrics;
    r.csv = std::move(run->result.csv);
  } else {
    metrics = r.metrics;
    metrics.touchdowns = static_cast<long>(touchdowns.touchdowns().size());
    metrics.max_touchdown_cost = touchdowns.max_cost();
  }
  // A judged run that ran out of a time the user set has not failed the course: it was cut.
  const bool cut = run && !metrics.crossed && user_duration && !metrics.fell &&
                   metrics.controller_failures == 0 &&
                   run->max_touchdown_cost() < run->touchdown_limit &&
                   metrics.sim_time >= opt.duration - 1e-6;
  if (cut) metrics.course_result = "cut at --duration " + std::to_string(opt.duration);
  eval::write_run_outputs(out_dir, metrics, r.csv);
  print_metrics_line(metrics);
  if (metrics.touchdowns > 0)
    std::printf("touch-downs: %ld, highest exact terrain cost %.3f\n", metrics.touchdowns,
                metrics.max_touchdown_cost);
  if (r.map.scans > 0)
    std::printf(
        "map: sensed, %d scans (%d standing at the start), scan + update mean %.1f ms, "
        "max %.1f ms\n",
        r.map.scans, r.map.start_scans, r.map.mean_scan_ms, r.map.max_scan_ms);
  if (run) {
    const auto [err_median, err_max] = run->foothold_error();
    std::printf(
        "course: %s; %zu footholds, average speed %.3f m/s, foothold error median %.1f / max "
        "%.1f cm, planning median %.1f / max %.1f ms over %zu cycles\n",
        metrics.course_result.c_str(), run->touchdowns.size(), metrics.average_speed,
        100 * err_median, 100 * err_max, run->plan_median_ms(), run->plan_max_ms(),
        run->cycle_seconds.size());
  }
  if (run && !metrics.crossed && !cut)
    std::printf("FAILED (%s at x %.2f m): %s\n",
                run->failure(goal_margin).kind.c_str(),
                run->failure(goal_margin).x,
                metrics.course_result.c_str());
  std::vector<std::string> written = {"metrics.json", "log.csv"};
  if (pictures && !r.csv.empty()) {
    eval::RunPictureOptions po;
    po.torque_limit = scenario.model().torque_limit().maxCoeff();
    if (scenario.pipeline()) po.sensed_map = &scenario.planning_terrain();
    for (const auto& f : eval::write_run_pictures(out_dir, r.csv, scenario.terrain(), po))
      written.push_back(f.filename().string());
  }
  if (frames)
    written.push_back("frames/ (" + std::to_string(frames->frames_written()) + " frames)");
  if (video && video->skipped().empty()) std::printf("%s\n", video->finish().c_str());
  std::printf("outputs in %s/:", out_dir.c_str());
  for (const auto& w : written) std::printf(" %s", w.c_str());
  std::printf("\n");
  if (metrics.fell) return 3;
  return run && !metrics.crossed && !cut ? 3 : 0;
}

void add_run(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "run",
      "Simulate the robot on a terrain in closed loop: by default it walks the course (whole-body "
      "controller, coupled planner, sensed map) to the terrain's goal; writes metrics.json, "
      "log.csv and pictures");
  static eval::ScenarioOptions opt;
  static CommonOptions common;
  static std::string out_dir;
  static std::vector<std::string> pushes;
  static double wbc_rate = 0.0;
  static double goal = NAN;
  static double duration = NAN;
  opt.controller = "wbc";
  opt.planner = "coupled";
  opt.map = "sensed";
  static std::string family;
  static std::uint64_t family_seed = 0;
  static CLI::Option *duration_opt, *goal_opt, *wbc_rate_opt, *frames_opt, *seed_opt;
  auto* terrain_opt = cmd->add_option(
      "--terrain", opt.terrain, "Built-in terrain name (see `quadstep terrains`) or a YAML file");
  auto* family_opt =
      cmd->add_option("--family", family,
                      "Walk an instance of a terrain family instead: a family file or a name of "
                      "terrains/families/ (with --seed; the instance is written to OUT/NAME.yaml)");
  seed_opt = cmd->add_option("--seed", family_seed, "Instance of --family (1, 2, ...)");
  terrain_opt->excludes(family_opt);
  cmd->add_option("--controller", opt.controller,
                  "wbc (whole-body QP controller) or stand (joint PD + gravity compensation "
                  "placeholder; implies --planner none)")
      ->capture_default_str();
  auto* planner = cmd->add_option(
      "--planner", opt.planner,
      "coupled (CMA-ES planner, Sec. IV), decoupled (ARA* body path, footholds, quintic CoM, "
      "Sec. II-A; closed loop not yet judged), scripted (crawl to --goal) or none (stand still)");
  planner->capture_default_str();
  duration_opt = cmd->add_option(
      "--duration", duration,
      "Simulated seconds, an upper bound (default: run.time_base + run.time_per_metre x the "
      "course length when walking, run.stand_duration otherwise; at most "
      "run.limits.max_duration)");
  cmd->add_option("--map", opt.map,
                  "Terrain of the coupled planner: sensed (the terrain map built from the depth "
                  "sensor while it walks, config/mapping.yaml loop.*) or exact (ground truth)")
      ->capture_default_str();
  goal_opt = cmd->add_option("--goal", goal,
                             "Goal x in metres, on the terrain (default: the terrain's goal)");
  cmd->add_option("--push", pushes, "Push on the trunk: T,FX,FY,DURATION (s, N, N, s); repeatable");
  wbc_rate_opt = cmd->add_option("--wbc-rate", wbc_rate,
                                 "Controller update rate in Hz (default: sim.control_rate_hz; "
                                 "run.limits.min_wbc_rate to max_wbc_rate)");
  cmd->add_option("--out", out_dir, "Output folder (default: out/run/TERRAIN)");
  common.add_to(cmd);
  static DisturbanceOptions disturbances;
  disturbances.add_to(cmd, false);
  static double frames_period = 0.0;
  static bool no_pictures = false;
  frames_opt = cmd->add_option(
      "--frames", frames_period,
      "Render a frame of the robot every this many simulated seconds into OUT/frames (at least "
      "run.limits.min_frame_period; needs a display, e.g. xvfb-run; skipped with a message "
      "otherwise)");
  cmd->add_flag("--no-pictures", no_pictures,
                "Skip tracking.png, torques.png and top_view.png (and top_view_sensed.png)");
  static std::string video_file;
  cmd->add_option("--video", video_file,
                  "Write a video of the run (FILE.mp4: H.264 by ffmpeg, run.video.fps of simulated "
                  "time, planned footholds and the CoM path drawn; needs a display, e.g. "
                  "xvfb-run; skipped with a message otherwise)");
  cmd->callback([planner] {
    disturbances.append_sets(common.sets);
    const Config cfg = common.load();
    // Every value checked before anything is written or run.
    const double max_duration = limit(cfg, "max_duration");
    for (const auto& p : pushes) opt.pushes.push_back(parse_push(p, cfg));
    if (wbc_rate_opt->count() > 0)
      opt.control_rate_hz = require_in("--wbc-rate", wbc_rate, limit(cfg, "min_wbc_rate"),
                                       limit(cfg, "max_wbc_rate"), false, "Hz",
                                       "run.limits.min_wbc_rate, max_wbc_rate");
    if (frames_opt->count() > 0)
      require_in("--frames", frames_period, limit(cfg, "min_frame_period"), max_duration, false,
                 "s", "run.limits.min_frame_period, max_duration");
    if (duration_opt->count() > 0)
      require_in("--duration", duration, 0.0, max_duration, true, "s", "run.limits.max_duration");
    if (goal_opt->count() > 0 && !std::isfinite(goal))
      throw_input_error("--goal", 0, "", "must be a finite number, got " + std::to_string(goal));
    // The stand controller cannot walk: without a planner named, it stands.
    if (opt.controller == "stand" && planner->count() == 0) opt.planner = "none";
    if (opt.controller == "stand" && opt.planner != "none")
      throw_input_error("--planner", 0, "",
                        "'" + opt.planner + "' needs --controller wbc (stand cannot walk)");
    // The terrain: a family's instance (written to OUT once everything is checked) or a file.
    std::optional<terrain::FamilyInstance> instance;
    if (!family.empty()) {
      if (seed_opt->count() == 0) throw_input_error("--seed", 0, "", "is required with --family");
      require_in("--seed", static_cast<double>(family_seed), 1, limit(cfg, "max_seed"), false, "",
                 "run.limits.max_seed");
      instance = terrain::TerrainFamily::load(family).instantiate(family_seed);
      if (out_dir.empty()) out_dir = (std::filesystem::path("out") / "run" / instance->name).string();
      opt.terrain = (std::filesystem::path(out_dir) / (instance->name + ".yaml")).string();
    } else if (opt.terrain.empty()) {
      throw_input_error("--terrain", 0, "", "give --terrain NAME or --family FILE --seed N");
    }
    const terrain::TerrainSpec spec =
        instance ? instance->spec : terrain::TerrainSpec::load(opt.terrain, "--terrain");
    if (goal_opt->count() > 0) {
      require_goal_on("--goal", goal, spec);
      opt.goal_x = goal;
    }
    // The time limit: from the course length when walking.
    if (duration_opt->count() > 0) {
      opt.duration = duration;
    } else if (opt.planner == "none") {
      opt.duration = cfg.get_positive("run.stand_duration");
    } else {
      opt.duration = walking_time_limit(cfg, spec, opt.goal_x.value_or(spec.goal().x()));
    }
    if (out_dir.empty())
      out_dir = (std::filesystem::path("out") / "run" / std::filesystem::path(opt.terrain).stem())
                    .string();
    require_writable_dir("--out", out_dir);
    if (!video_file.empty()) require_writable_file("--video", video_file);
    eval::check_run_parameters(cfg);  // the run's parameters, the cheap checks above first
    if (instance) {
      prepare_out_dir(out_dir);
      write_file_atomic(opt.terrain, instance->yaml);
      std::printf("terrain: %s (%s)\n", opt.terrain.c_str(), instance->spec.description().c_str());
    }
    g_exit_code = walk_and_report(opt, cfg, out_dir, frames_period, !no_pictures,
                                  cfg.get_positive("run.progress_period"),
                                  duration_opt->count() > 0, video_file);
  });
}

void add_terrains(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "terrains",
      "List the built-in terrains and terrain families; with --family and --seed, write an "
      "instance of a family as a terrain file");
  static std::string family, out;
  static std::uint64_t seed = 0;
  cmd->add_option("--family", family,
                  "A terrain family: a file or a name of terrains/families/ (gap, stones, ...)");
  auto* seed_opt = cmd->add_option("--seed", seed, "The instance to write (1, 2, ...)");
  auto* out_opt =
      cmd->add_option("--out", out, "Write the instance here (a .yaml file) instead of to stdout");
  cmd->callback([seed_opt, out_opt] {
    if (family.empty()) {
      if (seed_opt->count() > 0 || out_opt->count() > 0)
        throw_input_error("--family", 0, "", "is required with --seed and --out");
      for (const auto& name : terrain::TerrainSpec::builtin_names()) {
        const terrain::TerrainSpec t = terrain::TerrainSpec::load(name);
        std::printf("%-16s %s\n", name.c_str(), t.description().c_str());
      }
      std::printf("\nfamilies (quadstep terrains --family NAME --seed N):\n");
      for (const auto& name : terrain::TerrainFamily::builtin_names()) {
        const terrain::TerrainFamily f = terrain::TerrainFamily::load(name);
        std::printf("%-16s %s\n", name.c_str(), f.description().c_str());
      }
      return;
    }
    const terrain::TerrainFamily f = terrain::TerrainFamily::load(family);
    if (seed_opt->count() == 0) throw_input_error("--seed", 0, "", "is required with --family");
    // (No --config here: the limit of the default config folder.)
    const Config cfg = load_config("", {});
    require_in("--seed", static_cast<double>(seed), 1, limit(cfg, "max_seed"), false, "",
               "run.limits.max_seed");
    if (out_opt->count() > 0) require_writable_file("--out", out);
    const terrain::FamilyInstance in = f.instantiate(seed);
    if (out.empty()) {
      std::fputs(in.yaml.c_str(), stdout);
      return;
    }
    const std::filesystem::path p(out);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    write_file_atomic(p, in.yaml);
    std::printf("%s: %s -> %s\n", in.name.c_str(), in.spec.description().c_str(), out.c_str());
  });
}

// `make demo`: the whole pipeline on the course of run.demo_terrain (the stepping stones): the
// depth sensor scans, the terrain map is built and priced, the coupled planner plans on it while
// the robot walks, the WBC executes; then where its pictures are.
void add_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "The main scenario: HyQ crosses the stepping stones on what it senses (depth sensor, "
      "terrain map, coupled planner, whole-body controller); prints the result and its pictures");
  static CommonOptions common;
  static std::string out_dir = "out/demo";
  cmd->add_option("--out", out_dir, "Output folder")->capture_default_str();
  common.add_to(cmd);
  cmd->callback([] {
    const Config cfg = common.load();
    eval::check_run_parameters(cfg);
    eval::ScenarioOptions opt;
    opt.terrain = cfg.get<std::string>("run.demo_terrain");
    opt.controller = "wbc";
    opt.planner = "coupled";
    opt.map = "sensed";
    const terrain::TerrainSpec spec =
        terrain::TerrainSpec::load(opt.terrain, cfg.origin("run.demo_terrain"));
    opt.duration = walking_time_limit(cfg, spec, spec.goal().x());
    require_writable_dir("--out", out_dir);
    std::printf(
        "quadstep demo: HyQ (85 kg) on %s. The depth sensor scans the course, OctoMap fuses the "
        "points, the terrain map prices every 1 cm cell (Table I); the coupled planner (Sec. IV, "
        "CMA-ES) plans each cycle on that map while the whole-body controller (Sec. V) walks.\n\n",
        spec.name().c_str());
    const int code = walk_and_report(opt, cfg, out_dir, cfg.get_positive("run.demo_frame_period"),
                                     true, cfg.get_positive("run.progress_period"), false);
    std::printf(
        "\ndemo: %s. Look at %s/top_view_sensed.png (the map the planner saw, with the "
        "footholds) and %s/top_view.png (the exact terrain's cost, touch-downs, CoM path)\n",
        code == 0 ? "crossed" : "FAILED", out_dir.c_str(), out_dir.c_str());
    g_exit_code = code;
  });
}

// `bench --family`: every instance of every family on each map at each solver seed; a line per
// run as it ends, a table per family and map (success rate, failures by class with their place),
// OUT/bench.json and OUT/bench.md, the instances' terrain files in OUT/instances/. Returns 0 when
// every run crossed, 3 otherwise.
// Solver seeds of `bench`: at most run.limits.max_seeds of them, each in [1, max_seed].
void check_seeds(const Config& cfg, const std::vector<int>& seeds) {
  require_count("--seeds", seeds.size(), cfg.get_int_in("run.limits.max_seeds", 1, 1'000'000),
                "run.limits.max_seeds");
  for (int s : seeds)
    require_in("--seeds", s, 1, limit(cfg, "max_seed"), false, "", "run.limits.max_seed");
}

int bench_families(const Config& cfg, std::vector<std::string> names, const std::string& instances,
                   const std::string& map_arg, std::vector<int> seeds, const std::string& out_dir) {
  if (names.size() == 1 && names[0] == "all") names = terrain::TerrainFamily::builtin_names();
  std::vector<terrain::TerrainFamily> fams;
  for (const auto& n : names) fams.push_back(terrain::TerrainFamily::load(n));
  const std::vector<std::uint64_t> ids = eval::parse_instances(instances, "--instances");
  require_count("--instances", ids.size(), cfg.get_int_in("run.limits.max_seeds", 1, 1'000'000),
                "run.limits.max_seeds");
  std::vector<std::string> maps;
  if (map_arg == "exact,sensed" || map_arg == "both")
    maps = {"exact", "sensed"};
  else if (map_arg == "exact" || map_arg == "sensed")
    maps = {map_arg};
  else
    throw_input_error("--map", 0, "", "'" + map_arg + "' is not exact, sensed or exact,sensed");
  if (seeds.empty()) seeds = cfg.get<std::vector<int>>("bench.family_seeds");
  check_seeds(cfg, seeds);
  require_writable_dir("--out", out_dir);
  const std::size_t total = fams.size() * ids.size() * maps.size() * seeds.size();
  std::printf("bench: %zu famil%s x %zu instance(s) x %zu map(s) x %zu seed(s) = %zu runs\n",
              fams.size(), fams.size() == 1 ? "y" : "ies", ids.size(), maps.size(), seeds.size(),
              total);
  const std::filesystem::path dir(out_dir);
  nlohmann::json runs = nlohmann::json::array(), summary = nlohmann::json::array();
  std::vector<std::string> table;
  std::string md_rows;
  std::size_t k = 0, crossed_all = 0;
  for (const auto& fam : fams)
    for (const auto& map : maps) {
      int crossed = 0, n = 0;
      std::map<std::string, int> counts;
      for (const auto& kind : eval::failure_kinds()) counts[kind] = 0;
      std::string places;
      for (std::uint64_t id : ids)
        for (int seed : seeds) {
          const eval::FamilyRun r =
              eval::run_family_instance(fam, id, map, seed, cfg, dir / "instances", false);
          const eval::RunMetrics& m = r.course.result.metrics;
          const bool ok = r.failure.kind.empty();
          ++n;
          crossed += ok;
          if (!ok) {
            ++counts[r.failure.kind];
            char p[64];
            std::snprintf(p, sizeof p, "%s%s %s @%.2f", places.empty() ? "" : ", ",
                          r.instance.c_str(), r.failure.kind.c_str(), r.failure.x);
            places += p;
          }
          std::printf(
              "[%zu/%zu] %-14s %-6s seed %-2d %s  CoM x %.2f of %.2f, %zu footholds, max "
              "cost %.2f, sim %.1f s, wall %.1f s%s%s\n",
              ++k, total, r.instance.c_str(), map.c_str(), seed,
              ok ? "crossed" : ("FAILED " + r.failure.kind).c_str(), r.course.x_end,
              r.course.goal_x, r.course.touchdowns.size(), r.course.max_touchdown_cost(),
              m.sim_time, m.wall_time, ok ? "" : ": ", ok ? "" : r.failure.detail.c_str());
          std::fflush(stdout);
          runs.push_back({{"family", r.family},
                          {"instance", r.instance},
                          {"instance_seed", r.seed},
                          {"map", map},
                          {"seed", seed},
                          {"terrain_file", r.terrain_file.string()},
                          {"crossed", ok},
                          {"failure", ok ? nlohmann::json(nullptr)
                                         : nlohmann::json{{"class", r.failure.kind},
                                                          {"x", r.failure.x},
                                                          {"detail", r.failure.detail}}},
                          {"result", m.course_result},
                          {"x_end", r.course.x_end},
                          {"goal_x", r.course.goal_x},
                          {"footholds", r.course.touchdowns.size()},
                          {"max_touchdown_cost", r.course.max_touchdown_cost()},
                          {"controller_failures", m.controller_failures},
                          {"sim_time_s", m.sim_time},
                          {"wall_time_s", m.wall_time}});
        }
      crossed_all += crossed;
      char line[512];
      std::snprintf(line, sizeof line, "%-10s %-7s %3d of %-3d %5d %8d %10d %11d %6d   %s",
                    fam.name().c_str(), map.c_str(), crossed, n, counts["fell"], counts["stalled"],
                    counts["touchdown"], counts["controller"], counts["short"],
                    places.empty() ? "-" : places.c_str());
      table.push_back(line);
      nlohmann::json fj = {{"family", fam.name()}, {"map", map}, {"runs", n}, {"crossed", crossed}};
      for (const auto& [kind, c] : counts) fj["failures"][kind] = c;
      summary.push_back(fj);
      md_rows += "| " + fam.name() + " | " + map + " | " + std::to_string(crossed) + " of " +
                 std::to_string(n) + " | " + std::to_string(counts["fell"]) + " | " +
                 std::to_string(counts["stalled"]) + " | " + std::to_string(counts["touchdown"]) +
                 " | " + std::to_string(counts["controller"]) + " | " +
                 std::to_string(counts["short"]) + " | " + (places.empty() ? "-" : places) + " |\n";
    }
  std::printf("\n%-10s %-7s %-9s %5s %8s %10s %11s %6s   %s\n", "family", "map", "crossed", "fell",
              "stalled", "touchdown", "controller", "short", "failures (instance class @ x, m)");
  for (const auto& l : table) std::printf("%s\n", l.c_str());
  std::printf("\nbench: %zu of %zu runs crossed\n", crossed_all, total);
  std::filesystem::create_directories(dir);
  const nlohmann::json j = {{"families", summary},
                            {"runs", runs},
                            {"crossed", crossed_all},
                            {"runs_total", total},
                            {"instances", instances}};
  write_file_atomic(dir / "bench.json", j.dump(2) + "\n");
  const std::string md =
      "| family | map | crossed | fell | stalled | touch-down above the bar | controller "
      "failure | short of the goal | failures (instance class @ x, m) |\n"
      "|---|---|---|---|---|---|---|---|---|\n" +
      md_rows;
  write_file_atomic(dir / "bench.md", md);
  std::printf("wrote %s/bench.json and bench.md (instances in %s/instances/)\n", out_dir.c_str(),
              out_dir.c_str());
  return crossed_all == total ? 0 : 3;
}

// The closed-loop suite (config/bench.yaml): every course for each planner at every seed, a line
// per run as it ends, a table per course, OUT/bench.json and OUT/bench.md. Runs in parallel
// processes (--jobs) or one slice (--shard) through the suite runner `report` uses. Exit code 0
// when every run crossed, 3 otherwise.
void add_bench(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench",
      "The closed-loop suite: a planner (default coupled) and the WBC on every course of "
      "config/bench.yaml at every solver seed; prints each run and a table, writes bench.json");
  static CommonOptions common;
  static std::string out_dir = "out/bench";
  static std::vector<int> seeds;
  static std::vector<std::string> only;
  static std::string map = "exact";
  static std::vector<std::string> families;
  static std::string instances = "1..10";
  static std::string planner = "coupled";
  static int jobs = default_jobs();
  static std::string shard_text;
  cmd->add_option("--seeds", seeds,
                  "Seeds, e.g. 1,2,3: the solver seed and, on the sensed map, the depth noise "
                  "seed (default: bench.seeds; with --family "
                  "bench.family_seeds)")
      ->delimiter(',');
  cmd->add_option("--family", families,
                  "Run instances of terrain families instead of the courses: a family name of "
                  "terrains/families/ or a file; repeatable, or 'all'")
      ->delimiter(',');
  cmd->add_option("--instances", instances, "With --family: instances, e.g. 1..10 or 1,4,7")
      ->capture_default_str();
  cmd->add_option("--course", only, "Run only this course (terrain name); repeatable");
  cmd->add_option("--map", map,
                  "Terrain of the planner: exact or sensed (as run --map); with --family also "
                  "exact,sensed (both)")
      ->capture_default_str();
  cmd->add_option("--planner", planner, "coupled, decoupled or all (both, side by side)")
      ->capture_default_str();
  cmd->add_option("--jobs", jobs,
                  "Runs at once, each in its own process (default: the cores; at most "
                  "run.limits.max_jobs)");
  cmd->add_option("--shard", shard_text, "Run slice I of N of the suite (round robin), e.g. 2/4");
  cmd->add_option("--out", out_dir, "Output folder for bench.json")->capture_default_str();
  common.add_to(cmd);
  static DisturbanceOptions disturbances;
  disturbances.add_to(cmd, true);
  cmd->callback([] {
    disturbances.append_sets(common.sets);
    Config cfg = common.load();
    require_jobs(cfg, jobs);
    if (!families.empty()) {
      eval::check_run_parameters(cfg);  // every run's parameters, before the suite starts
      g_exit_code = bench_families(cfg, families, instances, map, seeds, out_dir);
      return;
    }
    // The suite, checked before anything runs.
    std::vector<eval::SuiteCourse> courses;
    for (const eval::SuiteCourse& k : eval::load_bench_suite_courses(cfg))
      if (only.empty() || std::find(only.begin(), only.end(), k.terrain) != only.end())
        courses.push_back(k);
    if (courses.empty()) throw_input_error("--course", 0, "", "matches no course of bench.courses");
    if (map != "exact" && map != "sensed")
      throw_input_error("--map", 0, "", "'" + map + "' is not exact or sensed");
    const std::vector<std::string> planners = parse_planners(planner);
    if (seeds.empty()) seeds = cfg.get<std::vector<int>>("bench.seeds");
    check_seeds(cfg, seeds);
    const Shard shard = parse_shard(shard_text);
    // The disturbances checked before anything runs (the runs may be other processes).
    (void)eval::model_error(cfg);
    for (const eval::SuiteCourse& k : courses)
      (void)eval::push_campaign(cfg, k.terrain, k.goal, seeds.front());
    require_writable_dir("--out", out_dir);
    eval::check_run_parameters(cfg);  // every run's parameters, before the suite starts
    // A run's seed goes to the parameters that draw random numbers (report.seed_keys: the
    // CMA-ES seed, the depth noise on the sensed map), as in `quadstep report`; a planner and map
    // that draw none run once.
    const eval::SeedKeys seed_keys = eval::SeedKeys::load(cfg);
    const auto all = eval::expand_suite(planners, {map}, courses, seeds, &seed_keys);
    const auto runs = shard.select(all);
    const int total = static_cast<int>(runs.size());
    std::printf("bench: %zu course(s) x %zu seed(s) x %zu planner(s), map %s%s\n", courses.size(),
                seeds.size(), planners.size(), map.c_str(),
                shard.count > 1 ? (", slice " + shard_text).c_str() : "");
    std::fflush(stdout);
    SuiteExec ex;
    ex.jobs = jobs;
    ex.config_dir = common.config_dir;
    ex.sets = common.sets;
    ex.work_dir = std::filesystem::path(out_dir) / "runs";
    double weight = 0;
    for (const auto& r : runs) weight += r.course.duration;
    Progress progress(weight);
    int k = 0;
    const auto records =
        run_suite(runs, cfg, ex, [&](const eval::SuiteRun& r, const nlohmann::json& j) {
          const bool ok = j.value("crossed", false);
          std::string what = ok ? "crossed" : "FAILED";
          if (j.contains("error")) what += " (" + j["error"].get<std::string>() + ")";
          std::printf(
              "[%d/%d] %-16s %-9s seed %-3d %s  fell %s, CoM x %.2f of %.2f, %d footholds, max "
              "cost "
              "%.3f, walking %.3f m/s (whole run %.3f), planning median %.0f / max %.0f ms, wall "
              "%.1f s; %s\n",
              ++k, total, r.course.terrain.c_str(), r.planner.c_str(), r.seed, what.c_str(),
              j.value("fell", false) ? "yes" : "no", j.value("x_end", 0.0), j.value("goal_x", 0.0),
              j.value("footholds", 0), j.value("max_touchdown_cost", 0.0), walking_speed(j),
              j.value("average_speed_mps", 0.0),
              j.value("plan_median_ms", 0.0), j.value("plan_max_ms", 0.0),
              j.value("wall_time_s", 0.0), progress.finished(r.course.duration).c_str());
          std::fflush(stdout);
        });
    // The table: a row per course and planner, ranges over the seeds; bench.md as the README's
    // results table, one table per course with the planners side by side when more than one ran.
    auto range = [](std::vector<double> v, const char* fmt) {
      if (v.empty()) return std::string("-");
      std::sort(v.begin(), v.end());
      char a[32], b[32];
      std::snprintf(a, sizeof a, fmt, v.front());
      std::snprintf(b, sizeof b, fmt, v.back());
      return std::string(a) == b ? std::string(a) : std::string(a) + "–" + b;
    };
    struct Row {
      int crossed = 0, n = 0;
      double worst = 0, plan_max = 0;
      std::vector<double> medians, footholds, speeds, walking, totals;
    };
    std::map<std::pair<std::string, std::string>, Row> rows;
    int crossed_all = 0;
    nlohmann::json list = nlohmann::json::array();
    for (const auto& j : records) {
      Row& row = rows[{j.value("course", std::string()), j.value("planner", std::string())}];
      const bool ok = j.value("crossed", false);
      ++row.n;
      row.crossed += ok;
      crossed_all += ok;
      if (!j.contains("error")) {
        row.worst = std::max(row.worst, j.value("max_touchdown_cost", 0.0));
        row.plan_max = std::max(row.plan_max, j.value("plan_max_ms", 0.0));
        row.medians.push_back(j.value("plan_median_ms", 0.0));
        row.footholds.push_back(j.value("footholds", 0.0));
        row.speeds.push_back(j.value("average_speed_mps", 0.0));
        row.walking.push_back(walking_speed(j));
        row.totals.push_back(j.value("plan_total_ms", 0.0));
      }
      list.push_back(j);
    }
    std::printf("\n%-16s %-9s %-9s %10s %12s %12s %12s\n", "course", "planner", "crossed",
                "max cost", "walk med m/s", "plan med ms", "plan max ms");
    auto median = [](std::vector<double> v) {
      if (v.empty()) return 0.0;
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    std::string md_rows;
    for (const auto& c : courses) {
      std::string name = c.terrain;
      std::replace(name.begin(), name.end(), '_', ' ');
      if (c.goal) name += " (to x " + range({*c.goal}, "%.2f") + ")";
      std::string per_course;
      for (const auto& p : planners) {
        Row& row = rows[{c.name, p}];
        std::printf("%-16s %-9s %3d of %-3d %10.3f %12.3f %12.0f %12.0f\n", c.terrain.c_str(),
                    p.c_str(), row.crossed, row.n, row.worst, median(row.walking),
                    median(row.medians), row.plan_max);
        const std::string cells =
            std::to_string(row.crossed) + " of " + std::to_string(row.n) + " | " +
            range(row.footholds, "%.0f") + " | " + range(row.walking, "%.3f") + " m/s | " +
            range(row.speeds, "%.3f") + " m/s | " +
            range(row.medians, "%.0f") + " / " + range({row.plan_max}, "%.0f") + " ms | " +
            range(row.totals, "%.0f") + " ms | " + range({row.worst}, "%.2f") + " |\n";
        if (planners.size() == 1)
          md_rows += "| " + name + " | " + cells;
        else
          per_course += "| " + p + " | " + cells;
      }
      if (planners.size() > 1)
        md_rows += "\n**" + name +
                   "**\n\n| planner | crossed | footholds | walking speed | whole-run speed | "
                   "planning per cycle, median / max | planning per course | highest touch-down "
                   "|\n|---|---|---|---|---|---|---|---|\n" +
                   per_course;
    }
    std::printf("\nbench: %d of %d runs crossed\n", crossed_all, total);
    std::filesystem::create_directories(out_dir);
    const nlohmann::json j = {
        {"suite", eval::suite_description(planners, {map}, courses, seeds, all.size())},
        {"shard", shard.count > 1 ? nlohmann::json(shard_text) : nlohmann::json(nullptr)},
        {"runs", list},
        {"crossed", crossed_all},
        {"runs_total", total}};
    write_file_atomic(std::filesystem::path(out_dir) / "bench.json", j.dump(2) + "\n");
    std::string seed_list, planner_list;
    for (int seed : seeds) seed_list += (seed_list.empty() ? "" : ",") + std::to_string(seed);
    for (const auto& p : planners) planner_list += (planner_list.empty() ? "" : " and ") + p;
    const std::string head =
        "`quadstep bench" + std::string(map == "exact" ? "" : " --map " + map) +
        (planners.size() == 1 && planners[0] == "coupled" ? "" : " --planner " + planner) +
        " --seeds " + seed_list + "`, " + (map == "exact" ? "exact terrain" : "sensed map") +
        ", the " + planner_list + " planner" + (planners.size() > 1 ? "s" : "") + ": " +
        std::to_string(crossed_all) + " of " + std::to_string(total) + " runs crossed.\n";
    const std::string md =
        planners.size() == 1
            ? head + "\n| course, seeds " + seed_list +
                  " | crossed | footholds | walking speed | whole-run speed | planning per cycle, "
                  "median / max | planning per course | highest touch-down "
                  "|\n|---|---|---|---|---|---|---|---|\n" +
                  md_rows
            : head + md_rows;
    write_file_atomic(std::filesystem::path(out_dir) / "bench.md", md);
    std::printf("wrote %s/bench.json and bench.md\n", out_dir.c_str());
    g_exit_code = crossed_all == total ? 0 : 3;
  });
}

}  // namespace

void register_commands(CLI::App& app) {
  add_run(app);
  add_terrains(app);
  add_demo(app);
  add_map_command(app);
  add_plan_command(app);
  add_bench(app);
  add_report_command(app);
}

int exit_code() { return g_exit_code; }

}  // namespace quadstep::apps
