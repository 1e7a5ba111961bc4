// report.md and report/index.html from a suite's records (report.h write_report).
#include <mujoco/mujoco.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>

#include "quadstep/core/error.h"
#include "quadstep/core/math.h"
#include "quadstep/core/paths.h"
#include "quadstep/eval/report.h"
#include "quadstep/eval/run_pictures.h"
#include "quadstep/robot/robot_model.h"
#include "quadstep/sim/renderer.h"
#include "quadstep/sim/world.h"
#include "quadstep/terrain/terrain_spec.h"
#include "quadstep/viz/box_plot.h"
#include "quadstep/viz/data_uri.h"
#include "quadstep/viz/plot.h"
#include "quadstep/viz/png.h"

namespace quadstep::eval {
namespace {

using nlohmann::json;

// A figure of the tables and plots (config/report.yaml report.table2 / figures / box_plots): the
// record key, its label, the factor to the shown unit, decimals, and the paper's column.
struct Figure {
  std::string key, label, paper;
  double scale = 1;
  int decimals = 2;
};

std::vector<Figure> load_figures(const Config& cfg, const std::string& field) {
  std::vector<Figure> out;
  const YAML::Node list = cfg.node(field);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    if (!n.IsMap() || !n["key"] || !n["label"])
      throw_input_error(cfg.file_of(field), n.Mark().line + 1,
                        field + "[" + std::to_string(i) + "]", "needs key and label");
    Figure f;
    f.key = n["key"].as<std::string>();
    f.label = n["label"].as<std::string>();
    f.scale = n["scale"] ? n["scale"].as<double>() : 1.0;
    f.decimals = n["decimals"] ? n["decimals"].as<int>() : 2;
    if (n["paper"]) f.paper = n["paper"].as<std::string>();
    out.push_back(f);
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string fmt(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

const char* kMissing = "—";

// The runs of one course, planner and map.
struct Cell {
  std::vector<const json*> runs;
  int crossed() const {
    int k = 0;
    for (const json* r : runs) k += r->value("crossed", false) ? 1 : 0;
    return k;
  }
  // A figure's values over the crossed runs that have it (× scale).
  std::vector<double> values(const Figure& f, bool crossed_only = true) const {
    std::vector<double> v;
    for (const json* r : runs) {
      if (crossed_only && !r->value("crossed", false)) continue;
      const json* x = find_figure(*r, f.key);
      if (x && x->is_number())
        v.push_back(f.scale * x->get<double>());
      else if (x && x->is_boolean())
        v.push_back(f.scale * (x->get<bool>() ? 1.0 : 0.0));
    }
    return v;
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  return viz::box_stats(std::move(v)).median;
}

std::string median_text(const std::vector<double>& v, int decimals, bool range) {
  if (v.empty()) return kMissing;
  const viz::BoxStats s = viz::box_stats(v);
  std::string t = fmt(s.median, decimals);
  if (range && s.n > 1 && fmt(s.min, decimals) != fmt(s.max, decimals))
    t += " (" + fmt(s.min, decimals) + "–" + fmt(s.max, decimals) + ")";
  return t;
}

std::string success_text(int k, int n) {
  if (n == 0) return kMissing;
  const Interval w = wilson_interval(k, n);
  return std::to_string(k) + "/" + std::to_string(n) + " (" + fmt(100.0 * w.lo, 0) + "–" +
         fmt(100.0 * w.hi, 0) + " %)";
}

// The paper's figure for a Table II row, planner and column; NaN when the paper has none.
double paper_value(const Config& cfg, const std::string& row, const std::string& column,
                   const std::string& planner) {
  if (row.empty() || column.empty()) return NAN;
  const std::string k = "paper_table2.rows." + row + "." + column + "." + planner;
  return cfg.has(k) ? cfg.get<double>(k) : NAN;
}

// Keyframes of one run re-posed in a scene of its terrain and rendered: the base pose (and the
// joints when the record has them; the default posture otherwise). Empty, with `why` set, when no
// picture can be made.
std::vector<viz::Image> render_keyframes(const terrain::TerrainSpec& spec, const json& frames,
                                         const Config& cfg, int w, int h, std::string& why) {
  const std::string xml = data_path(cfg.get<std::string>("sim.robot_model")).string();
  sim::World world(spec, xml);
  world.reset(robot::RobotModel(xml).default_posture());
  sim::Renderer::Options ro;
  ro.width = w;
  ro.height = h;
  sim::Renderer renderer(world.model(), ro);
  if (!renderer.available()) {
    why = renderer.unavailable_reason();
    return {};
  }
  const mjModel* m = world.model();
  mjData* d = world.data();
  int free_adr = -1;
  for (int j = 0; j < m->njnt; ++j)
    if (m->jnt_type[j] == mjJNT_FREE) free_adr = m->jnt_qposadr[j];
  std::vector<viz::Image> out;
  for (const json& f : frames) {
    const std::vector<double> b = f.at("base").get<std::vector<double>>();
    if (free_adr >= 0 && b.size() == 6) {
      const Quat q(rpy_to_matrix(Vec3(b[3], b[4], b[5])));
      const double qpos[7] = {b[0], b[1], b[2], q.w(), q.x(), q.y(), q.z()};
      std::copy(qpos, qpos + 7, d->qpos + free_adr);
    }
    if (f.contains("joints")) {
      const std::vector<double> q = f["joints"].get<std::vector<double>>();
      static const char* kJ[] = {"haa", "hfe", "kfe"};
      for (Foot foot : kFeet)
        for (int j = 0; j < 3; ++j) {
          const std::string name = std::string(foot_name(foot)) + "_" + kJ[j] + "_joint";
          const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
          if (id >= 0) d->qpos[m->jnt_qposadr[id]] = q[static_cast<std::size_t>(3 * idx(foot) + j)];
        }
    }
    mj_forward(m, d);
    viz::Image img;
    if (!renderer.render(d, img)) {
      why = renderer.unavailable_reason();
      return {};
    }
    // The time on a dark box in the top-left corner.
    const std::string label = "t = " + fmt(f.value("t", 0.0), 1) + " s";
    const viz::TextSize ts = viz::Image::text_size(label, 3.0);
    img.fill_rect(0, 0, ts.width + 16, ts.height + 16, viz::colors::kBlack, 0.6);
    img.text(8, 8, label, viz::colors::kWhite, 3.0);
    out.push_back(std::move(img));
  }
  return out;
}

// Frames side by side.
viz::Image strip(const std::vector<viz::Image>& frames) {
  int w = 0, h = 0;
  for (const auto& f : frames) {
    w += f.width() + 4;
    h = std::max(h, f.height());
  }
  viz::Image s(std::max(1, w - 4), std::max(1, h), viz::colors::kWhite);
  int x = 0;
  for (const auto& f : frames) {
    s.blit(f, x, 0);
    x += f.width() + 4;
  }
  return s;
}

// A picture in both outputs: a PNG in report/ (report.md links it) and a data: URI in the page.
struct Pictures {
  std::filesystem::path dir;
  std::vector<std::filesystem::path> written;
  std::string add(const std::string& name, const viz::Image& img, std::string& md,
                  const std::string& alt) {
    viz::write_png(dir / name, img);
    written.push_back(dir / name);
    md += "![" + alt + "](report/" + name + ")\n\n";
    return "<img alt=\"" + html_escape(alt) + "\" src=\"" + viz::png_data_uri(img) + "\">\n";
  }
};

const char* kStyle = R"(<style>
body{font-family:sans-serif;margin:1.5em;max-width:1500px;color:#222}
table{border-collapse:collapse;margin:0.8em 0;font-size:14px}
th,td{border:1px solid #bbb;padding:3px 7px;text-align:right}
td{white-space:nowrap}
th{background:#eee} td.name{text-align:left}
td.paper{background:#f4f4ff} td.fail{color:#b00}
img{max-width:100%;border:1px solid #ddd;margin:4px 0}
.note{background:#fff8e0;border:1px solid #e0c060;padding:6px 10px}
code{background:#f2f2f2;padding:1px 3px}
.wide{overflow-x:auto}
</style>)";

}  // namespace

std::vector<std::filesystem::path> write_report(const json& bench, const Config& cfg,
                                                const std::filesystem::path& out,
                                                const ReportOptions& options) {
  if (!bench.contains("suite") || !bench.contains("runs"))
    throw_input_error("bench.json", 0, "suite", "missing: not a bench.json of quadstep report");
  const json& suite = bench["suite"];
  const auto planners = suite.at("planners").get<std::vector<std::string>>();
  const auto maps = suite.at("maps").get<std::vector<std::string>>();
  const auto seeds = suite.at("seeds").get<std::vector<int>>();
  const std::vector<Figure> table2 = load_figures(cfg, "report.table2");
  const std::vector<Figure> figures = load_figures(cfg, "report.figures");
  const std::vector<Figure> boxes = load_figures(cfg, "report.box_plots");
  // The runs by course, planner and map.
  std::map<std::string, std::map<std::string, std::map<std::string, Cell>>> cells;
  for (const json& r : bench["runs"])
    cells[r.at("course").get<std::string>()][r.at("planner").get<std::string>()]
         [r.at("map").get<std::string>()]
             .runs.push_back(&r);
  std::vector<json> courses(suite["courses"].begin(), suite["courses"].end());

  Pictures pics{out / "report", {}};
  std::filesystem::create_directories(pics.dir);
  std::string html, md;
  std::string seed_text = std::to_string(seeds.size()) + " seed(s)";
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>quadstep "
      "report</title>" +
      std::string(kStyle) +
      "</head><body>\n<h1>quadstep report: the paper's Table II, ours "
      "beside it</h1>\n";
  const int crossed = bench.value("crossed", 0), total = bench.value("runs_total", 0);
  std::string intro = "`" + options.command + "`: " + std::to_string(total) + " runs (" +
                      std::to_string(planners.size()) + " planner(s) x " +
                      std::to_string(maps.size()) + " map(s) x " + std::to_string(courses.size()) +
                      " course(s) x " + seed_text + "), " + std::to_string(crossed) + " crossed.";
  md += "# quadstep report: the paper's Table II, ours beside it\n\n" + intro + "\n\n";
  html += "<p><code>" + html_escape(options.command) +
          "</code>: " + html_escape(intro.substr(options.command.size() + 4)) + "</p>\n";
  // Item 6 of issue 24: a report without the decoupled planner says so.
  if (std::find(planners.begin(), planners.end(), "decoupled") == planners.end()) {
    const std::string note =
        "The coupled planner alone: the decoupled planner's column is not in this report "
        "(config/report.yaml report.planners; `--planner all` runs both).";
    md += "> " + note + "\n\n";
    html += "<p class=\"note\">" + html_escape(note) + "</p>\n";
  }
  // A planner and map whose runs draw no random number ran one seed (report.seed_keys).
  for (const auto& p : planners)
    for (const auto& map : maps) {
      std::size_t most = 0;
      for (const json& c : courses) most = std::max(most, cells[c.at("name")][p][map].runs.size());
      if (seeds.size() > 1 && most == 1) {
        const std::string note = "The " + p + " planner on the " + map +
                                 " map draws no random number: one run per course, not one per "
                                 "seed (config/report.yaml report.seed_keys).";
        md += "> " + note + "\n\n";
        html += "<p class=\"note\">" + html_escape(note) + "</p>\n";
      }
    }
  const std::string paper_source = cfg.get<std::string>("paper_table2.source");
  const std::string basis =
      "Figures: the median over the crossed runs (range in the detailed table); success: "
      "crossed of run, with its 95 % Wilson interval. Paper: " +
      paper_source + ".";
  md += basis + "\n\n";
  html += "<p>" + html_escape(basis) + "</p>\n";

  // ---- Table II, ours vs the paper: a row per course and planner, a column group per map ----
  {
    std::string h =
        "<h2>Table II, ours vs the paper</h2>\n<table id=\"table2\"><thead><tr>"
        "<th rowspan=\"2\">course</th><th rowspan=\"2\">planner</th>";
    std::string mh = "| course | planner |", sep = "|---|---|";
    std::string h2;
    for (const auto& map : maps) {
      h += "<th colspan=\"" + std::to_string(table2.size() + 1) + "\">ours, " + map + " map</th>";
      h2 += "<th>success</th>";
      mh += " " + map + ": success |";
      sep += "---|";
      for (const Figure& f : table2) {
        h2 += "<th>" + html_escape(f.label) + "</th>";
        mh += " " + map + ": " + f.label + " |";
        sep += "---|";
      }
    }
    int paper_cols = 1;
    h2 += "<th>success</th>";
    mh += " paper: success |";
    sep += "---|";
    for (const Figure& f : table2)
      if (!f.paper.empty()) {
        h2 += "<th>" + html_escape(f.label) + "</th>";
        mh += " paper: " + f.label + " |";
        sep += "---|";
        ++paper_cols;
      }
    h += "<th colspan=\"" + std::to_string(paper_cols) + "\">paper (Table II)</th></tr><tr>" + h2 +
         "</tr></thead><tbody>\n";
    md += "## Table II, ours vs the paper\n\n" + mh + "\n" + sep + "\n";
    for (const json& c : courses) {
      const std::string name = c.at("name"), row = c.value("paper", "");
      for (const auto& p : planners) {
        h += "<tr class=\"run-row\" data-course=\"" + html_escape(name) + "\" data-planner=\"" +
             html_escape(p) + "\"><td class=\"name\">" + html_escape(name) +
             "</td><td class=\"name\">" + html_escape(p) + "</td>";
        std::string m = "| " + name + " | " + p + " |";
        for (const auto& map : maps) {
          const Cell& cell = cells[name][p][map];
          const std::string s = success_text(cell.crossed(), static_cast<int>(cell.runs.size()));
          h += std::string("<td") +
               (cell.crossed() < static_cast<int>(cell.runs.size()) ? " class=\"fail\"" : "") +
               ">" + html_escape(s) + "</td>";
          m += " " + s + " |";
          for (const Figure& f : table2) {
            const auto v = cell.values(f);
            const std::string t = v.empty() ? kMissing : fmt(median(v), f.decimals);
            h += "<td>" + t + "</td>";
            m += " " + t + " |";
          }
        }
        const double ps = paper_value(cfg, row, "success", p);
        const std::string pst = std::isfinite(ps) ? fmt(100 * ps, 0) + " %" : kMissing;
        h += "<td class=\"paper\">" + pst + "</td>";
        m += " " + pst + " |";
        for (const Figure& f : table2)
          if (!f.paper.empty()) {
            const double v = paper_value(cfg, row, f.paper, p);
            const std::string t = std::isfinite(v) ? fmt(v, f.decimals) : kMissing;
            h += "<td class=\"paper\">" + t + "</td>";
            m += " " + t + " |";
          }
        h += "</tr>\n";
        md += m + "\n";
      }
    }
    html += "<div class=\"wide\">" + h + "</tbody></table></div>\n";
    md += "\n";
    const std::string ps = cfg.get<std::string>("paper_table2.notes");
    html += "<p>" + html_escape(ps) + "</p>\n";
    md += ps + "\n\n";
  }

  // ---- every figure, and the failures ----
  {
    std::string h =
        "<h2>Every figure (median and range over the crossed runs)</h2>\n"
        "<table id=\"figures\"><thead><tr><th>course</th><th>planner</th><th>map</th>"
        "<th>crossed</th>";
    std::string mh = "| course | planner | map | crossed |", sep = "|---|---|---|---|";
    for (const Figure& f : figures) {
      h += "<th>" + html_escape(f.label) + "</th>";
      mh += " " + f.label + " |";
      sep += "---|";
    }
    h += "</tr></thead><tbody>\n";
    md += "## Every figure (median and range over the crossed runs)\n\n" + mh + "\n" + sep + "\n";
    std::string fails;
    for (const json& c : courses)
      for (const auto& p : planners)
        for (const auto& map : maps) {
          const std::string name = c.at("name");
          const Cell& cell = cells[name][p][map];
          const std::string s = success_text(cell.crossed(), static_cast<int>(cell.runs.size()));
          h += "<tr><td class=\"name\">" + html_escape(name) + "</td><td class=\"name\">" + p +
               "</td><td class=\"name\">" + map + "</td><td>" + html_escape(s) + "</td>";
          std::string m = "| " + name + " | " + p + " | " + map + " | " + s + " |";
          for (const Figure& f : figures) {
            const std::string t = median_text(cell.values(f), f.decimals, true);
            h += "<td>" + html_escape(t) + "</td>";
            m += " " + t + " |";
          }
          h += "</tr>\n";
          md += m + "\n";
          for (const json* r : cell.runs)
            if (!r->value("crossed", false)) {
              std::string why = r->contains("error") ? (*r)["error"].get<std::string>()
                                                     : r->value("result", std::string("failed"));
              fails += "<li>" +
                       html_escape(name + " " + p + " " + map + " seed " +
                                   std::to_string(r->value("seed", 0)) + ": " + why) +
                       "</li>\n";
            }
        }
    html += "<div class=\"wide\">" + h + "</tbody></table></div>\n";
    md += "\n";
    html += "<h3>Failed runs</h3>\n" +
            (fails.empty() ? std::string("<p>none</p>\n") : "<ul>" + fails + "</ul>\n");
  }

  // ---- spread over seeds: a box plot per figure, a box per planner and map in each course ----
  html += "<h2>Spread over the seeds</h2>\n";
  md += "## Spread over the seeds\n\n";
  for (const Figure& f : boxes) {
    viz::BoxPlot bp(f.label + " per course (crossed runs)", f.label);
    bool any = false;
    for (const json& c : courses)
      for (const auto& p : planners)
        for (const auto& map : maps) {
          const auto v = cells[c.at("name")][p][map].values(f);
          any |= !v.empty();
          bp.add(c.at("name"), p + " " + map, v);
        }
    if (!any) {
      html += "<p>" + html_escape(f.label) + ": no run has <code>" + f.key + "</code>.</p>\n";
      md += f.label + ": no run has `" + f.key + "`.\n\n";
      continue;
    }
    html += pics.add("box_" + f.key + ".png",
                     bp.render(std::max<int>(900, 150 * courses.size()), 460), md, f.label);
  }

  // ---- the planning-time distribution: a histogram of every cycle per planner and map ----
  {
    std::map<std::string, std::vector<double>> ms;
    double hi = 0;
    for (const json& r : bench["runs"])
      if (r.contains("plan_ms"))
        for (const auto& v : r["plan_ms"]) {
          ms[r["planner"].get<std::string>() + " " + r["map"].get<std::string>()].push_back(v);
          hi = std::max(hi, v.get<double>());
        }
    html += "<h2>Planning time per cycle</h2>\n";
    md += "## Planning time per cycle\n\n";
    if (ms.empty() || hi <= 0) {
      html += "<p>No planning cycles recorded.</p>\n";
    } else {
      const int bins = 40;
      const double width = hi / bins;
      viz::Plot plot("planning time per cycle, every cycle of every run", "ms", "share of cycles");
      for (const auto& [name, v] : ms) {
        std::vector<double> x, y;
        std::vector<double> count(bins, 0.0);
        for (double t : v) count[std::min(bins - 1, static_cast<int>(t / width))] += 1.0;
        // A step outline: each bin's share from its left to its right edge.
        for (int b = 0; b < bins; ++b) {
          x.push_back(b * width);
          y.push_back(count[b] / v.size());
          x.push_back((b + 1) * width);
          y.push_back(count[b] / v.size());
        }
        const viz::BoxStats s = viz::box_stats(v);
        plot.add_series(name + ": median " + fmt(s.median, 0) + " ms, max " + fmt(s.max, 0) +
                            " ms, " + std::to_string(v.size()) + " cycles",
                        x, y, std::nullopt, 2.0);
      }
      html += pics.add("planning_time.png", plot.render(1000, 420), md, "planning time");
    }
  }

  // ---- per course: its geometry, the top views of every seed, the keyframe strip ----
  html += "<h2>The courses</h2>\n";
  md += "## The courses\n\n";
  bool render_ok = options.keyframes;
  std::string render_why = options.keyframes ? "" : "not asked for (--no-keyframes)";
  for (const json& c : courses) {
    const std::string name = c.at("name");
    const terrain::TerrainSpec spec =
        terrain::TerrainSpec::load(c.at("terrain").get<std::string>());
    const std::string head = name + " (terrain " + c.at("terrain").get<std::string>() + ", " +
                             fmt(c.at("duration").get<double>(), 0) + " s allowed)";
    html += "<h3>" + html_escape(head) + "</h3>\n<p>" + html_escape(spec.description()) +
            ". Geometry: " + html_escape(c.value("source", "")) + "</p>\n";
    md += "### " + head + "\n\n" + spec.description() + ". Geometry: " + c.value("source", "") +
          "\n\n";
    for (const auto& p : planners)
      for (const auto& map : maps) {
        std::vector<RunTrace> traces;
        for (const json* r : cells[name][p][map].runs) {
          RunTrace t;
          t.label = "seed " + std::to_string(r->value("seed", 0));
          t.crossed = r->value("crossed", false);
          if (r->contains("com_path"))
            for (const auto& q : (*r)["com_path"]) t.com.emplace_back(q[0], q[1]);
          if (r->contains("touchdowns"))
            for (const auto& q : (*r)["touchdowns"]) {
              Foot foot = Foot::LF;
              for (Foot f : kFeet)
                if (foot_name(f) == q[2].get<std::string>()) foot = f;
              t.touchdowns.push_back({foot, Vec2(q[0], q[1])});
            }
          if (!t.com.empty()) traces.push_back(std::move(t));
        }
        if (traces.empty()) continue;
        html += pics.add("top_" + name + "_" + p + "_" + map + ".png",
                         course_top_view(spec, traces,
                                         name + ", " + p + " planner, " + map +
                                             " map: every seed's CoM path and touch-downs",
                                         800),
                         md, name + " " + p + " " + map);
      }
    // The keyframe strip: the first run with poses (first planner, map and seed).
    const json* first = nullptr;
    for (const auto& p : planners)
      for (const auto& map : maps)
        for (const json* r : cells[name][p][map].runs)
          if (!first && r->contains("keyframes") && !(*r)["keyframes"].empty()) first = r;
    if (first && render_ok) {
      std::string why;
      const auto frames = render_keyframes(spec, (*first)["keyframes"], cfg, options.keyframe_width,
                                           options.keyframe_height, why);
      if (frames.empty()) {
        render_ok = false;
        render_why = why;
      } else {
        html += "<p>Keyframes: " + html_escape((*first)["planner"].get<std::string>()) +
                " planner, " + html_escape((*first)["map"].get<std::string>()) + " map, seed " +
                std::to_string(first->value("seed", 0)) +
                (first->at("keyframes")[0].contains("joints")
                     ? ""
                     : " (the log has no joint angles: legs in the default posture)") +
                "</p>\n";
        html += pics.add("keyframes_" + name + ".png", strip(frames), md, name + " keyframes");
      }
    }
    if (!render_ok) {
      html += "<p class=\"note\">Keyframes skipped: " + html_escape(render_why) + "</p>\n";
      md += "Keyframes skipped: " + render_why + "\n\n";
    }
  }
  html += "</body></html>\n";
  write_file_atomic(pics.dir / "index.html", html);
  write_file_atomic(out / "report.md", md);
  pics.written.push_back(pics.dir / "index.html");
  pics.written.push_back(out / "report.md");
  return pics.written;
}

}  // namespace quadstep::eval
