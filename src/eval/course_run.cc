#include "quadstep/eval/course_run.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include <yaml-cpp/yaml.h>

#include "quadstep/core/error.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/plan/planner_source.h"
#include "quadstep/planners/registry.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::eval {

double CourseRun::plan_median_ms() const {
  if (cycle_seconds.empty()) return 0.0;
  std::vector<double> s = cycle_seconds;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  return 1e3 * s[s.size() / 2];
}

double CourseRun::plan_max_ms() const {
  return cycle_seconds.empty() ? 0.0
                               : 1e3 * *std::max_element(cycle_seconds.begin(), cycle_seconds.end());
}

double CourseRun::steady_speed() const {
  if (planned.size() < 9 || com_x.empty()) return 0.0;
  const double ta = planned[3].t, tb = planned[planned.size() - 4].t;
  auto at = [&](double t) {
    const auto it = std::lower_bound(com_x.begin(), com_x.end(), std::make_pair(t, -1e9));
    return it == com_x.end() ? com_x.back().second : it->second;
  };
  return tb > ta ? (at(tb) - at(ta)) / (tb - ta) : 0.0;
}

std::pair<double, double> CourseRun::foothold_error() const {
  std::vector<double> errors;
  for (const Touchdown& td : touchdowns) {
    double best_dt = 1e9, err = 0;
    for (const Touchdown& p : planned)
      if (p.foot == td.foot && std::abs(p.t - td.t) < best_dt) {
        best_dt = std::abs(p.t - td.t);
        err = (p.pos.head<2>() - td.pos.head<2>()).norm();
      }
    if (best_dt < 0.5) errors.push_back(err);
  }
  if (errors.empty()) return {0.0, 0.0};
  std::sort(errors.begin(), errors.end());
  return {errors[errors.size() / 2], errors.back()};
}

bool CourseRun::crossed(double goal_margin) const {
  const RunMetrics& m = result.metrics;
  return !m.fell && planner_reached && x_end > goal_x - goal_margin &&
         max_touchdown_cost() < touchdown_limit && m.controller_failures == 0;
}

std::string CourseRun::verdict(double goal_margin) const {
  const RunMetrics& m = result.metrics;
  char why[160];
  if (m.fell)
    std::snprintf(why, sizeof why, "fell at CoM x %.2f m", x_end);
  else if (m.controller_failures > 0)
    std::snprintf(why, sizeof why, "%ld controller failures", m.controller_failures);
  else if (max_touchdown_cost() >= touchdown_limit)
    std::snprintf(why, sizeof why, "a touch-down at exact terrain cost %.2f (limit %.2f)",
                  max_touchdown_cost(), touchdown_limit);
  else if (!planner_reached && planner_stop.rfind("stalled", 0) == 0)
    return planner_stop;
  else if (!planner_reached)
    std::snprintf(why, sizeof why, "the planner stopped short of the goal (CoM x %.2f of %.2f m)%s%s",
                  x_end, goal_x, planner_stop.empty() ? "" : ": ", planner_stop.c_str());
  else if (!(x_end > goal_x - goal_margin))
    std::snprintf(why, sizeof why, "the CoM ended at x %.2f, short of the goal line %.2f m", x_end,
                  goal_x);
  else
    return "crossed";
  return why;
}

CourseRun::Failure CourseRun::failure(double goal_margin) const {
  Failure f;
  if (crossed(goal_margin)) return f;
  const RunMetrics& m = result.metrics;
  f.detail = verdict(goal_margin);
  f.x = x_end;
  if (m.fell) {
    f.kind = "fell";
  } else if (m.controller_failures > 0) {
    f.kind = "controller";
  } else if (max_touchdown_cost() >= touchdown_limit) {
    f.kind = "touchdown";
    for (const Touchdown& td : touchdowns)
      if (td.cost >= touchdown_limit) {
        f.x = td.pos.x();
        break;
      }
  } else if (!planner_reached && planner_stop.rfind("stalled", 0) == 0) {
    f.kind = "stalled";
  } else {
    f.kind = "short";
  }
  return f;
}

bool CourseRun::paper_success(double goal_margin) const {
  const RunMetrics& m = result.metrics;
  return !m.fell && x_end > goal_x - goal_margin && gap_steps == 0 &&
         m.torque_limit_violations == 0 && m.max_torque_ratio < 1.0 - 1e-6;
}

long count_gap_steps(const std::vector<Touchdown>& touchdowns, const terrain::TerrainSpec& terrain,
                     double foot_radius) {
  const std::optional<double> floor = terrain.min_allowed_height();
  if (!floor) return 0;
  long n = 0;
  for (const Touchdown& td : touchdowns) {
    const double h = terrain.height(td.pos.x(), td.pos.y());
    const bool over_gap = !std::isfinite(h) || h < *floor;
    n += over_gap && td.pos.z() - foot_radius < *floor;
  }
  return n;
}

CourseRecorder::CourseRecorder(Scenario& scenario, const ScenarioOptions& options,
                               const Config& config)
    : scenario_(scenario), detector_(scenario.terrain()) {
  // The scenario builds the planner's reference source; keep a handle for its reports.
  scenario.set_source_wrapper([this](plan::ReferenceSource& s) -> plan::ReferenceSource& {
    planner_ = dynamic_cast<const plan::PlannerSource*>(&s);
    return s;
  });
  out_.goal_x = options.goal_x.value_or(scenario.terrain().goal().x());
  out_.touchdown_limit = config.get<double>("coupled.cost.terrain_constraint.threshold");
  // One CoM sample per physics step: sized once, not grown inside the loop.
  out_.com_x.reserve(static_cast<std::size_t>(options.duration / scenario.world().timestep()) + 16);
}

void CourseRecorder::observe(const sim::StepSample& s) {
  // The source lives inside run(): copy its reports while it does.
  if (planner_) {
    out_.planner_reached = planner_->reached_goal();
    // (Copied only when it changes: this runs every physics step.)
    if (planner_->stop_reason() != out_.planner_stop) out_.planner_stop = planner_->stop_reason();
    if (planner_->planning_seconds().size() != out_.cycle_seconds.size())
      out_.cycle_seconds = planner_->planning_seconds();
    // (A replan may replace planned touch-downs without changing their number.)
    const auto& td = planner_->planned_touchdowns();
    if (td.size() != out_.planned.size() || (!td.empty() && td.back().t != out_.planned.back().t))
      out_.planned = td;
  }
  out_.com_x.emplace_back(s.state.t, s.world.com_position().x());
  detector_.update(s.state.t, s.world);
}

CourseRun CourseRecorder::finish(ScenarioResult result, double goal_margin) {
  CourseRun out = std::move(out_);
  out.result = std::move(result);
  out.touchdowns = detector_.touchdowns();
  out.max_cost = detector_.max_cost();
  out.x_end = scenario_.world().com_position().x();
  RunMetrics& m = out.result.metrics;
  m.touchdowns = static_cast<long>(out.touchdowns.size());
  m.max_touchdown_cost = out.max_touchdown_cost();
  m.course_judged = true;
  m.crossed = out.crossed(goal_margin);
  m.course_result = out.verdict(goal_margin);
  // A stalled planner ends the run (its reference finishes): say why, not "reference finished".
  if (!m.fell && !out.planner_stop.empty()) m.stop_reason = out.planner_stop;
  m.planner_reached = out.planner_reached;
  m.goal_x = out.goal_x;
  m.x_end = out.x_end;
  // Table II: the executed footholds against the planned ones, the paper's success.
  const auto [err_median, err_max] = out.foothold_error();
  m.foothold_error_median = err_median;
  m.foothold_error_max = err_max;
  out.gap_steps =
      count_gap_steps(out.touchdowns, scenario_.terrain(), scenario_.model().foot_radius());
  m.gap_steps = out.gap_steps;
  m.paper_success = out.paper_success(goal_margin);
  return out;
}

CourseRun run_course(ScenarioOptions options, const Config& config) {
  options.controller = "wbc";
  if (!planners::has_planner(options.planner)) options.planner = "coupled";
  Scenario sc(options, config);
  CourseRecorder recorder(sc, options, config);
  ScenarioResult result = sc.run([&](const sim::StepSample& s) { recorder.observe(s); });
  return recorder.finish(std::move(result), config.get_positive("bench.goal_margin"));
}

namespace {
std::string count_fit_message(double window, double spacing) {
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "does not fit the walking window of %.1f s with bench.pushes.spacing %.1f s apart",
                window, spacing);
  return buf;
}
}  // namespace

std::vector<sim::Push> push_campaign(const Config& config, const std::string& terrain,
                                     std::optional<double> goal_x, int seed) {
  std::vector<sim::Push> out;
  const long count = config.get_int_in("bench.pushes.count", 0, 100);
  const double force = config.get_in("bench.pushes.force", 0.0, 10000.0);
  const double duration = config.get_in("bench.pushes.duration", 0.001, 10.0);
  const double start = config.get_in("bench.pushes.start", 0.0, 600.0);
  const double per_metre = config.get_in("bench.pushes.per_metre", 0.0, 600.0);
  const double spacing = config.get_in("bench.pushes.spacing", 0.0, 600.0);
  if (count == 0) return out;
  const terrain::TerrainSpec spec = terrain::TerrainSpec::load(terrain);
  const double length = std::abs(goal_x.value_or(spec.goal().x()) - spec.start().x);
  const double window = per_metre * length;
  if (static_cast<double>(count - 1) * spacing > window)
    config.fail("bench.pushes.count", count_fit_message(window, spacing));
  // The seed and the terrain's name (FNV-1a) into one stream.
  std::uint64_t h = 1469598103934665603ULL;
  for (char ch : spec.name()) h = (h ^ static_cast<unsigned char>(ch)) * 1099511628211ULL;
  std::mt19937_64 rng(h ^ (static_cast<std::uint64_t>(seed) * 0x9e3779b97f4a7c15ULL));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Times: count draws in the window shrunk by the spacings, then spread by them (uniform
  // order statistics with the minimum gap).
  std::vector<double> t(count);
  for (double& v : t) v = unit(rng) * (window - static_cast<double>(count - 1) * spacing);
  std::sort(t.begin(), t.end());
  for (long k = 0; k < count; ++k) {
    const double a = 2.0 * 3.14159265358979323846 * unit(rng);
    sim::Push p;
    p.start = start + t[k] + static_cast<double>(k) * spacing;
    p.force = Vec3(force * std::cos(a), force * std::sin(a), 0.0);
    p.duration = duration;
    out.push_back(p);
  }
  return out;
}

std::vector<BenchCourse> load_bench_courses(const Config& config) {
  const std::string file = config.file_of("bench.courses");
  const YAML::Node list = config.node("bench.courses");
  if (!list.IsSequence())
    throw_input_error(file, list.Mark().line + 1, "bench.courses", "is not a list");
  std::vector<BenchCourse> courses;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node c = list[i];
    const std::string field = "bench.courses[" + std::to_string(i) + "]";
    if (!c.IsMap() || !c["terrain"])
      throw_input_error(file, c.Mark().line + 1, field, "needs a terrain");
    BenchCourse k;
    try {
      k.terrain = c["terrain"].as<std::string>();
      if (c["duration"]) k.duration = c["duration"].as<double>();
      if (c["goal"]) k.goal = c["goal"].as<double>();
    } catch (const YAML::Exception&) {
      throw_input_error(file, c.Mark().line + 1, field, "has a value of the wrong type");
    }
    if (c["duration"] && !(k.duration > 0 && std::isfinite(k.duration)))
      throw_input_error(file, c.Mark().line + 1, field + ".duration", "must be positive");
    if (k.goal && !std::isfinite(*k.goal))
      throw_input_error(file, c.Mark().line + 1, field + ".goal", "must be a finite number");
    // A bad name fails here, before any run; without a duration the walking time rule.
    const terrain::TerrainSpec spec = terrain::TerrainSpec::load(k.terrain);
    if (!c["duration"]) k.duration = course_duration(spec, config, k.goal);
    courses.push_back(k);
  }
  return courses;
}

}  // namespace quadstep::eval
