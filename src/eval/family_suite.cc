#include "quadstep/eval/family_suite.h"

#include <algorithm>
#include <sstream>

#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"

namespace quadstep::eval {

double course_duration(const terrain::TerrainSpec& spec, const Config& config,
                       std::optional<double> goal_x) {
  const Vec2 start(spec.start().x, spec.start().y);
  const Vec2 goal(goal_x.value_or(spec.goal().x()), spec.goal().y());
  return config.get_positive("run.time_base") +
         config.get_positive("run.time_per_metre") * (goal - start).norm();
}

std::vector<std::uint64_t> parse_instances(const std::string& text, const std::string& field) {
  auto bad = [&](const std::string& why) {
    throw_input_error(field, 0, "",
                      "'" + text + "' " + why + " (give e.g. 1..10, 4 or 1,3,5)");
  };
  auto number = [&](const std::string& s) -> std::uint64_t {
    if (s.empty() || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
      bad("is not a list of instance numbers");
    if (s.size() > 12) bad("has an instance number that is too large");
    const std::uint64_t v = std::stoull(s);
    if (v < 1) bad("has instance 0 (instances start at 1)");
    return v;
  };
  std::vector<std::uint64_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto dots = item.find("..");
    if (dots == std::string::npos) {
      out.push_back(number(item));
      continue;
    }
    const std::uint64_t a = number(item.substr(0, dots)), b = number(item.substr(dots + 2));
    if (b < a) bad("has a range that runs backwards");
    if (b - a > 10000) bad("has a range of more than 10000 instances");
    for (std::uint64_t v = a; v <= b; ++v) out.push_back(v);
  }
  if (out.empty()) bad("names no instance");
  std::vector<std::uint64_t> sorted = out;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    bad("names an instance twice");
  return out;
}

const std::vector<std::string>& failure_kinds() {
  static const std::vector<std::string> k = {"fell", "controller", "touchdown", "stalled",
                                             "short"};
  return k;
}

FamilyRun run_family_instance(const terrain::TerrainFamily& family, std::uint64_t seed,
                              const std::string& map, int solver_seed, const Config& config,
                              const std::filesystem::path& dir, bool log) {
  const terrain::FamilyInstance in = family.instantiate(seed);
  FamilyRun r;
  r.family = family.name();
  r.instance = in.name;
  r.map = map;
  r.seed = seed;
  r.solver_seed = solver_seed;
  std::filesystem::create_directories(dir);
  r.terrain_file = dir / (in.name + ".yaml");
  write_file_atomic(r.terrain_file, in.yaml);
  Config cfg = config;
  cfg.set("coupled.solver.seed=" + std::to_string(solver_seed));
  ScenarioOptions o;
  o.terrain = r.terrain_file.string();
  o.duration = course_duration(in.spec, cfg);
  o.log = log;
  o.map = map;
  r.course = run_course(o, cfg);
  r.failure = r.course.failure(cfg.get_positive("bench.goal_margin"));
  return r;
}

}  // namespace quadstep::eval
