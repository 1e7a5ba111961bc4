// The command line as a user meets it: help, listing, a run's outputs, and bad input answered
// with exit code 2 and one line that names the problem.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.h"

namespace {

using quadstep::cli_testing::Result;
using quadstep::cli_testing::run;

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("quadstep_cli_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  return d;
}

TEST(Cli, HelpDocumentsEverySubcommand) {
  const Result r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* sub : {"run", "terrains", "demo"}) EXPECT_NE(r.out.find(sub), std::string::npos);
  const Result rr = run("run --help");
  EXPECT_EQ(rr.code, 0);
  for (const char* opt : {"--terrain", "--controller", "--duration", "--out", "--set", "--push",
                          "--wbc-rate", "--goal", "--planner"})
    EXPECT_NE(rr.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, TerrainsListsTheBuiltIns) {
  const Result r = run("terrains");
  EXPECT_EQ(r.code, 0);
  for (const char* t : {"flat", "stepping_stones", "pallet", "stairs", "gap25", "ramp20"})
    EXPECT_NE(r.out.find(t), std::string::npos) << t;
}

TEST(Cli, BadInputExitsWithCode2AndOneLine) {
  const auto out = temp_dir("bad").string();
  const std::string cases[] = {
      "run --terrain no_such_terrain --out " + out,
      "run --terrain flat --duration -1 --out " + out,
      "run --terrain flat --duration fast --out " + out,
      "run --terrain flat --set wbc.no_such_key=1 --out " + out,
      "run --terrain flat --set sim.control_rate_hz=fast --out " + out,
      "run --terrain flat --push 1,2 --out " + out,
      "run --terrain flat --controller nonsense --out " + out,
      "run --terrain /no/such/file.yaml --out " + out,
      "run --terrain flat --config /no/such/dir --out " + out,
      "run --terrain flat --controller stand --planner coupled --out " + out,  // stand cannot walk
      "run --terrain flat --map nonsense --out " + out,
      "nonsense",
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c);
    const Result r = run(c);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(count_lines(r.out), 1) << r.out;
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "metrics.json"));
  }
  // The message names what is wrong.
  EXPECT_NE(run("run --terrain no_such_terrain --out " + out).out.find("no_such_terrain"),
            std::string::npos);
  EXPECT_NE(
      run("run --terrain flat --set wbc.no_such_key=1 --out " + out).out.find("wbc.no_such_key"),
      std::string::npos);
}

TEST(Cli, MalformedTerrainFileIsNamedWithItsLine) {
  const auto dir = temp_dir("terrain");
  std::filesystem::create_directories(dir);
  const auto file = dir / "broken.yaml";
  std::ofstream(file)
      << "name: broken\nboxes:\n  - {name: a, center: [0, 0, 0], size: [1, -1, 1]}\n";
  const Result r = run("run --terrain " + file.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("broken.yaml"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesMetricsAndLog) {
  const auto out = temp_dir("run");
  const auto t0 = std::chrono::steady_clock::now();
  const Result r =
      run("run --terrain flat --controller stand --duration 0.5 --out " + out.string());
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  const double sim_time = j["sim_time_s"].get<double>();
  EXPECT_NEAR(sim_time, 0.5, 1e-6);
  EXPECT_FALSE(j["fell"].get<bool>());
  // The timing against the test's own clock: the simulated loop took part of the process's
  // wall time, so the real time factor (simulated / wall time) is at least 0.5 s / elapsed. A
  // factor inverted, or a wall time in the wrong unit, fails one of these.
  const double wall = j["wall_time_s"].get<double>();
  EXPECT_GT(wall, 0.0);
  EXPECT_LE(wall, elapsed);
  EXPECT_NEAR(j["real_time_factor"].get<double>(), sim_time / wall, 1e-6 * sim_time / wall);
  EXPECT_GE(j["real_time_factor"].get<double>(), sim_time / elapsed);
  EXPECT_GT(j["base_height_min_m"].get<double>(), 0.5);
  EXPECT_TRUE(std::filesystem::exists(out / "log.csv"));
  EXPECT_EQ(j["touchdowns"].get<long>(), 0);  // standing: no foot leaves the ground
  // Nothing half-written left behind.
  for (const auto& e : std::filesystem::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

// Closed loop, the coupled planner and the WBC, the first seconds on flat ground: metrics.json
// counts the executed footholds and gives their highest exact terrain cost (0 on flat ground).
TEST(Cli, CoupledRunCountsItsTouchdowns) {
  const auto out = temp_dir("coupled_run");
  const Result r =
      run("run --terrain flat --controller wbc --planner coupled --map exact "
          "--duration 4 --no-pictures --out " +
          out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["fell"].get<bool>());
  EXPECT_GE(j["touchdowns"].get<long>(), 2);  // after the 1 s launch, LH then LF (0.5-0.9 s each)
  EXPECT_EQ(j["max_touchdown_cost"].get<double>(), 0.0);
  EXPECT_NE(r.out.find("touch-downs: "), std::string::npos) << r.out;
}

// The default run does the main job: `run --terrain stepping_stones --out DIR` and nothing else
// walks the course with the WBC and the coupled planner on the sensed map, to the terrain's goal,
// with a progress line; it crosses (the course bar, eval::CourseRun::crossed, recorded in
// metrics.json) and writes the pictures, the sensed map's among them.
TEST(Cli, RunWithNoOptionCrossesTheSteppingStones) {
  const auto out = temp_dir("default_run");
  const Result r = run("run --terrain stepping_stones --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("planner coupled, map sensed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  t  10.0 s  CoM x"), std::string::npos) << r.out;  // progress
  std::ifstream in(out / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["fell"].get<bool>());
  ASSERT_TRUE(j.contains("course")) << j.dump();
  EXPECT_TRUE(j["course"]["crossed"].get<bool>()) << j["course"].dump();
  EXPECT_TRUE(j["course"]["planner_reached_goal"].get<bool>());
  EXPECT_NEAR(j["course"]["com_x_end_m"].get<double>(), 2.13, 0.1);  // the stones' goal line
  EXPECT_LT(j["max_touchdown_cost"].get<double>(), 0.8);
  EXPECT_GE(j["touchdowns"].get<long>(), 24);  // the stones take ~30 steps: not a stall
  EXPECT_EQ(j["controller_failures"].get<long>(), 0);
  for (const char* f :
       {"log.csv", "top_view.png", "top_view_sensed.png", "tracking.png", "torques.png"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
}

// A run that does not reach the goal is a failed course (exit 3, the reason in metrics.json):
// flat ground's goal with an automatic time limit made too short for it (run.time_base 4 s and
// almost nothing per metre), so the run ends while the planner still walks.
TEST(Cli, RunThatFallsShortOfTheGoalExitsWithCode3) {
  const auto out = temp_dir("short_run");
  const Result r =
      run("run --terrain flat --map exact --set run.time_base=4 "
          "--set run.time_per_metre=0.01 --no-pictures --out " +
          out.string());
  EXPECT_EQ(r.code, 3) << r.out;
  std::ifstream in(out / "metrics.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["course"]["crossed"].get<bool>());
  EXPECT_NE(j["course"]["result"].get<std::string>().find("short of the goal"), std::string::npos)
      << j["course"].dump();
}

// `quadstep demo` (what `make demo` runs): the whole pipeline on the stepping stones on the
// sensed map; its output ends by naming its pictures, and they exist.
TEST(Cli, DemoCrossesTheStonesAndNamesItsPictures) {
  const auto out = temp_dir("demo");
  const Result r = run("demo --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("map sensed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("demo: crossed"), std::string::npos) << r.out;
  for (const char* f : {"top_view.png", "top_view_sensed.png", "tracking.png", "torques.png"}) {
    EXPECT_NE(r.out.find(f), std::string::npos) << f;
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
}

// The closed-loop suite, cut down to one short course (0.5 m on flat ground) at one seed: a line
// per run, the table, and bench.json with the run's figures; exit code 0 when every run crossed.
// A course without its duration is bad input (exit 2, nothing written).
TEST(Cli, BenchRunsTheSuiteAndWritesBenchJson) {
  const auto out = temp_dir("bench");
  const Result r =
      run("bench --seeds 1 --set 'bench.courses=[{terrain: flat, duration: 20, "
          "goal: 0.5}]' --out " +
          out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[1/1] flat"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bench: 1 of 1 runs crossed"), std::string::npos) << r.out;
  std::ifstream in(out / "bench.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["runs"].size(), 1u);
  const auto& run0 = j["runs"][0];
  EXPECT_TRUE(run0["crossed"].get<bool>());
  EXPECT_TRUE(run0["planner_reached"].get<bool>());
  EXPECT_GT(run0["x_end"].get<double>(), 0.4);
  EXPECT_GE(run0["footholds"].get<long>(), 4);
  EXPECT_EQ(run0["max_touchdown_cost"].get<double>(), 0.0);
  // bench.md: the table, one row per course.
  std::ifstream md_in(out / "bench.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| flat (to x 0.50) | 1 of 1 |"), std::string::npos) << md;

  const auto bad = temp_dir("bench_bad");
  const Result b = run("bench --set 'bench.courses=[{duration: 10}]' --out " + bad.string());
  EXPECT_EQ(b.code, 2);
  EXPECT_EQ(count_lines(b.out), 1) << b.out;
  EXPECT_NE(b.out.find("bench.courses[0]: needs a terrain"), std::string::npos) << b.out;
  EXPECT_FALSE(std::filesystem::exists(bad / "bench.json"));
}

// Plan only, the coupled planner on flat ground: plan.json says where the CMA-ES work went (its
// evaluations and runs of each kind), the parts add up, and every cycle ran at least one warm
// generation (λ = 24 evaluations, config/coupled.yaml solver.lambda).
TEST(Cli, PlanWritesThePlanAndItsWork) {
  const auto out = temp_dir("plan");
  const Result r = run("plan --planner coupled --terrain flat --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out / "plan.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["reached_goal"].get<bool>());
  const auto& p = j["planning"];
  const long cycles = p["cycles"].get<long>();
  EXPECT_EQ(cycles, static_cast<long>(p["cycle_ms"].size()));
  const auto& e = p["evaluations"];
  const long warm = e["warm"].get<long>();
  EXPECT_EQ(e["total"].get<long>(), warm + e["warm_retry"].get<long>() + e["forward"].get<long>() +
                                        e["forward_retry"].get<long>());
  EXPECT_GE(warm, 24 * cycles);
  // The run counts: a forward solution is taken only from a forward run, a retry only follows an
  // infeasible run.
  const auto& runs = p["runs"];
  EXPECT_LE(runs["forward_taken"].get<int>(), runs["forward"].get<int>());
  EXPECT_LE(runs["forward_retry_taken"].get<int>(), runs["forward_retry"].get<int>());
  EXPECT_LE(runs["forward_retry"].get<int>(), runs["forward"].get<int>());
  EXPECT_EQ(runs["warm_retry"].get<int>(), runs["warm_infeasible"].get<int>());
  EXPECT_EQ(runs["warm_retry"].get<int>() > 0, e["warm_retry"].get<long>() > 0);
  EXPECT_TRUE(std::filesystem::exists(out / "plan.png"));
}

}  // namespace
