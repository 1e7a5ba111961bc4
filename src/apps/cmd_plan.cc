// `quadstep plan`: a planner alone (the coupled one of Sec. IV, or the decoupled one of Sec. II-A), from the standing start to the goal:
// writes plan.json (phases, footholds, CoP path, planning times) and a top view (costmap,
// footholds, CoM and CoP paths, support polygons) as PNG.
// --map exact plans on the exact terrain; --map sensed on the terrain map sensed from the
// standing start (eval::Scenario: one pan/tilt sweep, mapping.loop.start_scan_time). Plan-only
// does not move the robot, so that map is all it gets: ground beyond the sensor's reach (about
// 1.8 m ahead of the base) stays unknown, unknown cells are forbidden footholds, and a goal
// beyond it is not reached (the planner holds and gives up). The closed loop (`quadstep run
// --map sensed`) scans as it walks.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/input_checks.h"
#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/run_recorder.h"
#include "quadstep/eval/scenario.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/touchdowns.h"
#include "quadstep/mapping/terrain_pipeline.h"
#include "quadstep/planners/coupled/receding_planner.h"
#include "quadstep/planners/decoupled/decoupled_planner.h"
#include "quadstep/viz/grid_image.h"

namespace quadstep::apps {
namespace {

struct PlanOptions {
  std::string planner = "coupled";
  std::string terrain;
  std::string out_dir = "out/plan";
  std::string config_dir;
  std::vector<std::string> sets;
  std::optional<double> goal_x;
  std::string map = "exact";
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json vec(const Vec2& v) { return {v.x(), v.y()}; }


// The costmap the plan was made on (Sec. III-A; exact or sensed, unknown cells shown as
// unknown) sampled on a 2 cm grid covering `pts` and the goal with a 0.8 m border.
viz::GridImage costmap_view(const terrain::TerrainModel& planned_on, const std::string& map_name,
                            const std::vector<Vec2>& pts, const Vec2& goal,
                            const std::string& title) {
  Vec2 lo(-0.8, -0.8), hi(0.8, 0.8);
  for (const Vec2& p : pts) {
    lo = lo.cwiseMin(p - Vec2(0.8, 0.8));
    hi = hi.cwiseMax(p + Vec2(0.8, 0.8));
  }
  lo.x() = std::min(lo.x(), goal.x() - 0.8);
  hi.x() = std::max(hi.x(), goal.x() + 0.8);
  const double res = 0.02;
  viz::GridLayer g;
  g.nx = static_cast<int>((hi.x() - lo.x()) / res) + 1;
  g.ny = static_cast<int>((hi.y() - lo.y()) / res) + 1;
  g.origin = lo;
  g.resolution = res;
  std::vector<float> values(static_cast<size_t>(g.nx) * g.ny);
  // Outside the exact terrain's extent its cost (1) is drawn; the sensed map's unknown cells
  // (also cost 1 to the planner) are drawn as unknown.
  const bool sensed = map_name == "sensed";
  for (int iy = 0; iy < g.ny; ++iy)
    for (int ix = 0; ix < g.nx; ++ix) {
      const double x = lo.x() + ix * res, y = lo.y() + iy * res;
      values[iy * g.nx + ix] = !sensed || planned_on.known(x, y)
                                   ? static_cast<float>(planned_on.cost(x, y))
                                   : std::numeric_limits<float>::quiet_NaN();
    }
  g.values = values;
  return viz::GridImage(g, {viz::ColorMap::kGreyCost, 0, 1}, {title, "cost"});
}

// The CoM path of a plan, every 50 ms.
std::vector<Vec2> com_path(const plan::MotionPlan& plan) {
  std::vector<Vec2> com;
  for (double s = plan.t_start(); s <= plan.t_end(); s += 0.05) {
    plan::Reference r;
    plan.sample(s, r);
    com.push_back(r.com_pos.head<2>());
  }
  return com;
}

// The top view of a coupled plan: costmap, support polygons, CoM and CoP paths, footholds.
void write_top_view(const terrain::TerrainSpec& t, const terrain::TerrainModel& planned_on,
                    const std::string& map_name, const planners::coupled::RecedingPlanner& rp,
                    const Vec2& goal, const std::filesystem::path& file) {
  const std::vector<Vec2> com = com_path(rp.plan());
  viz::GridImage img = costmap_view(
      planned_on, map_name, com, goal,
      t.name() + ": coupled plan (Sec. IV) on the " + map_name + " costmap");
  const bool sensed = map_name == "sensed";
  for (const auto& poly : rp.support_polygons()) img.polygon(poly, viz::colors::kGreen, 0.04, 1.0);
  img.path(com, viz::colors::kBlue, 2.0);
  std::vector<Vec2> cop;
  for (const auto& [time, p] : rp.cop_path()) cop.push_back(p);
  img.path(cop, viz::colors::kOrange, 1.5);
  for (const auto& td : rp.touchdowns())
    img.marker(td.pos.head<2>(), td.cost < 0.8 ? viz::colors::kPurple : viz::colors::kRed,
               viz::Marker::kDisc, 7.0);
  img.marker(goal, viz::colors::kRed, viz::Marker::kCross, 14.0);
  std::vector<viz::LegendEntry> legend = {
      {"support polygons", viz::colors::kGreen},
      {"CoM path", viz::colors::kBlue},
      {"CoP path", viz::colors::kOrange},
      {"footholds", viz::colors::kPurple, true, viz::Marker::kDisc},
      {"goal", viz::colors::kRed, true, viz::Marker::kCross}};
  if (sensed)
    legend.push_back({"unknown (cost 1)", viz::kUnknownColor, true, viz::Marker::kSquare});
  img.legend(legend);
  img.write_png(file);
}


// `plan --planner decoupled`: the decoupled planner (Sec. II-A) from the standing start to the
// goal. plan.json: the body path, the search (expansions, states, ε and bound per iteration), the
// footholds with their costs, the phases and the planning times per stage; plan.png: the states
// the search reached, the body path, the CoM path and the footholds on the costmap.
void plan_decoupled(const PlanOptions& opt, const Config& cfg, eval::Scenario& sc,
                    const Vec2& goal) {
  const terrain::TerrainSpec& t = sc.terrain();
  const terrain::TerrainModel& planned_on = sc.planning_terrain();
  const planners::CrawlStart s = sc.crawl_start();
  const auto params = planners::decoupled::DecoupledParams::from_config(cfg, sc.model());
  planners::decoupled::DecoupledPlanner planner(params, planned_on);
  const planners::decoupled::DecoupledResult& r = planner.plan(
      planners::decoupled::DecoupledStart::from_preview(
          planners::coupled::preview_start(s.t0, s.com, s.base_rpy, s.feet)),
      goal);

  nlohmann::json j;
  j["terrain"] = t.name();
  j["planner"] = "decoupled";
  j["map"] = opt.map;
  j["reached_goal"] = r.reached_goal;
  if (!r.reached_goal) j["stop_reason"] = r.reason;
  j["goal"] = vec(goal);
  for (const auto& p : r.body_path) j["body_path"].push_back({p.x, p.y, p.yaw});
  nlohmann::json search{{"expansions", r.expansions},
                        {"states", r.states},
                        {"path_cost", r.path_cost},
                        {"bound", r.path_bound}};
  for (const auto& it : r.iterations)
    search["iterations"].push_back({{"epsilon", it.epsilon},
                                    {"cost", it.cost},
                                    {"bound", it.bound},
                                    {"expansions", it.expansions},
                                    {"seconds", it.seconds},
                                    {"complete", it.complete}});
  j["search"] = search;
  double max_cost = 0, max_exact = 0;
  for (const auto& st : r.steps) {
    const double exact = t.cost(st.to.x(), st.to.y());
    j["footholds"].push_back({{"foot", idx(st.foot)},
                              {"from", vec(st.from)},
                              {"pos", vec(st.to)},
                              {"cost", st.cost},
                              {"exact_cost", exact},
                              {"body_pose", st.pose}});
    max_cost = std::max(max_cost, st.cost);
    max_exact = std::max(max_exact, exact);
  }
  j["held"] = r.held;
  j["fallbacks"] = r.fallbacks;
  j["max_touchdown_cost"] = max_cost;
  j["max_touchdown_exact_cost"] = max_exact;
  j["com"] = {{"ok", r.com_ok}, {"final", vec(r.final_com)}};
  j["duration_s"] = r.plan.duration();
  for (const auto& ph : r.plan.phases()) {
    nlohmann::json p{{"t_start", ph.t_start}, {"duration", ph.duration}};
    for (Foot f : kFeet) {
      p["stance"].push_back(ph.stance[idx(f)]);
      p["foot_end"].push_back(vec(ph.foot_end[idx(f)]));
    }
    j["phases"].push_back(p);
  }
  j["planning"] = {{"first_solution_ms", 1e3 * r.seconds_first_solution},
                   {"body_path_ms", 1e3 * r.seconds_path},
                   {"footholds_ms", 1e3 * r.seconds_footholds},
                   {"com_ms", 1e3 * r.seconds_com},
                   {"total_ms", 1e3 * r.seconds_total}};
  const std::filesystem::path dir(opt.out_dir);
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "plan.json", j.dump(2));

  // plan.png
  const std::vector<Vec2> com = com_path(r.plan);
  std::vector<Vec2> pts = com;
  for (const auto& p : r.body_path) pts.emplace_back(p.x, p.y);
  viz::GridImage img = costmap_view(
      planned_on, opt.map, pts, goal,
      t.name() + ": decoupled plan (Sec. II-A) on the " + opt.map + " costmap");
  auto& lattice = planner.lattice();
  for (int id = 0; id < lattice.num_states(); ++id) {
    const auto p = lattice.pose(id);
    img.marker(Vec2(p.x, p.y), viz::colors::kLightGrey, viz::Marker::kSquare, 2.0);
  }
  std::vector<Vec2> body;
  for (const auto& p : r.body_path) body.emplace_back(p.x, p.y);
  img.path(body, viz::colors::kOrange, 2.0);
  img.path(com, viz::colors::kBlue, 2.0);
  for (const auto& st : r.steps)
    img.marker(st.to.head<2>(), st.cost < 0.8 ? viz::colors::kPurple : viz::colors::kRed,
               viz::Marker::kDisc, 7.0);
  img.marker(goal, viz::colors::kRed, viz::Marker::kCross, 14.0);
  std::vector<viz::LegendEntry> legend = {
      {"states the search reached", viz::colors::kLightGrey, true, viz::Marker::kSquare},
      {"body path (ARA*)", viz::colors::kOrange},
      {"CoM path", viz::colors::kBlue},
      {"footholds", viz::colors::kPurple, true, viz::Marker::kDisc},
      {"goal", viz::colors::kRed, true, viz::Marker::kCross}};
  if (opt.map == "sensed")
    legend.push_back({"unknown (cost 1)", viz::kUnknownColor, true, viz::Marker::kSquare});
  img.legend(legend);
  img.write_png(dir / "plan.png");

  std::printf(
      "%s: map=%s planner=decoupled reached_goal=%d footholds=%zu max foothold cost %.2f (exact "
      "%.2f) held=%d duration %.1f s; search: %ld expansions, %ld states, bound %.2f, first "
      "solution %.1f ms; planning total %.1f ms (path %.1f, footholds %.1f, CoM %.1f) -> "
      "%s/plan.json, plan.png\n",
      t.name().c_str(), opt.map.c_str(), r.reached_goal, r.steps.size(), max_cost, max_exact,
      r.held, r.plan.duration(), r.expansions, r.states, r.path_bound,
      1e3 * r.seconds_first_solution, 1e3 * r.seconds_total, 1e3 * r.seconds_path,
      1e3 * r.seconds_footholds, 1e3 * r.seconds_com, opt.out_dir.c_str());
  if (!r.reached_goal) std::printf("stopped: %s\n", r.reason.c_str());
}

}  // namespace

void add_plan_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "plan",
      "Plan a whole course with the coupled or the decoupled planner on the exact terrain or the map sensed from "
      "the standing start (no simulation): "
      "writes plan.json, plan.png (costmap, footholds, CoM/CoP paths, support polygons) and "
      "the planning times");
  static PlanOptions opt;
  cmd->add_option("--planner", opt.planner,
                  "coupled (CMA-ES planner, Sec. IV) or decoupled (ARA* body path, footholds, "
                  "quintic CoM, Sec. II-A)")
      ->capture_default_str();
  cmd->add_option("--terrain", opt.terrain,
                  "Built-in terrain name (see `quadstep terrains`) or a YAML file")
      ->required();
  cmd->add_option("--goal", opt.goal_x, "World x of the goal, m (default: the terrain's goal)");
  cmd->add_option("--map", opt.map,
                  "Terrain to plan on: exact (ground truth) or sensed (the terrain map sensed "
                  "from the standing start; plan-only cannot walk, so nothing beyond the "
                  "sensor's reach is known)")
      ->capture_default_str();
  cmd->add_option("--out", opt.out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--config", opt.config_dir,
                  "Parameter folder (default: config/ of the data root)");
  cmd->add_option("--set", opt.sets, "Override one parameter: section.key=value (repeatable)");
  cmd->callback([] {
    if (opt.planner != "coupled" && opt.planner != "decoupled")
      throw_input_error("--planner", 0, "",
                        "unknown planner '" + opt.planner + "' (choose: coupled, decoupled)");
    Config cfg = load_config(opt.config_dir, opt.sets);
    if (opt.map != "exact" && opt.map != "sensed")
      throw_input_error("--map", 0, "", "'" + opt.map + "' is not exact or sensed");
    // The terrain, the goal on it and the output folder writable, checked before the scenario is
    // built (the sensed map's start scan is simulated).
    const terrain::TerrainSpec spec = terrain::TerrainSpec::load(opt.terrain, "--terrain");
    if (opt.goal_x) require_goal_on("--goal", *opt.goal_x, spec);
    require_writable_dir("--out", opt.out_dir);
    // The standing start of the closed loop (the robot placed at the terrain's start).
    eval::ScenarioOptions so;
    so.terrain = opt.terrain;
    so.controller = "stand";
    so.log = false;
    so.map = opt.map;
    eval::Scenario sc(so, cfg);
    const terrain::TerrainSpec& t = sc.terrain();
    const terrain::TerrainModel& planned_on = sc.planning_terrain();
    const planners::CrawlStart s = sc.crawl_start();
    const auto params = planners::coupled::CoupledParams::from_config(cfg, sc.model());
    const Vec2 goal(opt.goal_x.value_or(t.goal().x()), t.goal().y());
    if (opt.planner == "decoupled") return plan_decoupled(opt, cfg, sc, goal);
    planners::coupled::RecedingPlanner rp(
        params, planned_on, planners::coupled::preview_start(s.t0, s.com, s.base_rpy, s.feet),
        goal);
    rp.set_stall(planners::coupled::StallParams::from_config(cfg));
    // Plan-only cannot walk: a goal the start's scans did not reach cannot be planned to.
    if (sc.pipeline() && !planned_on.known(goal.x(), goal.y())) {
      double x = s.com.x();
      while (x < goal.x() && planned_on.known(x + 0.02, goal.y())) x += 0.02;
      std::printf(
          "note: the goal (x %.2f m) is beyond the map sensed from the start (known to x %.2f m "
          "along y = %.2f): plan-only cannot reach it; use --goal or `quadstep run --map "
          "sensed`\n",
          goal.x(), x, goal.y());
    }
    const auto t0 = std::chrono::steady_clock::now();
    rp.plan_all();
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // plan.json: phases, footholds (with their terrain cost), CoP path, planning times.
    nlohmann::json j;
    j["terrain"] = t.name();
    j["planner"] = "coupled";
    j["map"] = opt.map;
    if (const auto* pipe = sc.pipeline())
      j["map_scans"] = {{"scans", pipe->scans()},
                        {"mean_ms", pipe->total_scan_ms() / std::max(1, pipe->scans())},
                        {"max_ms", pipe->max_scan_ms()}};
    j["reached_goal"] = rp.reached_goal();
    j["goal"] = vec(goal);
    j["holds"] = rp.holds();
    // Only a failed plan has a stop reason (the plans that reach the goal stay as they were).
    if (rp.failed()) j["stop_reason"] = rp.stop_reason();
    j["infeasible_cycles"] = rp.infeasible_cycles();
    j["duration_s"] = rp.plan().duration();
    // Each foothold's cost on the map it was planned on and on the exact terrain.
    double max_cost = 0, max_exact = 0;
    for (const auto& td : rp.touchdowns()) {
      const double exact = t.cost(td.pos.x(), td.pos.y());
      j["footholds"].push_back({{"t", td.t},
                                {"foot", idx(td.foot)},
                                {"pos", vec(td.pos)},
                                {"cost", td.cost},
                                {"exact_cost", exact}});
      max_cost = std::max(max_cost, td.cost);
      max_exact = std::max(max_exact, exact);
    }
    j["max_touchdown_cost"] = max_cost;
    j["steady_speed_mps"] = rp.steady_speed();
    j["max_touchdown_exact_cost"] = max_exact;
    for (const auto& ph : rp.plan().phases()) {
      nlohmann::json p{{"t_start", ph.t_start}, {"duration", ph.duration}};
      for (Foot f : kFeet) {
        p["stance"].push_back(ph.stance[idx(f)]);
        p["foot_end"].push_back(vec(ph.foot_end[idx(f)]));
      }
      j["phases"].push_back(p);
    }
    for (const auto& [time, cop] : rp.cop_path()) j["cop_path"].push_back({time, cop.x(), cop.y()});
    // Per optimized cycle: the command it was given and what it chose (issue 27).
    j["cycles"] = nlohmann::json::array();
    for (const auto& c : rp.cycle_choices())
      j["cycles"].push_back({{"t", c.t},
                             {"command_speed_mps", c.command_speed},
                             {"command_scale", c.command_scale},
                             {"durations_s", c.durations},
                             {"cycle_duration_s", c.cycle_duration},
                             {"planned_speed_mps", c.planned_speed}});
    std::vector<double> ms;
    for (double c : rp.cycle_seconds()) ms.push_back(1e3 * c);
    j["planning"] = {{"cycles", ms.size()},
                     {"cycle_ms", ms},
                     {"cycle_median_ms", median(ms)},
                     {"cycle_max_ms", ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())},
                     {"total_s", total}};
    // Where the CMA-ES work went (deterministic for a seed, unlike the times above).
    const planners::coupled::CycleWork& w = rp.work();
    j["planning"]["evaluations"] = {{"warm", w.warm},
                                    {"warm_retry", w.cold},
                                    {"forward", w.forward},
                                    {"forward_retry", w.forward_cold},
                                    {"total", w.warm + w.cold + w.forward + w.forward_cold},
                                    // of the total, evaluated past their bound
                                    // (coupled.solver.bound_evaluations)
                                    {"completed", w.completed}};
    // And how many runs of each kind, and how often a forward solution (after its retry) won.
    j["planning"]["runs"] = {{"warm_infeasible", w.warm_infeasible},
                             {"warm_retry", w.cold_runs},
                             {"forward", w.forward_runs},
                             {"forward_retry", w.forward_cold_runs},
                             {"forward_taken", w.forward_taken},
                             {"forward_retry_taken", w.forward_retry_taken},
                             {"forward_skipped", w.forward_skipped},
                             {"repair", w.repair_runs},
                             {"repair_feasible", w.repair_feasible},
                             {"slow_cycles", w.slow_cycles}};
    const std::filesystem::path dir(opt.out_dir);
    std::filesystem::create_directories(dir);
    write_file_atomic(dir / "plan.json", j.dump(2));
    write_top_view(t, planned_on, opt.map, rp, goal, dir / "plan.png");
    if (const auto* pipe = sc.pipeline())
      std::printf("map: sensed from the standing start, %d scans, mean %.1f ms, max %.1f ms\n",
                  pipe->scans(), pipe->total_scan_ms() / std::max(1, pipe->scans()),
                  pipe->max_scan_ms());
    else
      std::printf("map: exact terrain\n");
    std::printf(
        "%s: map=%s reached_goal=%d footholds=%zu max touch-down cost %.2f (exact %.2f) holds=%d "
        "duration %.1f s steady speed %.3f m/s; planning: %zu cycles, median %.2f ms, max %.2f "
        "ms, total %.3f s -> %s/plan.json, plan.png\n",
        t.name().c_str(), opt.map.c_str(), rp.reached_goal(), rp.touchdowns().size(), max_cost,
        max_exact, rp.holds(), rp.plan().duration(), rp.steady_speed(), ms.size(), median(ms),
        ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end()), total, opt.out_dir.c_str());
  });
}

}  // namespace quadstep::apps
