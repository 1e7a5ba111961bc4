// `quadstep report` and the suite runner it shares with `bench`: the page opens in a real browser
// with a row per course and planner, the figures do not depend on how the suite was run (serial,
// parallel processes, merged slices), bad input is one line and exit 2, and the report's
// arithmetic (Wilson interval, quartiles, base64) against hand-checked values. Every suite here
// is tiny: flat ground to x 0.5 m (about 0.3 s a run).
#include "quadstep/eval/report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "cli_run.h"
#include "quadstep/viz/box_plot.h"
#include "quadstep/viz/data_uri.h"
#include "quadstep/viz/png.h"

namespace {

using quadstep::cli_testing::Result;
using quadstep::cli_testing::run;

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() /
           ("quadstep_report_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  return d;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Two short courses on flat ground (names differ, so the table has a row for each).
const std::string kCourses =
    " --set 'report.courses=[{name: flat_a, terrain: flat, duration: 20, goal: 0.5, source: "
    "test}, {name: flat_b, terrain: flat, duration: 20, goal: 0.4, source: test}]'";

// The run records without what depends on the wall clock (times, planning durations).
nlohmann::json figures(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json o = nlohmann::json::object();
    for (auto& [k, v] : j.items()) {
      const bool time = k.rfind("wall_time", 0) == 0 || k == "real_time_factor" || k == "plan_ms" ||
                        (k.size() > 3 && (k.ends_with("_ms") || k.ends_with("_us")));
      if (!time) o[k] = figures(v);
    }
    return o;
  }
  if (j.is_array()) {
    nlohmann::json a = nlohmann::json::array();
    for (auto& v : j) a.push_back(figures(v));
    return a;
  }
  return j;
}

// Runs `chromium ARGS` (root needs --no-sandbox); false when there is no chromium.
bool chromium(const std::string& args, std::string* out = nullptr) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) return false;
  const std::string sandbox = geteuid() == 0 ? " --no-sandbox" : "";
  const std::string cmd = "timeout 120 chromium --headless --disable-gpu" + sandbox + " " + args +
                          (out ? "" : " > /dev/null") + " 2> /dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0)
    if (out) out->append(buf, n);
  return pclose(p) == 0;
}

// The report of two courses × both planners × one seed opens in headless Chromium: the screenshot
// is a picture (not one flat colour) and the page's Table II holds one row per course and planner.
// The decoupled runs are there whatever they do: a run that fails or throws is a failed row,
// never a missing one.
TEST(Report, OpensInHeadlessChromiumWithARowPerCourseAndPlanner) {
  const auto out = temp_dir("page");
  const Result r =
      run("report --planner all --seeds 1 --map exact --jobs 2 --out " + out.string() + kCourses);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[4/4]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ETA"), std::string::npos) << r.out;
  const auto page = out / "report" / "index.html";
  ASSERT_TRUE(std::filesystem::exists(page));
  ASSERT_TRUE(std::filesystem::exists(out / "report.md"));
  // Self-contained: every picture inline, nothing fetched.
  const std::string html = slurp(page);
  EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  const auto shot = out / "shot.png";
  if (!chromium("--screenshot=" + shot.string() + " --window-size=1280,1600 file://" +
                page.string()))
    GTEST_SKIP() << "no chromium (scripts/install-deps.sh installs it)";
  const quadstep::viz::Image img = quadstep::viz::read_png(shot);
  ASSERT_EQ(img.width(), 1280);
  std::set<int> colours;
  for (int y = 0; y < img.height(); y += 7)
    for (int x = 0; x < img.width(); x += 7) {
      const auto c = img.at(x, y);
      colours.insert(c.r << 16 | c.g << 8 | c.b);
    }
  EXPECT_GT(colours.size(), 20u) << "the screenshot is blank";
  std::string dom;
  ASSERT_TRUE(chromium("--dump-dom file://" + page.string(), &dom));
  const std::regex row("<tr class=\"run-row\" data-course=\"([a-z_]+)\" data-planner=\"([a-z]+)\"");
  std::set<std::string> rows;
  int n = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), row); it != std::sregex_iterator();
       ++it, ++n)
    rows.insert((*it)[1].str() + "/" + (*it)[2].str());
  EXPECT_EQ(n, 4) << "rows in the browser's table";
  EXPECT_EQ(rows, (std::set<std::string>{"flat_a/coupled", "flat_a/decoupled", "flat_b/coupled",
                                         "flat_b/decoupled"}));
  const auto bench = nlohmann::json::parse(slurp(out / "bench.json"));
  ASSERT_EQ(bench["runs"].size(), 4u);
  for (const auto& j : bench["runs"]) EXPECT_TRUE(j.contains("crossed")) << j.dump();
}

// The same suite (one course, both planners: the coupled one at two seeds, the decoupled one at
// one, since it draws no random number on the exact map) serially in one process, as two
// parallel processes and as two slices merged: the same records, times aside.
TEST(Report, SerialParallelAndMergedShardsGiveTheSameFigures) {
  const auto d = temp_dir("det");
  const std::string suite =
      " --planner all --seeds 1,2 --map exact --no-keyframes --courses flat_a" + kCourses +
      " --out ";
  ASSERT_EQ(run("report --jobs 1" + suite + (d / "serial").string()).code, 0);
  ASSERT_EQ(run("report --jobs 2" + suite + (d / "parallel").string()).code, 0);
  for (const char* s : {"1/2", "2/2"}) {
    const Result r = run("report --jobs 1 --shard " + std::string(s) + suite +
                         (d / ("shard" + std::string(1, s[0]))).string());
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("slice " + std::string(s)), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(d / ("shard" + std::string(1, s[0])) / "report.md"));
  }
  const Result m =
      run("report --no-keyframes --merge " + (d / "shard1" / "bench.json").string() + " " +
          (d / "shard2" / "bench.json").string() + " --out " + (d / "merged").string());
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_TRUE(std::filesystem::exists(d / "merged" / "report" / "index.html"));
  const auto serial = nlohmann::json::parse(slurp(d / "serial" / "bench.json"));
  ASSERT_EQ(serial["runs"].size(), 3u);
  EXPECT_EQ(serial["runs"][2]["planner"], "decoupled");
  EXPECT_GT(serial["runs"][0]["touchdowns"].size(), 3u);
  EXPECT_GT(serial["runs"][0]["com_path"].size(), 10u);
  const auto expect = figures(serial["runs"]);
  EXPECT_EQ(figures(nlohmann::json::parse(slurp(d / "parallel" / "bench.json"))["runs"]), expect);
  EXPECT_EQ(figures(nlohmann::json::parse(slurp(d / "merged" / "bench.json"))["runs"]), expect);
  // Two seeds differ somewhere, so equal records are not equal by accident.
  EXPECT_NE(figures(serial["runs"][0]["com_path"]), figures(serial["runs"][1]["com_path"]));
  // A slice missing from the merge is named.
  const Result half = run("report --merge " + (d / "shard1" / "bench.json").string() + " --out " +
                          (d / "half").string());
  EXPECT_EQ(half.code, 2) << half.out;
  EXPECT_NE(half.out.find("lack run(s) 1"), std::string::npos) << half.out;
}

// `bench --planner all --jobs 2`: both planners' records carry "planner", and bench.md puts them
// side by side in one table per course.
TEST(Report, BenchRunsBothPlannersSideBySide) {
  const auto out = temp_dir("bench");
  const Result r =
      run("bench --planner all --jobs 2 --seeds 1 --set 'bench.courses=[{terrain: "
          "flat, duration: 20, goal: 0.5}]' --out " +
          out.string());
  ASSERT_TRUE(r.code == 0 || r.code == 3) << r.out;
  const auto j = nlohmann::json::parse(slurp(out / "bench.json"));
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["planner"], "coupled");
  EXPECT_EQ(j["runs"][1]["planner"], "decoupled");
  EXPECT_TRUE(j["runs"][0]["crossed"].get<bool>());
  const std::string md = slurp(out / "bench.md");
  EXPECT_NE(md.find("**flat (to x 0.50)**"), std::string::npos) << md;
  EXPECT_NE(md.find("| coupled | 1 of 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| decoupled |"), std::string::npos) << md;
}

TEST(Report, BadInputExitsWithCode2AndOneLine) {
  const auto out = temp_dir("bad").string();
  for (const std::string& c :
       {"report --shard 3/2 --out " + out, "report --shard x --out " + out,
        "report --planner fast --out " + out, "report --map nonsense --out " + out,
        "report --seeds 0 --out " + out, "report --courses nowhere --out " + out,
        "report --merge /no/such/bench.json --out " + out,
        "report --set 'report.courses=[{name: a, terrain: flat}]' --out " + out,
        "bench --planner fast --out " + out, "bench --shard 0/2 --out " + out}) {
    SCOPED_TRACE(c);
    const Result r = run(c);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "bench.json"));
  }
}

// Hand-checked values: Wilson 95 % for 8 of 10 is 0.4902–0.9433 (Wilson 1927's formula worked by
// hand: centre 0.7167, half width 0.2266); 0 of 2 and 2 of 2 mirror each other; quartiles of type 7
// (NumPy's default) of 1..4; RFC 4648's base64 test vectors.
TEST(Report, WilsonIntervalQuartilesAndBase64) {
  const auto w = quadstep::eval::wilson_interval(8, 10);
  EXPECT_NEAR(w.lo, 0.4902, 1e-4);
  EXPECT_NEAR(w.hi, 0.9433, 1e-4);
  const auto z = quadstep::eval::wilson_interval(0, 2), a = quadstep::eval::wilson_interval(2, 2);
  EXPECT_DOUBLE_EQ(z.lo, 0.0);
  EXPECT_NEAR(z.hi, 1.0 - a.lo, 1e-12);
  EXPECT_NEAR(a.lo, 0.3424, 1e-4);
  const auto s = quadstep::viz::box_stats({4, 1, NAN, 3, 2});
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.q1, 1.75);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.q3, 3.25);
  EXPECT_EQ(quadstep::viz::base64_encode(""), "");
  EXPECT_EQ(quadstep::viz::base64_encode("f"), "Zg==");
  EXPECT_EQ(quadstep::viz::base64_encode("fo"), "Zm8=");
  EXPECT_EQ(quadstep::viz::base64_encode("foo"), "Zm9v");
  EXPECT_EQ(quadstep::viz::base64_encode("foobar"), "Zm9vYmFy");
}

}  // namespace
