#include "apps/commands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
#include "quadstep/eval/run_pictures.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/eval/touchdowns.h"
#include "quadstep/sim/renderer.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::apps {
namespace {

int g_exit_code = 0;

// Options every subcommand that loads parameters shares.
struct CommonOptions {
  std::string config_dir;
  std::vector<std::string> sets;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--config", config_dir, "Parameter folder (default: config/ of the data root)");
    cmd->add_option("--set", sets, "Override one parameter: section.key=value (repeatable)");
  }
  Config load() const {
    Config cfg = config_dir.empty() ? Config::load_default() : Config::load_dir(config_dir);
    for (const auto& s : sets) cfg.set(s);
    return cfg;
  }
};

// "T,FX,FY,DURATION" → a push on the trunk.
sim::Push parse_push(const std::string& text) {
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
  if (v.size() != 4 || v[3] <= 0 || v[0] < 0)
    throw_input_error("--push", 0, "",
                      "'" + text + "' is not T,FX,FY,DURATION with T >= 0, DURATION > 0");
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

void add_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run",
                                 "Simulate the robot on a terrain in closed loop and write "
                                 "metrics.json and log.csv");
  static eval::ScenarioOptions opt;
  static CommonOptions common;
  static std::string out_dir;
  static std::vector<std::string> pushes;
  static double wbc_rate = 0.0;
  static double goal = NAN;
  cmd->add_option("--terrain", opt.terrain,
                  "Built-in terrain name (see `quadstep terrains`) or a YAML file")
      ->required();
  cmd->add_option(
         "--controller", opt.controller,
         "wbc (whole-body QP controller) or stand (joint PD + gravity compensation placeholder)")
      ->capture_default_str();
  cmd->add_option(
         "--planner", opt.planner,
         "none (stand still), scripted (crawl to --goal) or coupled (CMA-ES planner, Sec. IV)")
      ->capture_default_str();
  cmd->add_option("--duration", opt.duration, "Simulated seconds (upper bound)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--map", opt.map,
                  "Terrain of the coupled planner: exact (ground truth) or sensed (the terrain "
                  "map built from the depth sensor while it walks, config/mapping.yaml loop.*)")
      ->capture_default_str();
  cmd->add_option("--goal", goal, "Goal x in metres (default: the terrain's goal)");
  cmd->add_option("--push", pushes, "Push on the trunk: T,FX,FY,DURATION (s, N, N, s); repeatable");
  cmd->add_option("--wbc-rate", wbc_rate,
                  "Controller update rate in Hz (default: sim.control_rate_hz)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", out_dir, "Output folder for metrics.json and log.csv")->required();
  common.add_to(cmd);
  static double frames_period = 0.0;
  static bool no_pictures = false;
  cmd->add_option("--frames", frames_period,
                  "Render a frame of the robot every this many simulated seconds into OUT/frames "
                  "(needs a display, e.g. xvfb-run; skipped with a message otherwise)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-pictures", no_pictures,
                "Skip tracking.png, torques.png and top_view.png (and top_view_sensed.png)");
  cmd->callback([] {
    const Config cfg = common.load();
    for (const auto& p : pushes) opt.pushes.push_back(parse_push(p));
    if (wbc_rate > 0) opt.control_rate_hz = wbc_rate;
    if (std::isfinite(goal)) opt.goal_x = goal;
    eval::Scenario scenario(opt, cfg);
    // Rendered frames, when a display is there.
    std::unique_ptr<sim::Renderer> renderer;
    std::unique_ptr<sim::FrameWriter> frames;
    if (frames_period > 0) {
      renderer = std::make_unique<sim::Renderer>(scenario.world().model());
      if (renderer->available()) {
        frames = std::make_unique<sim::FrameWriter>(
            *renderer, std::filesystem::path(out_dir) / "frames", frames_period);
      } else {
        std::printf("frames skipped: %s\n", renderer->unavailable_reason().c_str());
      }
    }
    // Executed footholds, costed on the exact terrain (as the closed-loop tests count them).
    eval::TouchdownDetector touchdowns(scenario.terrain());
    const eval::ScenarioResult r = scenario.run([&](const sim::StepSample& s) {
      if (frames) frames->maybe_write(s.world.data());
      touchdowns.update(s.state.t, s.world);
    });
    eval::RunMetrics metrics = r.metrics;
    metrics.touchdowns = static_cast<long>(touchdowns.touchdowns().size());
    metrics.max_touchdown_cost = touchdowns.max_cost();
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
    std::printf("wrote %s/metrics.json and log.csv", out_dir.c_str());
    if (!no_pictures && !r.csv.empty()) {
      eval::RunPictureOptions pictures;
      pictures.torque_limit = scenario.model().torque_limit().maxCoeff();
      if (scenario.pipeline()) pictures.sensed_map = &scenario.planning_terrain();
      eval::write_run_pictures(out_dir, r.csv, scenario.terrain(), pictures);
      std::printf(", tracking.png, torques.png, top_view.png%s",
                  pictures.sensed_map ? ", top_view_sensed.png" : "");
    }
    if (frames) std::printf(", %d frames in frames/", frames->frames_written());
    std::printf("\n");
    // A run whose robot fell is a failed run: exit code 3 (bad input is 2).
    g_exit_code = r.metrics.fell ? 3 : 0;
  });
}

void add_terrains(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("terrains", "List the built-in terrains with a one-line description");
  cmd->callback([] {
    for (const auto& name : terrain::TerrainSpec::builtin_names()) {
      const terrain::TerrainSpec t = terrain::TerrainSpec::load(name);
      std::printf("%-16s %s\n", name.c_str(), t.description().c_str());
    }
  });
}

void add_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "The main scenarios: HyQ standing on every built-in terrain (a table), then the "
      "whole-body controller crawling 3 m on flat ground, then the coupled planner "
      "and the WBC crossing the stepping stones");
  static CommonOptions common;
  static double duration = 5.0;
  static std::string out_dir = "out/demo";
  cmd->add_option("--duration", duration, "Simulated seconds of standing per terrain")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--out", out_dir, "Output folder (one subfolder per run)")->capture_default_str();
  common.add_to(cmd);
  cmd->callback([] {
    const Config cfg = common.load();
    int fails = 0;
    std::printf("1) Standing %.0f s on every built-in terrain (stand controller)\n\n", duration);
    std::printf("%-16s %-12s %-12s %-8s %s\n", "terrain", "base h min", "base h max", "RTF",
                "fell");
    for (const auto& name : terrain::TerrainSpec::builtin_names()) {
      eval::ScenarioOptions opt;
      opt.terrain = name;
      opt.duration = duration;
      const eval::ScenarioResult r = eval::run_scenario(opt, cfg);
      eval::write_run_outputs(std::filesystem::path(out_dir) / ("stand_" + name), r.metrics, r.csv);
      std::printf("%-16s %-12.3f %-12.3f %-8.1f %s\n", name.c_str(), r.metrics.base_height_min,
                  r.metrics.base_height_max, r.metrics.real_time_factor,
                  r.metrics.fell ? "FELL" : "no");
      std::fflush(stdout);
      fails += r.metrics.fell ? 1 : 0;
    }

    std::printf(
        "\n2) Crawling 3 m on flat ground (scripted crawl, whole-body controller at %.0f Hz)\n\n",
        cfg.get_positive("sim.control_rate_hz"));
    eval::ScenarioOptions crawl;
    crawl.terrain = "flat";
    crawl.controller = "wbc";
    crawl.planner = "scripted";
    crawl.duration = 60.0;
    crawl.goal_x = 3.0;
    const eval::ScenarioResult r = eval::run_scenario(crawl, cfg);
    const auto dir = std::filesystem::path(out_dir) / "crawl_flat";
    eval::write_run_outputs(dir, r.metrics, r.csv);
    const auto& m = r.metrics;
    std::printf("  fell %s, walked %.2f m in %.1f s, CoM error rms %.1f mm / max %.1f mm\n",
                m.fell ? "YES" : "no", m.distance_x, m.sim_time, 1e3 * m.com_error_rms,
                1e3 * m.com_error_max);
    std::printf(
        "  max stance slip %.1f mm, torque-limit violations %ld, friction-cone violations %ld, "
        "QP failures %ld\n",
        1e3 * m.max_slip, m.torque_limit_violations, m.friction_cone_violations,
        m.controller_failures);
    std::printf("  WBC tick median %.0f us, p99 %.0f us; real-time factor %.1f\n", m.tick_median_us,
                m.tick_p99_us, m.real_time_factor);
    std::printf("  outputs in %s/\n", dir.c_str());
    fails += m.fell ? 1 : 0;
    // 3) The coupled planner + WBC on the stepping stones in closed loop (cmd_plan.cc).
    fails += run_coupled_demo(cfg, out_dir);
    std::printf("\n%s\n",
                fails == 0 ? "demo: all three parts succeeded" : "demo: some runs FAILED");
    g_exit_code = fails == 0 ? 0 : 3;
  });
}

// The closed-loop suite (config/bench.yaml): every course at every seed, a line per run as it
// ends, a table per course, and OUT/bench.json. Exit code 0 when every run crossed, 3 otherwise.
void add_bench(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench",
      "The closed-loop suite: the coupled planner and the WBC on every course of "
      "config/bench.yaml at every solver seed; prints each run and a table, writes bench.json");
  static CommonOptions common;
  static std::string out_dir = "out/bench";
  static std::vector<int> seeds;
  static std::vector<std::string> only;
  static std::string map = "exact";
  cmd->add_option("--seeds", seeds, "Solver seeds, e.g. 1,2,3 (default: bench.seeds)")
      ->delimiter(',');
  cmd->add_option("--course", only, "Run only this course (terrain name); repeatable");
  cmd->add_option("--map", map, "Terrain of the planner: exact or sensed (as run --map)")
      ->capture_default_str();
  cmd->add_option("--out", out_dir, "Output folder for bench.json")->capture_default_str();
  common.add_to(cmd);
  cmd->callback([] {
    Config cfg = common.load();
    // The suite, checked before anything runs.
    std::vector<eval::BenchCourse> courses;
    for (const eval::BenchCourse& k : eval::load_bench_courses(cfg))
      if (only.empty() || std::find(only.begin(), only.end(), k.terrain) != only.end())
        courses.push_back(k);
    if (courses.empty()) throw_input_error("--course", 0, "", "matches no course of bench.courses");
    if (seeds.empty()) seeds = cfg.get<std::vector<int>>("bench.seeds");
    const double margin = cfg.get_positive("bench.goal_margin");
    const int total = static_cast<int>(courses.size() * seeds.size());
    std::printf("bench: %zu course(s) x %zu seed(s), map %s\n", courses.size(), seeds.size(),
                map.c_str());
    nlohmann::json runs = nlohmann::json::array();
    int crossed_all = 0, k = 0;
    std::vector<std::string> table;
    for (const eval::BenchCourse& c : courses) {
      int crossed = 0;
      double worst = 0, plan_max = 0;
      std::vector<double> medians;
      for (int seed : seeds) {
        Config run_cfg = cfg;
        run_cfg.set("coupled.solver.seed=" + std::to_string(seed));
        eval::ScenarioOptions o;
        o.terrain = c.terrain;
        o.duration = c.duration;
        o.goal_x = c.goal;
        o.log = false;
        o.map = map;
        const eval::CourseRun r = eval::run_course(o, run_cfg);
        const eval::RunMetrics& m = r.result.metrics;
        const bool ok = r.crossed(margin);
        crossed += ok;
        worst = std::max(worst, r.max_touchdown_cost());
        plan_max = std::max(plan_max, r.plan_max_ms());
        medians.push_back(r.plan_median_ms());
        const auto [err_median, err_max] = r.foothold_error();
        std::printf(
            "[%d/%d] %-16s seed %-3d %s  fell %s, CoM x %.2f of %.2f, %zu footholds, max cost "
            "%.3f, %.3f m/s (steady %.3f), planning median %.0f / max %.0f ms, wall %.1f s\n",
            ++k, total, c.terrain.c_str(), seed, ok ? "crossed" : "FAILED", m.fell ? "yes" : "no",
            r.x_end, r.goal_x, r.touchdowns.size(), r.max_touchdown_cost(), m.average_speed,
            r.steady_speed(), r.plan_median_ms(), r.plan_max_ms(), m.wall_time);
        std::fflush(stdout);
        runs.push_back({{"terrain", c.terrain},
                        {"seed", seed},
                        {"map", map},
                        {"crossed", ok},
                        {"fell", m.fell},
                        {"planner_reached", r.planner_reached},
                        {"x_end", r.x_end},
                        {"goal_x", r.goal_x},
                        {"footholds", r.touchdowns.size()},
                        {"max_touchdown_cost", r.max_touchdown_cost()},
                        {"foothold_error_median_m", err_median},
                        {"foothold_error_max_m", err_max},
                        {"average_speed_mps", m.average_speed},
                        {"steady_speed_mps", r.steady_speed()},
                        {"controller_failures", m.controller_failures},
                        {"plan_cycles", r.cycle_seconds.size()},
                        {"plan_median_ms", r.plan_median_ms()},
                        {"plan_max_ms", r.plan_max_ms()},
                        {"sim_time_s", m.sim_time},
                        {"wall_time_s", m.wall_time}});
      }
      crossed_all += crossed;
      std::sort(medians.begin(), medians.end());
      char line[256];
      std::snprintf(line, sizeof line, "%-16s %3d of %-3zu %10.3f %12.0f %12.0f", c.terrain.c_str(),
                    crossed, seeds.size(), worst, medians[medians.size() / 2], plan_max);
      table.push_back(line);
    }
    std::printf("\n%-16s %-9s %10s %12s %12s\n", "course", "crossed", "max cost",
                "plan med ms", "plan max ms");
    for (const auto& l : table) std::printf("%s\n", l.c_str());
    std::printf("\nbench: %d of %d runs crossed\n", crossed_all, total);
    std::filesystem::create_directories(out_dir);
    const nlohmann::json j = {{"runs", runs}, {"crossed", crossed_all}, {"runs_total", total}};
    write_file_atomic(std::filesystem::path(out_dir) / "bench.json", j.dump(2) + "\n");
    std::printf("wrote %s/bench.json\n", out_dir.c_str());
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
}

int exit_code() { return g_exit_code; }

}  // namespace quadstep::apps
