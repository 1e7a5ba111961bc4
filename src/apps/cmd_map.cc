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
#include <numbers>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/mapping/depth_sensor.h"
#include "quadstep/mapping/occupancy_map.h"
#include "quadstep/mapping/terrain_map.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/viz/grid_image.h"

namespace quadstep::apps {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

struct MapOptions {
  std::string terrain;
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

}  // namespace

void add_map_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "map",
      "Stand at the start of a terrain, scan it with the depth sensor, build the terrain "
      "map and write height/cost/slope pictures with its accuracy against the exact terrain");
  static MapOptions opt;
  cmd->add_option("--terrain", opt.terrain,
                  "Built-in terrain name (see `quadstep terrains`) or a YAML file")
      ->required();
  cmd->add_option("--scan-time", opt.scan_time, "Simulated seconds of scanning (the sweep is 1 Hz)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--out", opt.out_dir, "Output folder for the pictures")->required();
  cmd->add_option("--config", opt.config_dir,
                  "Parameter folder (default: config/ of the data root)");
  cmd->add_option("--set", opt.sets, "Override one parameter: section.key=value (repeatable)");
  cmd->callback([] {
    Config cfg = opt.config_dir.empty() ? Config::load_default() : Config::load_dir(opt.config_dir);
    for (const auto& s : opt.sets) cfg.set(s);
    if (!(opt.scan_time <= 600.0)) throw_input_error("--scan-time", 0, "", "at most 600 s");

    // The robot stands (stand controller, no planner) while the sensor scans at its own rate.
    eval::ScenarioOptions so;
    so.terrain = opt.terrain;
    so.controller = "stand";
    so.planner = "none";
    so.duration = opt.scan_time;
    so.log = false;
    eval::Scenario scenario(so, cfg);
    const terrain::TerrainSpec& spec = scenario.terrain();
    // The closed loop's mapping chain (mapping::TerrainPipeline), scanning at the sensor rate.
    mapping::TerrainPipelineParams pp = mapping::TerrainPipelineParams::from_config(cfg, &spec);
    pp.scan_period = 1.0 / pp.sensor.rate_hz;
    mapping::TerrainPipeline pipeline(pp);
    const mapping::TerrainMap& map = pipeline.map();
    std::vector<double> ms;
    ms.reserve(static_cast<size_t>(opt.scan_time * pp.sensor.rate_hz) + 2);
    Vec2 base = Vec2::Zero();
    const auto result = scenario.run([&](const sim::StepSample& s) {
      const mapping::Pose pose = mapping::base_pose_from_q(s.state.q);
      if (!pipeline.maybe_scan(s.world.model(), s.world.data(), pose, pose, s.state.t)) return;
      base = pose.position.head<2>();
      ms.push_back(pipeline.last_scan_ms());
    });
    const long points = pipeline.points();
    if (ms.empty()) throw_input_error("--scan-time", 0, "", "too short for one scan");

    // The exact terrain's layers over the same area, the oracle.
    mapping::TerrainMap exact(pp.terrain);
    exact.shift_to(map.origin_ix(), map.origin_iy());
    exact.fill_from_model(spec);

    const std::filesystem::path dir(opt.out_dir);
    std::filesystem::create_directories(dir);
    write_pictures(map, spec.name() + " sensed", base, dir, "");
    write_pictures(exact, spec.name() + " exact", base, dir, "exact_");

    const mapping::MapAccuracy acc = mapping::height_accuracy(map, spec, 0.01);
    // Cost agreement on the cells both know.
    int both = 0, close = 0;
    for (int iy = map.origin_iy(); iy < map.origin_iy() + map.ny(); ++iy)
      for (int ix = map.origin_ix(); ix < map.origin_ix() + map.nx(); ++ix) {
        const float a = map.at(mapping::Layer::kCost, ix, iy);
        const float b = exact.at(mapping::Layer::kCost, ix, iy);
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        ++both;
        close += std::abs(a - b) <= 0.1f;
      }
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    std::printf("%s: %zu scans of %d rays in %.1f s (%.0f points/scan, fell=%s)\n",
                spec.name().c_str(), ms.size(), pipeline.sensor().rays(), opt.scan_time,
                static_cast<double>(points) / ms.size(), result.metrics.fell ? "true" : "false");
    std::printf("scan + insert + update: median %.1f ms, max %.1f ms\n", sorted[sorted.size() / 2],
                sorted.back());
    std::printf(
        "heights: %d cells seen of %d, %.1f %% within 1 cm, median error %.1f mm, "
        "p95 %.1f mm\n",
        acc.seen, map.nx() * map.ny(), 100.0 * acc.fraction, 1000.0 * acc.median_error,
        1000.0 * acc.p95_error);
    std::printf("cost: %.1f %% of the %d cells known to both within 0.1 of the exact cost\n",
                both > 0 ? 100.0 * close / both : 0.0, both);
    std::printf("wrote %s/{height,cost,slope}.png and exact_{height,cost,slope}.png\n",
                opt.out_dir.c_str());
  });
}

}  // namespace quadstep::apps
