// The suite as runs, each run's record, and merging slices (report.h). The pages are built in
// report_page.cc.
#include "quadstep/eval/report.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "quadstep/core/error.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/eval/run_pictures.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::eval {

std::vector<SuiteCourse> load_report_courses(const Config& config) {
  const std::string file = config.file_of("report.courses");
  const YAML::Node list = config.node("report.courses");
  if (!list.IsSequence() || list.size() == 0)
    throw_input_error(file, list.Mark().line + 1, "report.courses", "is not a non-empty list");
  std::vector<SuiteCourse> courses;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node c = list[i];
    const std::string field = "report.courses[" + std::to_string(i) + "]";
    const int line = c.Mark().line + 1;
    if (!c.IsMap() || !c["name"] || !c["terrain"] || !c["source"])
      throw_input_error(file, line, field, "needs name, terrain and source");
    SuiteCourse k;
    try {
      k.name = c["name"].as<std::string>();
      k.terrain = c["terrain"].as<std::string>();
      k.source = c["source"].as<std::string>();
      if (c["paper"] && !c["paper"].IsNull()) k.paper = c["paper"].as<std::string>();
      if (c["goal"]) k.goal = c["goal"].as<double>();
      if (c["duration"]) k.duration = c["duration"].as<double>();
    } catch (const YAML::Exception&) {
      throw_input_error(file, line, field, "has a value of the wrong type");
    }
    if (!names.insert(k.name).second)
      throw_input_error(file, line, field + ".name", "'" + k.name + "' is used twice");
    const terrain::TerrainSpec spec = terrain::TerrainSpec::load(k.terrain);  // bad name fails
    if (!c["duration"]) {
      // The walking time rule of `quadstep run` (config/run.yaml), to the terrain's own goal.
      if (k.goal) throw_input_error(file, line, field, "with a goal needs its duration");
      k.duration = course_duration(spec, config);
    }
    if (!(k.duration > 0)) throw_input_error(file, line, field + ".duration", "must be positive");
    courses.push_back(k);
  }
  return courses;
}

std::vector<SuiteCourse> load_bench_suite_courses(const Config& config) {
  std::vector<SuiteCourse> out;
  for (const BenchCourse& b : load_bench_courses(config)) {
    SuiteCourse k;
    k.name = k.terrain = b.terrain;
    k.duration = b.duration;
    k.goal = b.goal;
    out.push_back(k);
  }
  return out;
}

std::string SuiteRun::label() const {
  return course.name + " " + planner + " " + map + " seed " + std::to_string(seed);
}

nlohmann::json SuiteRun::to_json() const {
  nlohmann::json c = {{"name", course.name},         {"terrain", course.terrain},
                      {"source", course.source},     {"paper", course.paper},
                      {"duration", course.duration}, {"goal", nullptr}};
  if (course.goal) c["goal"] = *course.goal;
  return {{"index", index}, {"planner", planner}, {"map", map},
          {"course", c},    {"seed", seed},       {"seed_keys", seed_keys}};
}

SuiteRun SuiteRun::from_json(const nlohmann::json& j) {
  SuiteRun r;
  try {
    r.index = j.at("index").get<std::size_t>();
    r.planner = j.at("planner").get<std::string>();
    r.map = j.at("map").get<std::string>();
    r.seed = j.at("seed").get<int>();
    r.seed_keys = j.value("seed_keys", r.seed_keys);
    const auto& c = j.at("course");
    r.course.name = c.at("name").get<std::string>();
    r.course.terrain = c.at("terrain").get<std::string>();
    r.course.source = c.value("source", "");
    r.course.paper = c.value("paper", "");
    r.course.duration = c.at("duration").get<double>();
    if (c.contains("goal") && !c["goal"].is_null()) r.course.goal = c["goal"].get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw_input_error("run description", 0, "", e.what());
  }
  return r;
}

SeedKeys SeedKeys::load(const Config& config) {
  SeedKeys k;
  for (const char* part : {"planner", "map"}) {
    const std::string field = std::string("report.seed_keys.") + part;
    const YAML::Node n = config.node(field);
    if (!n.IsMap())
      throw_input_error(config.file_of(field), n.Mark().line + 1, field, "is not a map of lists");
    auto& out = std::string(part) == "planner" ? k.planner : k.map;
    for (const auto& e : n) {
      const std::string name = e.first.as<std::string>();
      out[name] = config.get<std::vector<std::string>>(field + "." + name);
      for (const auto& key : out[name])
        if (!config.has(key))
          throw_input_error(config.file_of(field), n.Mark().line + 1, field + "." + name,
                            "names '" + key + "', which is no parameter");
    }
  }
  return k;
}

std::vector<SuiteRun> expand_suite(const std::vector<std::string>& planners,
                                   const std::vector<std::string>& maps,
                                   const std::vector<SuiteCourse>& courses,
                                   const std::vector<int>& seeds, const SeedKeys* seed_keys) {
  std::vector<SuiteRun> runs;
  for (const auto& p : planners)
    for (const auto& m : maps) {
      std::vector<std::string> keys = {"coupled.solver.seed"};
      if (seed_keys) {
        keys.clear();
        for (const auto* part : {&seed_keys->planner, &seed_keys->map}) {
          const std::string& name = part == &seed_keys->planner ? p : m;
          if (const auto it = part->find(name); it != part->end())
            keys.insert(keys.end(), it->second.begin(), it->second.end());
        }
      }
      const std::size_t n =
          seed_keys && keys.empty() ? std::min<std::size_t>(1, seeds.size()) : seeds.size();
      for (const auto& c : courses)
        for (std::size_t i = 0; i < n; ++i) {
          SuiteRun r;
          r.index = runs.size();
          r.planner = p;
          r.map = m;
          r.course = c;
          r.seed = seeds[i];
          r.seed_keys = keys;
          runs.push_back(r);
        }
    }
  return runs;
}

nlohmann::json RecordOptions::to_json() const {
  return {{"detail", detail}, {"path_period", path_period}, {"keyframes", keyframes}};
}

RecordOptions RecordOptions::from_json(const nlohmann::json& j) {
  RecordOptions o;
  o.detail = j.value("detail", false);
  o.path_period = j.value("path_period", 0.1);
  o.keyframes = j.value("keyframes", 0);
  return o;
}

namespace {

// The fields every record starts with: which run it is.
nlohmann::json record_head(const SuiteRun& run) {
  return {{"index", run.index},
          {"course", run.course.name},
          {"terrain", run.course.terrain},
          {"planner", run.planner},
          {"map", run.map},
          {"seed", run.seed},
          {"duration_s", run.course.duration},
          {"seed_keys", run.seed_keys}};
}

// The CoM path, one point every `period` s, and `count` poses evenly spread over the log: base
// position and roll/pitch/yaw, and the joints when the log has them (q_<leg>_<joint>).
void add_log_detail(nlohmann::json& rec, const std::string& csv, double period, int count) {
  if (csv.empty()) return;
  const RunLog log = RunLog::parse(csv);
  if (log.rows() == 0 || !log.has("t")) return;
  const auto& t = log.column("t");
  nlohmann::json path = nlohmann::json::array();
  double next = -1e9;
  for (std::size_t r = 0; r < log.rows(); ++r)
    if (t[r] >= next || r + 1 == log.rows()) {
      next = t[r] + period;
      path.push_back({log.column("com_x")[r], log.column("com_y")[r]});
    }
  rec["com_path"] = path;
  nlohmann::json frames = nlohmann::json::array();
  static const char* kJoints[] = {"haa", "hfe", "kfe"};
  for (int k = 0; k < count; ++k) {
    const std::size_t r =
        count == 1 ? 0
                   : static_cast<std::size_t>(std::llround(k * (log.rows() - 1.0) / (count - 1)));
    nlohmann::json f = {{"t", t[r]}};
    std::vector<double> base;
    for (const char* c : {"base_x", "base_y", "base_z", "roll", "pitch", "yaw"})
      base.push_back(log.has(c) ? log.column(c)[r] : 0.0);
    f["base"] = base;
    std::vector<double> q;
    for (Foot foot : kFeet)
      for (const char* j : kJoints) {
        const std::string col = "q_" + std::string(foot_name(foot)) + "_" + j;
        if (log.has(col)) q.push_back(log.column(col)[r]);
      }
    if (q.size() == 12) f["joints"] = q;
    frames.push_back(f);
  }
  rec["keyframes"] = frames;
}

}  // namespace

nlohmann::json failed_record(const SuiteRun& run, const std::string& why) {
  nlohmann::json rec = record_head(run);
  rec["crossed"] = false;
  rec["error"] = why;
  return rec;
}

nlohmann::json run_record(const SuiteRun& run, const Config& config, const RecordOptions& options) {
  try {
    Config cfg = config;
    for (const auto& key : run.seed_keys) cfg.set(key + "=" + std::to_string(run.seed));
    ScenarioOptions o;
    o.terrain = run.course.terrain;
    o.duration = run.course.duration;
    o.goal_x = run.course.goal;
    o.log = options.detail;
    o.map = run.map;
    o.controller = "wbc";
    o.planner = run.planner;
    o.pushes = push_campaign(cfg, run.course.terrain, run.course.goal, run.seed);
    const CourseRun r = run_course(o, cfg);
    const RunMetrics& m = r.result.metrics;
    const auto [err_median, err_max] = r.foothold_error();
    nlohmann::json rec = record_head(run);
    // The figures of `quadstep bench` (README "Results"), then the whole metrics.json.
    rec.update({{"crossed", r.crossed(cfg.get_positive("bench.goal_margin"))},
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
                // The paper's average speed: first lift-off to last touch-down (null: no step).
                {"walking_speed_mps", m.walking_speed},
                {"controller_failures", m.controller_failures},
                {"result", m.course_result},
                {"plan_cycles", r.cycle_seconds.size()},
                {"plan_median_ms", r.plan_median_ms()},
                {"plan_max_ms", r.plan_max_ms()},
                {"plan_total_ms", 1e3 * std::accumulate(r.cycle_seconds.begin(),
                                                        r.cycle_seconds.end(), 0.0)},
                {"sim_time_s", m.sim_time},
                {"wall_time_s", m.wall_time}});
    const auto f = r.failure(cfg.get_positive("bench.goal_margin"));
    rec["failure"] = f.kind.empty()
                         ? nlohmann::json(nullptr)
                         : nlohmann::json{{"class", f.kind}, {"x", f.x}, {"detail", f.detail}};
    rec["metrics"] = m.to_json();
    // The disturbances of the run (issue 26 item 5): the pushes and the model error.
    if (!o.pushes.empty()) {
      nlohmann::json ps = nlohmann::json::array();
      for (const sim::Push& p : o.pushes)
        ps.push_back({{"t", p.start}, {"fx", p.force.x()}, {"fy", p.force.y()},
                      {"duration", p.duration}});
      rec["pushes"] = ps;
    }
    if (cfg.get<double>("sim.model_error.payload_kg") > 0.0 ||
        cfg.get<double>("sim.model_error.mass_scale") != 1.0)
      rec["model_error"] = {{"payload_kg", cfg.get<double>("sim.model_error.payload_kg")},
                            {"mass_scale", cfg.get<double>("sim.model_error.mass_scale")}};
    if (options.detail) {
      nlohmann::json tds = nlohmann::json::array();
      for (const Touchdown& td : r.touchdowns)
        tds.push_back({td.pos.x(), td.pos.y(), std::string(foot_name(td.foot))});
      rec["touchdowns"] = tds;
      nlohmann::json ms = nlohmann::json::array();
      for (double s : r.cycle_seconds) ms.push_back(1e3 * s);
      rec["plan_ms"] = ms;
      add_log_detail(rec, r.result.csv, options.path_period, options.keyframes);
    }
    // A run that was asked for one planner and ran another has not measured the one asked for.
    if (m.planner != run.planner) {
      rec["crossed"] = false;
      rec["error"] = "asked for the " + run.planner + " planner, ran the " + m.planner + " planner";
    }
    return rec;
  } catch (const std::exception& e) {
    return failed_record(run, e.what());
  }
}

const nlohmann::json* find_figure(const nlohmann::json& record, const std::string& key) {
  if (!record.is_object()) return nullptr;
  if (const auto it = record.find(key); it != record.end() && !it->is_null()) return &*it;
  // Depth-first through "metrics" and the objects inside it.
  std::vector<const nlohmann::json*> todo;
  if (const auto it = record.find("metrics"); it != record.end() && it->is_object())
    todo.push_back(&*it);
  while (!todo.empty()) {
    const nlohmann::json* j = todo.back();
    todo.pop_back();
    if (const auto it = j->find(key); it != j->end() && !it->is_null()) return &*it;
    for (const auto& [k, v] : j->items())
      if (v.is_object()) todo.push_back(&v);
  }
  return nullptr;
}

Interval wilson_interval(int k, int n, double z) {
  if (n <= 0) return {};
  // Wilson (1927): centre (p + z²/2n) / (1 + z²/n), half width z √(p(1-p)/n + z²/4n²) / (1 + z²/n).
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double denom = 1.0 + z2 / n;
  const double centre = (p + z2 / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

nlohmann::json suite_description(const std::vector<std::string>& planners,
                                 const std::vector<std::string>& maps,
                                 const std::vector<SuiteCourse>& courses,
                                 const std::vector<int>& seeds, std::size_t runs_total) {
  nlohmann::json cs = nlohmann::json::array();
  for (const SuiteCourse& c : courses) {
    SuiteRun r;
    r.course = c;
    cs.push_back(r.to_json()["course"]);
  }
  return {{"planners", planners},
          {"maps", maps},
          {"courses", cs},
          {"seeds", seeds},
          {"runs_total", runs_total}};
}

nlohmann::json merge_slices(const std::vector<std::filesystem::path>& files) {
  if (files.empty()) throw_input_error("--merge", 0, "", "needs at least one bench.json");
  nlohmann::json suite;
  std::map<std::size_t, nlohmann::json> runs;
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) throw_input_error(f.string(), 0, "", "cannot be read");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw_input_error(f.string(), 0, "", "is not JSON");
    }
    if (!j.contains("suite") || !j.contains("runs") || !j["runs"].is_array())
      throw_input_error(f.string(), 0, "suite", "missing: not a bench.json of quadstep report");
    if (suite.is_null())
      suite = j["suite"];
    else if (j["suite"] != suite)
      throw_input_error(f.string(), 0, "suite", "differs from " + files[0].string() + "'s");
    for (const auto& r : j["runs"]) {
      const std::size_t k = r.value("index", std::size_t{0});
      if (runs.count(k) && runs[k] != r)
        throw_input_error(f.string(), 0, "runs",
                          "run " + std::to_string(k) + " differs from another slice's");
      runs[k] = r;
    }
  }
  const std::size_t total = suite["runs_total"].get<std::size_t>();
  std::string missing;
  for (std::size_t k = 0; k < total; ++k)
    if (!runs.count(k)) missing += (missing.empty() ? "" : ",") + std::to_string(k);
  if (!missing.empty())
    throw_input_error("--merge", 0, "", "the slices lack run(s) " + missing + " of the suite");
  nlohmann::json all = nlohmann::json::array();
  int crossed = 0;
  for (auto& [k, r] : runs) {
    crossed += r.value("crossed", false) ? 1 : 0;
    all.push_back(r);
  }
  return {{"suite", suite}, {"runs", all}, {"crossed", crossed}, {"runs_total", total}};
}

}  // namespace quadstep::eval
