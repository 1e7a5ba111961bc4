// `quadstep report`: the paper's courses walked by each planner on each map at each seed, run in
// parallel processes (--jobs) or as one slice of many (--shard, then --merge), and the report
// built from the runs' records (eval/report.h). Also the shared suite runner `bench` uses, and
// the hidden `suite-run` worker each parallel run is.
//
// Parallel runs are fork + exec of this binary (`quadstep suite-run`), one process per run, not a
// bare fork: each run starts from a fresh process exactly as a Slurm or GNU parallel worker does,
// inherits no state of the parent (its earlier runs, a GL context, buffered output), a crash is
// one failed run and not a lost suite, and its output goes to its own log file.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apps/commands.h"
#include "apps/input_checks.h"
#include "quadstep/core/config.h"
#include "quadstep/core/error.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/family_suite.h"
#include "quadstep/eval/report.h"
#include "quadstep/eval/scenario.h"

namespace quadstep::apps {

int default_jobs() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

std::vector<std::string> parse_planners(const std::string& text) {
  if (text == "all") return {"coupled", "decoupled"};
  if (text == "coupled" || text == "decoupled") return {text};
  throw_input_error("--planner", 0, "", "'" + text + "' is not coupled, decoupled or all");
}

Shard parse_shard(const std::string& text) {
  Shard s;
  if (text.empty()) return s;
  const auto slash = text.find('/');
  try {
    std::size_t a = 0, b = 0;
    if (slash == std::string::npos) throw std::invalid_argument(text);
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    throw_input_error("--shard", 0, "", "'" + text + "' is not I/N (e.g. 1/4)");
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count)
    throw_input_error("--shard", 0, "", "'" + text + "' needs 1 <= I <= N");
  return s;
}

std::vector<eval::SuiteRun> Shard::select(const std::vector<eval::SuiteRun>& runs) const {
  // Round robin: neighbouring runs (the seeds of one course) spread over the slices, so slices
  // take about the same time.
  std::vector<eval::SuiteRun> out;
  for (const auto& r : runs)
    if (static_cast<int>(r.index % count) == index - 1) out.push_back(r);
  return out;
}

std::string Progress::finished(double weight) {
  done_ += weight;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // The remaining work at the rate so far, by the simulated time allowed to each run.
  const double eta = done_ > 0 ? elapsed * (total_ - done_) / done_ : 0.0;
  char b[96];
  std::snprintf(b, sizeof b, "elapsed %.0f s, ETA %.0f s", elapsed, std::max(0.0, eta));
  return b;
}

namespace {

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One run in a child process: `quadstep suite-run --job JSON --result FILE` with the parent's
// --config and --set, its output into `log`. Returns the child's pid.
pid_t spawn_worker(const std::filesystem::path& exe, const SuiteExec& ex, const std::string& job,
                   const std::filesystem::path& result, const std::filesystem::path& log) {
  std::vector<std::string> args = {exe.string(), "suite-run", "--job",
                                   job,          "--result",  result.string()};
  if (!ex.config_dir.empty()) {
    args.push_back("--config");
    args.push_back(ex.config_dir);
  }
  for (const auto& s : ex.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execv(argv[0], argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

}  // namespace

std::vector<nlohmann::json> run_suite(const std::vector<eval::SuiteRun>& runs, const Config& cfg,
                                      const SuiteExec& ex, const RunDone& on_done) {
  std::vector<nlohmann::json> records(runs.size());
  // Serial: every run in this process, in order.
  if (ex.jobs <= 1) {
    for (std::size_t i = 0; i < runs.size(); ++i) {
      records[i] = eval::run_record(runs[i], cfg, ex.record);
      on_done(runs[i], records[i]);
    }
    return records;
  }
  // Parallel: up to `jobs` workers at once, the next run started as one ends.
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe");
  std::filesystem::create_directories(ex.work_dir);
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  auto paths = [&](std::size_t i) {
    const std::string stem = "run_" + std::to_string(runs[i].index);
    return std::make_pair(ex.work_dir / (stem + ".json"), ex.work_dir / (stem + ".log"));
  };
  while (next < runs.size() || !running.empty()) {
    while (next < runs.size() && static_cast<int>(running.size()) < ex.jobs) {
      const auto [result, log] = paths(next);
      std::filesystem::remove(result);
      const nlohmann::json job = {{"run", runs[next].to_json()}, {"record", ex.record.to_json()}};
      running[spawn_worker(exe, ex, job.dump(), result, log)] = next;
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid failed: ") + std::strerror(errno));
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    const auto [result, log] = paths(i);
    // The worker's record, or a failed record saying how the worker ended.
    nlohmann::json rec;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && std::filesystem::exists(result)) {
      try {
        rec = nlohmann::json::parse(read_text(result));
      } catch (const nlohmann::json::exception&) {
        rec =
            eval::failed_record(runs[i], "the worker's result " + result.string() + " is not JSON");
      }
    } else {
      std::string how = WIFSIGNALED(status)
                            ? "killed by signal " + std::to_string(WTERMSIG(status))
                            : "exited with code " + std::to_string(WEXITSTATUS(status));
      std::string tail = read_text(log);
      if (tail.size() > 300) tail = tail.substr(tail.size() - 300);
      while (!tail.empty() && tail.back() == '\n') tail.pop_back();
      rec = eval::failed_record(runs[i], "worker " + how + " (log " + log.string() + "): " + tail);
    }
    records[i] = std::move(rec);
    on_done(runs[i], records[i]);
  }
  return records;
}

namespace {

// `quadstep suite-run`: one run of a suite in this process, its record written to --result
// (atomically). Hidden: the parallel runner's worker, not a user's command.
void add_suite_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("suite-run", "One run of a suite (the worker of --jobs)");
  cmd->group("");
  static std::string job, result, config_dir;
  static std::vector<std::string> sets;
  cmd->add_option("--job", job, "The run and the record options, JSON")->required();
  cmd->add_option("--result", result, "Where the record goes")->required();
  cmd->add_option("--config", config_dir, "Parameter folder");
  cmd->add_option("--set", sets, "Override one parameter (repeatable)");
  cmd->callback([] {
    Config cfg = load_config(config_dir, sets);
    require_writable_file("--result", result);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(job);
    } catch (const nlohmann::json::exception&) {
      throw_input_error("--job", 0, "", "is not JSON");
    }
    const eval::SuiteRun run = eval::SuiteRun::from_json(j.at("run"));
    const nlohmann::json rec = eval::run_record(
        run, cfg, eval::RecordOptions::from_json(j.value("record", nlohmann::json::object())));
    write_file_atomic(result, rec.dump() + "\n");
  });
}

// "exact,sensed" → the maps, each checked.
std::vector<std::string> parse_maps(const std::string& text) {
  std::vector<std::string> maps;
  std::stringstream ss(text);
  std::string m;
  while (std::getline(ss, m, ','))
    if (m == "exact" || m == "sensed") {
      if (std::find(maps.begin(), maps.end(), m) == maps.end()) maps.push_back(m);
    } else {
      throw_input_error("--map", 0, "", "'" + text + "' is not exact, sensed or exact,sensed");
    }
  if (maps.empty()) throw_input_error("--map", 0, "", "is empty");
  return maps;
}

std::vector<int> to_ints(const std::vector<std::uint64_t>& v) {
  return std::vector<int>(v.begin(), v.end());
}

void add_report(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "report",
      "The paper's Table II, ours beside it: every planner on every course of config/report.yaml "
      "on each map at each seed; writes OUT/bench.json, OUT/report.md and the self-contained "
      "OUT/report/index.html");
  static std::string config_dir, out_dir = "out/report", planner, seeds_text, maps_text, shard_text;
  static std::vector<std::string> sets, only, merge;
  static int jobs = default_jobs();
  static bool no_keyframes = false;
  cmd->add_option("--planner", planner,
                  "coupled, decoupled or all (both); default: report.planners");
  cmd->add_option("--seeds", seeds_text,
                  "Solver seeds: 1..20, 1,2,5 or 1..3,7 (default: report.seeds)");
  cmd->add_option("--map", maps_text, "exact, sensed or exact,sensed (default: report.maps)");
  cmd->add_option("--courses", only, "Only these courses (names of report.courses)")
      ->delimiter(',');
  cmd->add_option("--out", out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--jobs", jobs,
                  "Runs at once, each in its own process (default: the cores; at most "
                  "run.limits.max_jobs)");
  cmd->add_option(
      "--shard", shard_text,
      "Run slice I of N (round robin over the suite) and write its OUT/bench.json only; "
      "build the report from the slices with --merge");
  cmd->add_option("--merge", merge,
                  "Build the report from these slices' bench.json files instead of running (the "
                  "suite options are then ignored)");
  cmd->add_flag("--no-keyframes", no_keyframes, "Skip the rendered keyframe strips");
  cmd->add_option("--config", config_dir, "Parameter folder (default: config/ of the data root)");
  cmd->add_option("--set", sets, "Override one parameter: section.key=value (repeatable)");
  cmd->callback([cmd] {
    Config cfg = load_config(config_dir, sets);
    require_jobs(cfg, jobs);
    const std::filesystem::path out(out_dir);
    eval::ReportOptions ro;
    ro.keyframes = !no_keyframes;
    const auto size = cfg.get_list("report.keyframe_size", 2);
    ro.keyframe_width = static_cast<int>(size[0]);
    ro.keyframe_height = static_cast<int>(size[1]);
    ro.command = "quadstep report";
    for (const auto* o : cmd->get_options())
      if (o->count() > 0 && o->get_name() != "--help")
        for (const auto& r : o->results()) ro.command += " " + o->get_name() + " " + r;
    // --merge: the report from slices, nothing run.
    if (!merge.empty()) {
      require_writable_dir("--out", out);
      std::vector<std::filesystem::path> files(merge.begin(), merge.end());
      const nlohmann::json bench = eval::merge_slices(files);
      std::filesystem::create_directories(out);
      write_file_atomic(out / "bench.json", bench.dump(2) + "\n");
      eval::write_report(bench, cfg, out, ro);
      std::printf(
          "merged %zu slice(s), %zu runs: wrote %s/bench.json, report.md, report/index.html\n",
          files.size(), bench["runs"].size(), out_dir.c_str());
      return;
    }
    // The suite, checked before anything runs.
    const std::vector<std::string> planners =
        planner.empty() ? cfg.get<std::vector<std::string>>("report.planners")
                        : parse_planners(planner);
    const std::vector<std::string> maps = parse_maps(
        maps_text.empty() ? [&] {
          std::string t;
          for (const auto& m : cfg.get<std::vector<std::string>>("report.maps")) t += (t.empty() ? "" : ",") + m;
          return t;
        }()
                          : maps_text);
    // Bounded in number and size before they become ints and runs.
    const std::vector<std::uint64_t> seed_ids = eval::parse_instances(
        seeds_text.empty() ? cfg.get<std::string>("report.seeds") : seeds_text, "--seeds");
    require_count("--seeds", seed_ids.size(),
                  cfg.get_int_in("run.limits.max_seeds", 1, 1'000'000), "run.limits.max_seeds");
    for (std::uint64_t s : seed_ids)
      require_in("--seeds", static_cast<double>(s), 1, cfg.get_positive("run.limits.max_seed"),
                 false, "", "run.limits.max_seed");
    const std::vector<int> seeds = to_ints(seed_ids);
    std::vector<eval::SuiteCourse> courses;
    for (const auto& c : eval::load_report_courses(cfg))
      if (only.empty() || std::find(only.begin(), only.end(), c.name) != only.end())
        courses.push_back(c);
    for (const auto& o : only)
      if (std::none_of(courses.begin(), courses.end(), [&](const auto& c) { return c.name == o; }))
        throw_input_error("--courses", 0, "", "'" + o + "' is not a course of report.courses");
    const Shard shard = parse_shard(shard_text);
    require_writable_dir("--out", out);
    eval::check_run_parameters(cfg);  // every run's parameters, before the suite starts
    const eval::SeedKeys seed_keys = eval::SeedKeys::load(cfg);
    const auto all = eval::expand_suite(planners, maps, courses, seeds, &seed_keys);
    const auto runs = shard.select(all);
    std::printf(
        "report: %zu planner(s) x %zu map(s) x %zu course(s) x %zu seed(s) = %zu runs%s, "
        "%d at once\n",
        planners.size(), maps.size(), courses.size(), seeds.size(), all.size(),
        shard.count > 1 ? (", slice " + shard_text + ": " + std::to_string(runs.size())).c_str()
                        : "",
        jobs);
    std::fflush(stdout);
    SuiteExec ex;
    ex.jobs = jobs;
    ex.config_dir = config_dir;
    ex.sets = sets;
    ex.record.detail = true;
    ex.record.path_period = cfg.get_positive("report.path_period");
    ex.record.keyframes = cfg.get<int>("report.keyframes");
    ex.work_dir = out / "runs";
    double weight = 0;
    for (const auto& r : runs) weight += r.course.duration;
    Progress progress(weight);
    std::size_t done = 0;
    const auto records =
        run_suite(runs, cfg, ex, [&](const eval::SuiteRun& r, const nlohmann::json& rec) {
          const bool ok = rec.value("crossed", false);
          std::string what = ok ? "crossed" : "FAILED";
          if (rec.contains("error"))
            what += ": " + rec["error"].get<std::string>();
          else if (!ok)
            what += ": " + rec.value("result", std::string());
          std::printf(
              "[%zu/%zu] %s: %s; x %.2f of %.2f, %d footholds, sim %.1f s, wall %.1f s; %s\n",
              ++done, runs.size(), r.label().c_str(), what.c_str(), rec.value("x_end", 0.0),
              rec.value("goal_x", 0.0), rec.value("footholds", 0), rec.value("sim_time_s", 0.0),
              rec.value("wall_time_s", 0.0), progress.finished(r.course.duration).c_str());
          std::fflush(stdout);
        });
    int crossed = 0;
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : records) {
      crossed += r.value("crossed", false) ? 1 : 0;
      list.push_back(r);
    }
    const nlohmann::json bench = {
        {"suite", eval::suite_description(planners, maps, courses, seeds, all.size())},
        {"shard", shard.count > 1 ? nlohmann::json(shard_text) : nlohmann::json(nullptr)},
        {"runs", list},
        {"crossed", crossed},
        {"runs_total", runs.size()}};
    std::filesystem::create_directories(out);
    write_file_atomic(out / "bench.json", bench.dump(2) + "\n");
    std::printf("report: %d of %zu runs crossed\n", crossed, runs.size());
    if (shard.count > 1) {
      std::printf(
          "wrote slice %s to %s/bench.json; build the report with `quadstep report --merge "
          "A/bench.json B/bench.json ... --out DIR`\n",
          shard_text.c_str(), out_dir.c_str());
      return;
    }
    eval::write_report(bench, cfg, out, ro);
    std::printf("wrote %s/bench.json, %s/report.md and %s/report/index.html\n", out_dir.c_str(),
                out_dir.c_str(), out_dir.c_str());
  });
}

}  // namespace

void add_report_command(CLI::App& app) {
  add_report(app);
  add_suite_run(app);
}

}  // namespace quadstep::apps
