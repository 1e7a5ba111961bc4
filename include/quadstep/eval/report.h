#pragma once
// The benchmark suite as a list of independent runs (planner × map × course × seed), each run's
// machine-readable record (the bench.json entry), and the report built from the records:
// report.md and a self-contained report/index.html (Table II ours vs the paper, success rates
// with their Wilson interval, top views, box plots, the planning-time distribution, keyframes).
// `quadstep bench` and `quadstep report` (src/apps) share the suite and the records; the apps
// layer runs the records in parallel processes or slices (--jobs, --shard) and merges them.
#include <cstddef>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/core/config.h"

namespace quadstep::eval {

// A course of a suite: a name (unique in the suite), a built-in terrain or YAML file, the simulated
// time allowed, s, the goal x (none: the terrain's), where its geometry comes from, and the row of
// the paper's Table II it reproduces ("" when the paper has none).
struct SuiteCourse {
  std::string name, terrain, source, paper;
  double duration = 0;
  std::optional<double> goal;
};
// report.courses of config/report.yaml, checked: each entry a map with a unique name and a known
// terrain; duration explicit or the walking time rule (eval::course_duration, config/run.yaml).
// A bad entry is a one-line input error naming the file, the entry and the problem.
std::vector<SuiteCourse> load_report_courses(const Config& config);
// bench.courses (eval::load_bench_courses) as suite courses named by their terrain.
std::vector<SuiteCourse> load_bench_suite_courses(const Config& config);

// One run of a suite; `index` is its place in the suite's order (planner, map, course, seed), the
// same in every process and every shard.
struct SuiteRun {
  std::size_t index = 0;
  std::string planner = "coupled", map = "exact";
  SuiteCourse course;
  int seed = 1;
  // The parameters the seed is written to (e.g. coupled.solver.seed, mapping.sensor.seed).
  std::vector<std::string> seed_keys = {"coupled.solver.seed"};
  // "course planner map seed N", for progress lines.
  std::string label() const;
  nlohmann::json to_json() const;
  // Throws InputError on a malformed description.
  static SuiteRun from_json(const nlohmann::json& j);
};
// Every combination, in index order. Without `seed_keys` every run writes its seed to
// coupled.solver.seed (`quadstep bench`). With it (`quadstep report`, config/report.yaml
// report.seed_keys): the keys of the planner and of the map; a planner and map with none draw no
// random number, so they run the first seed only (more seeds would repeat one run and fake a rate).
struct SeedKeys {
  std::map<std::string, std::vector<std::string>> planner, map;
  static SeedKeys load(const Config& config);  // report.seed_keys
};
std::vector<SuiteRun> expand_suite(const std::vector<std::string>& planners,
                                   const std::vector<std::string>& maps,
                                   const std::vector<SuiteCourse>& courses,
                                   const std::vector<int>& seeds,
                                   const SeedKeys* seed_keys = nullptr);

// What a record holds beyond the figures: `detail` adds the CoM path (one point every
// `path_period` s), the executed touch-downs, every planning cycle's time and `keyframes`
// robot poses (base position, attitude, joints) evenly spread over the run, for the report.
struct RecordOptions {
  bool detail = false;
  double path_period = 0.1;
  int keyframes = 0;
  nlohmann::json to_json() const;
  static RecordOptions from_json(const nlohmann::json& j);
};
// Runs `run` in this process (eval::run_course with the run's planner, map and solver seed
// coupled.solver.seed) and returns its record: the bench.json figures, "metrics" (the run's
// metrics.json) and the detail. A run that throws, or that ran another planner than the one asked
// for, is a failed record (failed_record), never a missing one.
nlohmann::json run_record(const SuiteRun& run, const Config& config, const RecordOptions& options);
// The record of a run that did not finish: crossed false, "error" says why.
nlohmann::json failed_record(const SuiteRun& run, const std::string& why);

// A figure of a record by its name: the record's own key, else the first key of that name inside
// "metrics" (at any depth). nullptr when missing (the report shows "—").
const nlohmann::json* find_figure(const nlohmann::json& record, const std::string& key);

// Wilson score interval of k successes in n trials at z (1.96: 95 %); [0, 1] when n = 0.
struct Interval {
  double lo = 0, hi = 1;
};
Interval wilson_interval(int k, int n, double z = 1.96);

// The suite's description in bench.json ("suite"): shards of one suite carry the same one.
nlohmann::json suite_description(const std::vector<std::string>& planners,
                                 const std::vector<std::string>& maps,
                                 const std::vector<SuiteCourse>& courses,
                                 const std::vector<int>& seeds, std::size_t runs_total);

// Merges bench.json slices of one suite: the same "suite", every run present exactly once.
// Throws InputError naming the file (and the run) otherwise. Returns the whole bench.json.
nlohmann::json merge_slices(const std::vector<std::filesystem::path>& files);

struct ReportOptions {
  std::string command;    // the command line, quoted in the report
  bool keyframes = true;  // render the keyframe strip (needs a display; else a message)
  int keyframe_width = 480, keyframe_height = 270;
};
// Writes OUT/report.md, OUT/report/index.html (images as data: URIs) and the PNGs beside it
// (OUT/report/*.png, which report.md links) from a whole bench.json of a report suite. Returns the
// files written. Throws InputError on a bench.json that is not one.
std::vector<std::filesystem::path> write_report(const nlohmann::json& bench, const Config& config,
                                                const std::filesystem::path& out,
                                                const ReportOptions& options);

}  // namespace quadstep::eval
