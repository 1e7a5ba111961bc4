#pragma once
#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/eval/report.h"

namespace quadstep::apps {

// Adds every subcommand to `app`; each runs from its parse callback.
void register_commands(CLI::App& app);
// Subcommands defined in their own files.
void add_map_command(CLI::App& app);     // cmd_map.cc
void add_plan_command(CLI::App& app);    // cmd_plan.cc
void add_report_command(CLI::App& app);  // cmd_report.cc: `report` and its `suite-run` worker

// ---- the suite runner `bench` and `report` share (cmd_report.cc) ----
// The number of cores (the default of --jobs).
int default_jobs();
// --shard I/N: slice I (1-based) of N, round robin over the suite's run indices.
struct Shard {
  int index = 1, count = 1;
  std::vector<eval::SuiteRun> select(const std::vector<eval::SuiteRun>& runs) const;
};
// --planner coupled|decoupled|all → the planners (all: both); anything else is an input error.
std::vector<std::string> parse_planners(const std::string& text);
// "" → the whole suite (1/1); anything but I/N with 1 <= I <= N is an input error.
Shard parse_shard(const std::string& text);
// How a suite runs: `jobs` at once (1: in this process, in order; more: one `quadstep suite-run`
// process per run with the same --config and --set, its record and log in `work_dir`).
struct SuiteExec {
  int jobs = 1;
  std::string config_dir;
  std::vector<std::string> sets;
  eval::RecordOptions record;
  std::filesystem::path work_dir = "out/runs";
};
// Called as each run ends (in the order they end).
using RunDone = std::function<void(const eval::SuiteRun&, const nlohmann::json& record)>;
// Every run's record, in the order of `runs`; a worker that crashes is a failed record.
std::vector<nlohmann::json> run_suite(const std::vector<eval::SuiteRun>& runs, const Config& cfg,
                                      const SuiteExec& exec, const RunDone& on_done);
// Elapsed time and an ETA over a suite whose runs weigh (e.g. their simulated time allowed) in
// total `total`: finished(w) after each run, "elapsed 12 s, ETA 40 s".
class Progress {
 public:
  explicit Progress(double total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  std::string finished(double weight);

 private:
  double total_, done_ = 0;
  std::chrono::steady_clock::time_point start_;
};
// The exit code the subcommand that ran asked for (0 on success).
int exit_code();

}  // namespace quadstep::apps
