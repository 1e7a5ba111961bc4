// `quadstep map`: the robot stands at the start of a terrain and scans it with the depth sensor
// (the pan/tilt sweep of Sec. III); the occupancy map and the terrain costmap are built as in
// the closed loop, then written as pictures (height, cost, slope: the paper's Fig. 4/8/12 views)
// and compared with the exact terrain.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "apps/input_checks.h"
#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/mapping/depth_sensor.h"
#include "quadstep/mapping/map_accuracy.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/mapping/terrain_map.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/terrain/terrain_family.h"
#include "quadstep/viz/grid_image.h"

namespace quadstep::apps {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct MapOptions {
  std::string terrain;
  std::vector<std::string> families;
  std::string instances = "1..10";
  bool approach = false;
  double speed = 0.08;
  double reach = 1.2;
  double scan_time = 2.0;
  std::string out_dir;
  std::string config_dir;
  std::vector<std::string> sets;
};

// One layer as a picture with its colour bar, the robot's base and a legend.
void write_layer(const mapping::TerrainMap& map, mapping::Layer layer, double scale_to_unit,
                 const viz::ColorScale& fixed, bool fit, const std::string& title,
                 const std::string& bar, const Vec2& base, const std::filesystem::path& file) {
  std::vector<float> values;
  map.export_layer(layer, values);
  if (scale_to_unit != 1.0)
    for (float& v : values) v = static_cast<float>(v * scale_to_unit);
  viz::GridLayer g;
  g.nx = map.nx();
  g.ny = map.ny();
  g.origin = map.cell_center(map.origin_ix(), map.origin_iy());
  g.resolution = map.resolution();
  g.values = values;
  const viz::ColorScale scale = fit ? viz::ColorScale::fit(fixed.map, values) : fixed;
  viz::GridImage img(g, scale, {title, bar});
  img.marker(base, viz::colors::kRed, viz::Marker::kCross, 14.0);
  img.legend({{"robot base", viz::colors::kRed, true, viz::Marker::kCross},
              {"unknown", viz::kUnknownColor, true, viz::Marker::kSquare}});
  img.write_png(file);
}

void write_pictures(const mapping::TerrainMap& map, const std::string& what, const Vec2& base,
                    const std::filesystem::path& dir, const std::string& prefix) {
  write_layer(map, mapping::Layer::kHeight, 1.0, {viz::ColorMap::kViridis, 0, 1}, true,
              what + ": height", "height [m]", base, dir / (prefix + "height.png"));
  write_layer(map, mapping::Layer::kCost, 1.0, {viz::ColorMap::kGreyCost, 0, 1}, false,
              what + ": cost (Sec. III-A, Table I)", "cost", base, dir / (prefix + "cost.png"));
  write_layer(map, mapping::Layer::kSlope, kRadToDeg, {viz::ColorMap::kSlope, 0, 45}, false,
              what + ": slope", "slope [deg]", base, dir / (prefix + "slope.png"));
}

void print_comparison(const char* what, const mapping::MapComparison& c) {
  std::printf(
      "%s: %d cells seen, %.1f %% of heights within 1 cm (median %.1f mm, p95 %.1f mm), %.1f %% "
      "of costs within 0.1; cheaper than exact by > 0.2: %d edge/gap cells (of %d), %d next to "
      "one, %d other\n",
      what, c.height.seen, 100.0 * c.height.fraction, 1e3 * c.height.median_error,
      1e3 * c.height.p95_error, 100.0 * c.cost_fraction, c.cheaper.edge, c.edge_cells,
      c.cheaper.near_edge, c.cheaper.other);
}

// One terrain: stand at the start and scan for `scan_time` (the closed loop's start), optionally
// the scripted approach to the goal; the pictures (built-in terrain only) and the figures of the
// standing map and, with the approach, of the whole course.
struct TerrainFigures {
  mapping::MapComparison standing, course;
};

TerrainFigures map_terrain(const MapOptions& opt, const Config& cfg, const std::string& terrain,
                           bool pictures) {
  // The robot stands (stand controller, no planner) while the sensor scans at its own rate.
  eval::ScenarioOptions so;
  so.terrain = terrain;
  so.controller = "stand";
  so.planner = "none";
  so.duration = opt.scan_time;
  so.log = false;
  eval::Scenario scenario(so, cfg);
  const terrain::TerrainSpec& spec = scenario.terrain();
  // The closed loop's mapping chain (mapping::TerrainPipeline), scanning at the sensor rate.
  mapping::TerrainPipelineParams pp = mapping::TerrainPipelineParams::from_config(cfg, &spec);
  const double loop_period = pp.scan_period;
  pp.scan_period = 1.0 / pp.sensor.rate_hz;
  mapping::TerrainPipeline pipeline(pp);
  const mapping::TerrainMap& map = pipeline.map();
  std::vector<double> ms;
  ms.reserve(static_cast<size_t>(opt.scan_time * pp.sensor.rate_hz) + 2);
  mapping::Pose base;
  double t_end = 0.0;
  const auto result = scenario.run([&](const sim::StepSample& s) {
    const mapping::Pose pose = mapping::base_pose_from_q(s.state.q);
    if (!pipeline.maybe_scan(s.world.model(), s.world.data(), pose, pose, s.state.t)) return;
    base = pose;
    t_end = s.state.t;
    ms.push_back(pipeline.last_scan_ms());
  });
  const long points = pipeline.points();
  if (ms.empty()) throw_input_error("--scan-time", 0, "", "too short for one scan");
  TerrainFigures f;
  // The standing map within the planner's reach of the base (beyond it a single sweep still
  // leaves cheap rims that the nearer scans price).
  mapping::MapAccuracyParams near;
  near.center = base.position.head<2>();
  near.range = opt.reach;
  f.standing = mapping::compare_maps(map, spec, &pipeline.planning_map(), near);

  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  std::printf("%s: %zu scans of %d rays in %.1f s (%.0f points/scan, fell=%s)\n",
              spec.name().c_str(), ms.size(), pipeline.sensor().rays(), opt.scan_time,
              static_cast<double>(points) / ms.size(), result.metrics.fell ? "true" : "false");
  std::printf("scan + insert + update: median %.1f ms, max %.1f ms\n", sorted[sorted.size() / 2],
              sorted.back());
  print_comparison("standing map within --reach (planner's view)", f.standing);

  if (pictures) {
    // The exact terrain's layers over the same area, the oracle.
    mapping::TerrainMap exact(pp.terrain);
    exact.shift_to(map.origin_ix(), map.origin_iy());
    exact.fill_from_model(spec);
    const std::filesystem::path dir(opt.out_dir);
    write_pictures(map, spec.name() + " sensed", base.position.head<2>(), dir, "");
    write_pictures(exact, spec.name() + " exact", base.position.head<2>(), dir, "exact_");
    std::printf("wrote %s/{height,cost,slope}.png and exact_{height,cost,slope}.png\n",
                opt.out_dir.c_str());
  }
  if (opt.approach) {
    // The scripted approach at the loop's scan period, then the whole course from the
    // occupancy map (every column it holds), in the planner's view.
    const terrain::TerrainModel& exact = spec;
    const double ground = exact.height(base.position.x(), base.position.y());
    const double stand = base.position.z() - (std::isfinite(ground) ? ground : 0.0);
    const int n =
        mapping::scan_approach(pipeline, scenario.world().model(), scenario.world().data(), exact,
                               base, stand, spec.goal().x(), opt.speed, loop_period, t_end);
    const mapping::TerrainMap course =
        mapping::course_map(pipeline.occupancy(), pp.terrain, spec.start().x - 1.0,
                            spec.goal().x() + 0.5, spec.start().y - 1.25, spec.start().y + 1.25);
    const mapping::PlanningMap view(course, pp.unknown_margin);
    f.course = mapping::compare_maps(course, spec, &view);
    std::printf("approach: %d scans every %.2f s at %.2f m/s to x %.2f\n", n, loop_period,
                opt.speed, spec.goal().x());
    print_comparison("whole course after the approach (planner's view)", f.course);
  }
  return f;
}

}  // namespace

void add_map_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "map",
      "Stand at the start of a terrain, scan it with the depth sensor, build the terrain "
      "map and write height/cost/slope pictures with its accuracy against the exact terrain; "
      "with --family, the accuracy over family instances (a table, OUT/accuracy.json)");
  static MapOptions opt;
  cmd->add_option("--terrain", opt.terrain,
                  "Built-in terrain name (see `quadstep terrains`) or a YAML file");
  cmd->add_option("--family", opt.families,
                  "Terrain families instead (names of terrains/families/ or files; repeatable)");
  cmd->add_option("--instances", opt.instances, "With --family: instances, e.g. 1..10 or 1,4,7")
      ->capture_default_str();
  cmd->add_flag("--approach", opt.approach,
                "After the standing scan, carry the sensor along the course to the goal (one "
                "scan per mapping.loop.scan_period, no walking) and compare the whole course");
  cmd->add_option("--speed", opt.speed,
                  "Speed of the approach, m/s (run.limits.min_approach_speed to "
                  "max_approach_speed)")
      ->capture_default_str();
  cmd->add_option("--reach", opt.reach,
                  "The standing map's figures over the cells within this of the base, m (the "
                  "planner's reach: two cycles of footholds; at most run.limits.max_reach)")
      ->capture_default_str();
  cmd->add_option("--scan-time", opt.scan_time,
                  "Simulated seconds of scanning (the sweep is 1 Hz; at most "
                  "run.limits.max_duration)")
      ->capture_default_str();
  cmd->add_option("--out", opt.out_dir, "Output folder for the pictures")->required();
  cmd->add_option("--config", opt.config_dir,
                  "Parameter folder (default: config/ of the data root)");
  cmd->add_option("--set", opt.sets, "Override one parameter: section.key=value (repeatable)");
  cmd->callback([] {
    Config cfg = load_config(opt.config_dir, opt.sets);
    auto limit = [&](const std::string& name) { return cfg.get_positive("run.limits." + name); };
    require_in("--scan-time", opt.scan_time, 0.0, limit("max_duration"), true, "s",
               "run.limits.max_duration");
    require_in("--speed", opt.speed, limit("min_approach_speed"), limit("max_approach_speed"),
               false, "m/s", "run.limits.min_approach_speed, max_approach_speed");
    require_in("--reach", opt.reach, 0.0, limit("max_reach"), true, "m", "run.limits.max_reach");
    if (opt.terrain.empty() == opt.families.empty())
      throw_input_error("--terrain", 0, "", "give either --terrain or --family");
    // Families: every instance, checked (and bounded in number) before anything runs.
    std::vector<std::uint64_t> ids;
    std::vector<terrain::TerrainFamily> families;
    if (opt.terrain.empty()) {
      ids = eval::parse_instances(opt.instances, "--instances");
      require_count("--instances", ids.size(),
                    cfg.get_int_in("run.limits.max_seeds", 1, 1'000'000), "run.limits.max_seeds");
      for (const std::string& name : opt.families)
        families.push_back(terrain::TerrainFamily::load(name));
    } else {
      terrain::TerrainSpec::load(opt.terrain, "--terrain");
    }
    require_writable_dir("--out", opt.out_dir);
    const std::filesystem::path dir(opt.out_dir);
    std::filesystem::create_directories(dir);
    if (!opt.terrain.empty()) {
      map_terrain(opt, cfg, opt.terrain, true);
      return;
    }
    nlohmann::json out = {{"instances", opt.instances},
                          {"approach", opt.approach},
                          {"sets", opt.sets},
                          {"families", nlohmann::json::array()}};
    struct Row {
      std::string name;
      mapping::MapComparison standing, course;
    };
    std::vector<Row> rows;
    for (const terrain::TerrainFamily& fam : families) {
      Row row{fam.name(), {}, {}};
      nlohmann::json per = nlohmann::json::array();
      for (const std::uint64_t id : ids) {
        const terrain::FamilyInstance in = fam.instantiate(id);
        const std::filesystem::path file = dir / "instances" / (in.name + ".yaml");
        std::filesystem::create_directories(file.parent_path());
        write_file_atomic(file, in.yaml);
        const TerrainFigures f = map_terrain(opt, cfg, file.string(), false);
        row.standing.add(f.standing);
        row.course.add(f.course);
        per.push_back({{"instance", in.name},
                       {"standing", mapping::to_json(f.standing)},
                       {"course", mapping::to_json(f.course)}});
      }
      out["families"].push_back({{"family", row.name},
                                 {"standing", mapping::to_json(row.standing)},
                                 {"course", mapping::to_json(row.course)},
                                 {"per_instance", per}});
      rows.push_back(row);
    }
    std::printf("\n%-9s %-9s %9s %7s %9s %10s %10s %8s\n", "family", "map", "seen", "<=1cm",
                "cost<=0.1", "edge cells", "cheap edge", "near/oth");
    for (const Row& r : rows)
      for (const auto& [what, c] :
           {std::pair<const char*, const mapping::MapComparison&>{"standing", r.standing},
            {"course", r.course}}) {
        if (c.cost_cells == 0) continue;
        std::printf("%-9s %-9s %9d %6.1f%% %8.1f%% %10d %10d %4d/%d\n", r.name.c_str(), what,
                    c.height.seen, 100.0 * c.height.fraction, 100.0 * c.cost_fraction, c.edge_cells,
                    c.cheaper.edge, c.cheaper.near_edge, c.cheaper.other);
      }
    write_file_atomic(dir / "accuracy.json", out.dump(2) + "\n");
    std::printf("wrote %s/accuracy.json\n", opt.out_dir.c_str());
  });
}

}  // namespace quadstep::apps
