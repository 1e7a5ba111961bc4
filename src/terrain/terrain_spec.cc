#include "quadstep/terrain/terrain_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include "quadstep/core/error.h"
#include "quadstep/core/input_limits.h"
#include "quadstep/core/paths.h"

namespace quadstep::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;
// Points this close to an element's edge still count as on it (edges are sharp otherwise).
constexpr double kEdgeEps = 1e-9;
// Ramps steeper than this make no sense for a walking robot and give degenerate boxes.
constexpr double kMaxRampAngleDeg = 60.0;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

// ---- strict YAML reading: every error names file, line and field ----

// The entries of one YAML mapping, keyed by name, with the mapping's path for messages.
struct Fields {
  YAML::Node map;
  std::string path;  // "" at top level, else "start." / "boxes[2]."
  std::map<std::string, YAML::Node> entries;
};

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& field,
                         const std::string& problem) const {
    throw_input_error(file_, n.Mark().line + 1, field, problem);
  }

  // Reads a mapping, rejecting duplicate keys and keys not in `allowed`.
  Fields fields(const YAML::Node& map, const std::string& field,
                std::initializer_list<std::string_view> allowed) const {
    if (!map.IsMap()) fail(map, field, "must be a mapping");
    Fields f{map, field.empty() ? "" : field + ".", {}};
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, field, "has a non-scalar key");
      const std::string key = kv.first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(kv.first, f.path + key, "unknown field (allowed: " + list + ")");
      }
      if (f.entries.count(key)) fail(kv.first, f.path + key, "appears twice");
      f.entries.emplace(key, kv.second);
    }
    return f;
  }

  const YAML::Node* optional(const Fields& f, const std::string& key) const {
    const auto it = f.entries.find(key);
    return it == f.entries.end() ? nullptr : &it->second;
  }
  const YAML::Node& required(const Fields& f, const std::string& key) const {
    const auto it = f.entries.find(key);
    if (it == f.entries.end()) fail(f.map, f.path + key, "missing required field");
    return it->second;
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "must be a number");
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, field, "must be a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, field, "must be finite");
    return v;
  }
  double positive(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    if (!(v > 0.0)) fail(n, field, "must be positive, got " + num(v));
    return v;
  }
  // A position, m: |v| within run.limits.coordinate (config/run.yaml), so that no terrain asks
  // for a costmap the memory cannot hold.
  double coordinate(const YAML::Node& n, const std::string& field) const {
    const double v = number(n, field);
    const double lim = input_limits().coordinate;
    if (std::abs(v) > lim)
      fail(n, field, "must be within ±" + num(lim) + " m (run.limits.coordinate), got " + num(v));
    return v;
  }
  // An extent, m: positive and at most run.limits.element_size.
  double extent(const YAML::Node& n, const std::string& field) const {
    const double v = positive(n, field);
    check_extent(n, field, v);
    return v;
  }
  void check_extent(const YAML::Node& n, const std::string& field, double v) const {
    const double lim = input_limits().element_size;
    if (v > lim)
      fail(n, field, "must be at most " + num(lim) + " m (run.limits.element_size), got " + num(v));
  }
  int count(const YAML::Node& n, const std::string& field, int min) const {
    if (!n.IsScalar()) fail(n, field, "must be an integer");
    int v;
    try {
      v = n.as<int>();
    } catch (const YAML::Exception&) {
      fail(n, field, "must be an integer, got '" + n.Scalar() + "'");
    }
    if (v < min) fail(n, field, "must be at least " + std::to_string(min));
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "must be a string");
    return n.Scalar();
  }
  // A list of `size` positions (each within run.limits.coordinate), or of `size` numbers.
  std::vector<double> list(const YAML::Node& n, const std::string& field, size_t size) const {
    return read_list(n, field, size, true);
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& field, size_t size) const {
    return read_list(n, field, size, false);
  }
  // A list of mappings (a missing or empty entry is an empty list).
  std::vector<YAML::Node> items(const YAML::Node* n, const std::string& field) const {
    std::vector<YAML::Node> out;
    if (n == nullptr || n->IsNull()) return out;
    if (!n->IsSequence()) fail(*n, field, "must be a list");
    for (const auto& item : *n) out.push_back(item);
    return out;
  }

 private:
  std::vector<double> read_list(const YAML::Node& n, const std::string& field, size_t size,
                                bool positions) const {
    if (!n.IsSequence() || n.size() != size)
      fail(n, field, "must be a list of " + std::to_string(size) + " numbers");
    std::vector<double> out;
    for (size_t i = 0; i < size; ++i) {
      const std::string f = field + "[" + std::to_string(i) + "]";
      out.push_back(positions ? coordinate(n[i], f) : number(n[i], f));
    }
    return out;
  }

  std::string file_;
};

// Element names end up in MJCF names and error messages: keep them simple.
bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buf;
}
std::string fmt3(double a, double b, double c) { return fmt(a) + " " + fmt(b) + " " + fmt(c); }


}  // namespace

// ---------------------------------------------------------------------------------------------
// Loading

std::vector<std::string> TerrainSpec::builtin_names() {
  std::vector<std::string> names;
  const auto dir = data_path("terrains");
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml")
      names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

TerrainSpec TerrainSpec::load(const std::string& name_or_path, const std::string& origin) {
  // A path (has a folder or a YAML extension) is read as is; anything else is a built-in name.
  const std::filesystem::path p(name_or_path);
  const bool is_path = name_or_path.find('/') != std::string::npos || p.extension() == ".yaml" ||
                       p.extension() == ".yml";
  if (is_path) return parse(read_input_file(p), p.string());
  const auto file = data_path("terrains/" + name_or_path + ".yaml");
  if (!std::filesystem::is_regular_file(file)) {
    std::string list;
    for (const auto& n : builtin_names()) list += (list.empty() ? "" : ", ") + n;
    throw_input_error(origin, 0, name_or_path,
                      "unknown terrain (built-in: " + list + "; or give a path to a .yaml file)");
  }
  return parse(read_input_file(file), file.string());
}

TerrainSpec TerrainSpec::parse(const std::string& yaml_text, const std::string& file_label) {
  const Reader r(file_label);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw_input_error(file_label, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) r.fail(root, "", "the top level must be a mapping");

  TerrainSpec t;
  t.file_ = file_label;
  const Fields top = r.fields(root, "",
                              {"name", "description", "source", "friction", "start", "goal",
                               "min_allowed_height", "boxes", "ramps", "heightfields"});
  t.name_ = r.text(r.required(top, "name"), "name");
  t.description_ = r.text(r.required(top, "description"), "description");
  if (t.description_.find('\n') != std::string::npos)
    r.fail(r.required(top, "description"), "description", "must be one line");
  t.source_ = r.text(r.required(top, "source"), "source");
  if (const auto* n = r.optional(top, "friction")) t.friction_ = r.positive(*n, "friction");
  if (const auto* n = r.optional(top, "min_allowed_height"))
    t.min_allowed_height_ = r.coordinate(*n, "min_allowed_height");

  const YAML::Node& start_node = r.required(top, "start");
  {
    const Fields f = r.fields(start_node, "start", {"x", "y", "yaw_deg"});
    t.start_.x = r.coordinate(r.required(f, "x"), "start.x");
    t.start_.y = r.coordinate(r.required(f, "y"), "start.y");
    if (const auto* n = r.optional(f, "yaw_deg"))
      t.start_.yaw = r.number(*n, "start.yaw_deg") * kDeg;
  }
  const YAML::Node& goal_node = r.required(top, "goal");
  {
    const Fields f = r.fields(goal_node, "goal", {"x", "y"});
    t.goal_ = {r.coordinate(r.required(f, "x"), "goal.x"),
               r.coordinate(r.required(f, "y"), "goal.y")};
  }

  // Element names must be unique across all lists (they name the MJCF geoms).
  std::set<std::string> names;
  auto read_name = [&](const Fields& f, const std::string& field) {
    const YAML::Node& n = r.required(f, "name");
    std::string s = r.text(n, field + ".name");
    if (!valid_name(s)) r.fail(n, field + ".name", "must be letters, digits, '_', '-' or '.'");
    if (!names.insert(s).second) r.fail(n, field + ".name", "'" + s + "' is used twice");
    return s;
  };

  const auto boxes = r.items(r.optional(top, "boxes"), "boxes");
  for (size_t i = 0; i < boxes.size(); ++i) {
    const std::string field = "boxes[" + std::to_string(i) + "]";
    const Fields f = r.fields(boxes[i], field, {"name", "center", "size", "yaw_deg", "friction"});
    BoxElement b;
    b.name = read_name(f, field);
    const auto c = r.list(r.required(f, "center"), field + ".center", 3);
    b.center = {c[0], c[1], c[2]};
    const YAML::Node& sn = r.required(f, "size");
    const auto s = r.numbers(sn, field + ".size", 3);
    for (int k = 0; k < 3; ++k) {
      if (!(s[k] > 0.0))
        r.fail(sn, field + ".size", "every extent must be positive, got " + num(s[k]));
      r.check_extent(sn, field + ".size", s[k]);
    }
    b.size = {s[0], s[1], s[2]};
    if (const auto* n = r.optional(f, "yaw_deg")) b.yaw = r.number(*n, field + ".yaw_deg") * kDeg;
    if (const auto* n = r.optional(f, "friction")) b.friction = r.positive(*n, field + ".friction");
    t.boxes_.push_back(b);
  }

  const auto ramps = r.items(r.optional(top, "ramps"), "ramps");
  for (size_t i = 0; i < ramps.size(); ++i) {
    const std::string field = "ramps[" + std::to_string(i) + "]";
    const Fields f = r.fields(
        ramps[i], field,
        {"name", "from", "length", "width", "angle_deg", "yaw_deg", "thickness", "friction"});
    RampElement m;
    m.name = read_name(f, field);
    const auto p = r.list(r.required(f, "from"), field + ".from", 3);
    m.from = {p[0], p[1], p[2]};
    m.length = r.extent(r.required(f, "length"), field + ".length");
    m.width = r.extent(r.required(f, "width"), field + ".width");
    const YAML::Node& an = r.required(f, "angle_deg");
    const double a = r.number(an, field + ".angle_deg");
    if (std::abs(a) > kMaxRampAngleDeg)
      r.fail(an, field + ".angle_deg", "must be within ±" + num(kMaxRampAngleDeg) + " degrees");
    m.angle = a * kDeg;
    if (const auto* n = r.optional(f, "yaw_deg")) m.yaw = r.number(*n, field + ".yaw_deg") * kDeg;
    m.thickness = r.extent(r.required(f, "thickness"), field + ".thickness");
    if (const auto* n = r.optional(f, "friction")) m.friction = r.positive(*n, field + ".friction");
    t.ramps_.push_back(m);
  }

  const auto hfields = r.items(r.optional(top, "heightfields"), "heightfields");
  for (size_t i = 0; i < hfields.size(); ++i) {
    const std::string field = "heightfields[" + std::to_string(i) + "]";
    const Fields f =
        r.fields(hfields[i], field,
                 {"name", "center", "size", "base_z", "rows", "cols", "heights", "thickness",
                  "friction"});
    HeightFieldElement h;
    h.name = read_name(f, field);
    const auto c = r.list(r.required(f, "center"), field + ".center", 2);
    h.center = {c[0], c[1]};
    const YAML::Node& sn = r.required(f, "size");
    const auto s = r.numbers(sn, field + ".size", 2);
    for (int k = 0; k < 2; ++k) {
      if (!(s[k] > 0.0))
        r.fail(sn, field + ".size", "every extent must be positive, got " + num(s[k]));
      r.check_extent(sn, field + ".size", s[k]);
    }
    h.size = {s[0], s[1]};
    h.base_z = r.coordinate(r.required(f, "base_z"), field + ".base_z");
    h.rows = r.count(r.required(f, "rows"), field + ".rows", 2);
    h.cols = r.count(r.required(f, "cols"), field + ".cols", 2);
    if (static_cast<long>(h.rows) * h.cols > input_limits().heightfield_samples)
      r.fail(r.required(f, "rows"), field + ".rows",
             "rows * cols must be at most " + std::to_string(input_limits().heightfield_samples) +
                 " (run.limits.heightfield_samples)");
    const YAML::Node& hn = r.required(f, "heights");
    const size_t expected = static_cast<size_t>(h.rows) * h.cols;
    if (!hn.IsSequence() || hn.size() != expected)
      r.fail(hn, field + ".heights",
             "must be a list of rows * cols = " + std::to_string(expected) + " numbers" +
                 (hn.IsSequence() ? ", got " + std::to_string(hn.size()) : ""));
    h.heights = r.list(hn, field + ".heights", expected);
    if (const auto* n = r.optional(f, "thickness"))
      h.thickness = r.extent(*n, field + ".thickness");
    if (const auto* n = r.optional(f, "friction")) h.friction = r.positive(*n, field + ".friction");
    t.heightfields_.push_back(h);
  }

  if (t.boxes_.empty() && t.ramps_.empty() && t.heightfields_.empty())
    r.fail(root, "boxes", "the terrain has no element (boxes, ramps or heightfields)");

  t.finalize();
  // The plan-view extent bounds the exact costmap (a 2 cm grid over it, build_cost_grid).
  {
    const Bounds& b = t.bounds_;
    const double area = (b.max_x - b.min_x) * (b.max_y - b.min_y);
    if (!(area <= input_limits().plan_area))
      r.fail(root, "boxes",
             "the terrain spans " + num(b.max_x - b.min_x) + " x " + num(b.max_y - b.min_y) +
                 " m in plan, more than " + num(input_limits().plan_area) +
                 " m² (run.limits.plan_area)");
  }

  // The robot must start standing: every default-stance foot on a surface (and an allowed one).
  static const char* const kFootNames[] = {"LF", "RF", "LH", "RH"};
  const auto feet = t.start_footprint();
  for (int k = 0; k < kNumLegs; ++k) {
    const double h = t.height(feet[k].x(), feet[k].y());
    const std::string where = std::string(kFootNames[k]) + " foot at (" + num(feet[k].x()) + ", " +
                              num(feet[k].y()) + ")";
    if (std::isnan(h))
      r.fail(start_node, "start", "start area not on ground: the " + where + " is off the terrain");
    if (t.min_allowed_height_ && h < *t.min_allowed_height_)
      r.fail(start_node, "start",
             "start area not on ground: the " + where + " is at z = " + num(h) +
                 ", below min_allowed_height " + num(*t.min_allowed_height_));
  }
  if (!t.known(t.goal_.x(), t.goal_.y()))
    r.fail(goal_node, "goal",
           "the goal (" + num(t.goal_.x()) + ", " + num(t.goal_.y()) + ") is off the terrain");

  t.build_cost_grid();
  return t;
}

// ---------------------------------------------------------------------------------------------
// Derived data

void TerrainSpec::finalize() {
  bounds_ = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  // The bounds are the exact union; the caches carry the edge tolerance.
  auto grow = [this](const Cache& c) {
    bounds_.min_x = std::min(bounds_.min_x, c.min_x + kEdgeEps);
    bounds_.max_x = std::max(bounds_.max_x, c.max_x - kEdgeEps);
    bounds_.min_y = std::min(bounds_.min_y, c.min_y + kEdgeEps);
    bounds_.max_y = std::max(bounds_.max_y, c.max_y - kEdgeEps);
  };
  // Plan-view AABB of a rectangle given by its corners in world xy.
  auto aabb = [](std::initializer_list<Vec2> corners, double c, double s) {
    Cache k{std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity(),
            c,
            s};
    for (const Vec2& p : corners) {
      k.min_x = std::min(k.min_x, p.x() - kEdgeEps);
      k.max_x = std::max(k.max_x, p.x() + kEdgeEps);
      k.min_y = std::min(k.min_y, p.y() - kEdgeEps);
      k.max_y = std::max(k.max_y, p.y() + kEdgeEps);
    }
    return k;
  };
  box_cache_.clear();
  for (const auto& b : boxes_) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const double hx = b.size.x() / 2, hy = b.size.y() / 2;
    const double ex = std::abs(c) * hx + std::abs(s) * hy, ey = std::abs(s) * hx + std::abs(c) * hy;
    box_cache_.push_back(aabb(
        {{b.center.x() - ex, b.center.y() - ey}, {b.center.x() + ex, b.center.y() + ey}}, c, s));
    grow(box_cache_.back());
  }
  ramp_cache_.clear();
  for (const auto& m : ramps_) {
    const double c = std::cos(m.yaw), s = std::sin(m.yaw);
    const Vec2 o = m.from.head<2>(), u(c, s), v(-s, c);
    // Plan extent: the top face plus the end face of the MJCF box at the high end.
    const double hw = m.width / 2, over = m.thickness * std::abs(std::sin(m.angle));
    const double u0 = m.angle < 0 ? -over : 0.0, u1 = m.angle > 0 ? m.length + over : m.length;
    ramp_cache_.push_back(
        aabb({o + u0 * u + hw * v, o + u0 * u - hw * v, o + u1 * u + hw * v, o + u1 * u - hw * v},
             c, s));
    grow(ramp_cache_.back());
  }
  hfield_cache_.clear();
  for (const auto& h : heightfields_) {
    hfield_cache_.push_back(aabb({h.center - h.size / 2, h.center + h.size / 2}, 1.0, 0.0));
    grow(hfield_cache_.back());
  }
  build_index();
}

void TerrainSpec::build_index() {
  // The grid covers the union of the caches' boxes (which include the edge tolerance); cells of
  // 2.5 cm, coarser for a very large terrain (at most ~4·10⁵ cells). Ours: the feet walk 2 cm
  // inside gap25's side edges, and a 10 cm cell straddling an edge sends every shin sample there
  // through the general path (plan-only gap25: 40 % fewer instructions in top_at than with 10 cm;
  // 1 cm gains nothing more).
  index_nx_ = index_ny_ = 0;
  index_start_.clear();
  index_items_.clear();
  index_uniform_.clear();
  index_top_.clear();
  block_max_.clear();
  max_nx_ = max_ny_ = 0;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto extend = [&](const std::vector<Cache>& cs) {
    for (const Cache& k : cs) {
      x0 = std::min(x0, k.min_x);
      x1 = std::max(x1, k.max_x);
      y0 = std::min(y0, k.min_y);
      y1 = std::max(y1, k.max_y);
    }
  };
  extend(box_cache_);
  extend(ramp_cache_);
  extend(hfield_cache_);
  if (!(x1 > x0 && y1 > y0)) return;
  constexpr double kCell = 0.025, kMaxCells = 4e5;
  index_cell_ = std::max(kCell, std::sqrt((x1 - x0) * (y1 - y0) / kMaxCells));
  index_inv_cell_ = 1.0 / index_cell_;
  index_origin_ = Vec2(x0, y0);
  index_nx_ = static_cast<int>(std::ceil((x1 - x0) / index_cell_)) + 1;
  index_ny_ = static_cast<int>(std::ceil((y1 - y0) / index_cell_)) + 1;
  const size_t n = static_cast<size_t>(index_nx_) * index_ny_;
  std::vector<std::vector<IndexItem>> cells(n);
  auto add = [&](const std::vector<Cache>& cs, int kind) {
    for (size_t i = 0; i < cs.size(); ++i) {
      const Cache& k = cs[i];
      const int ax = static_cast<int>(std::floor((k.min_x - x0) / index_cell_));
      const int bx = static_cast<int>(std::floor((k.max_x - x0) / index_cell_));
      const int ay = static_cast<int>(std::floor((k.min_y - y0) / index_cell_));
      const int by = static_cast<int>(std::floor((k.max_y - y0) / index_cell_));
      for (int iy = std::max(ay, 0); iy <= std::min(by, index_ny_ - 1); ++iy)
        for (int ix = std::max(ax, 0); ix <= std::min(bx, index_nx_ - 1); ++ix)
          cells[static_cast<size_t>(iy) * index_nx_ + ix].push_back({kind, static_cast<int>(i)});
    }
  };
  add(box_cache_, 0);
  add(ramp_cache_, 1);
  add(hfield_cache_, 2);
  index_start_.reserve(n + 1);
  index_start_.push_back(0);
  for (const auto& c : cells) {
    index_items_.insert(index_items_.end(), c.begin(), c.end());
    index_start_.push_back(static_cast<int>(index_items_.size()));
  }
  // Uniform cells: a box covers the cell (its four corners inside the top face, which is convex)
  // and its top is higher than every other element's highest point in the cell (boxes: their
  // top; ramps and height fields are never outranked this way, so their cells stay general).
  index_uniform_.assign(n, -1);
  index_top_.assign(n, kNaN);
  // Per block of kMaxBlock × kMaxBlock cells, the highest point of every element listed in its
  // cells, by the same expressions as top_of_* (so no query there returns more): a box's top; a
  // ramp's plane at its high end (the end face lies below it); a height field's highest sample
  // (plus a nanometre for the rounding of the bilinear weights). max_height's bound.
  max_nx_ = (index_nx_ + kMaxBlock - 1) / kMaxBlock;
  max_ny_ = (index_ny_ + kMaxBlock - 1) / kMaxBlock;
  block_max_.assign(static_cast<size_t>(max_nx_) * max_ny_,
                    -std::numeric_limits<double>::infinity());
  for (int iy = 0; iy < index_ny_; ++iy)
    for (int ix = 0; ix < index_nx_; ++ix) {
      double& block = block_max_[static_cast<size_t>(iy / kMaxBlock) * max_nx_ + ix / kMaxBlock];
      for (const IndexItem& it : cells[static_cast<size_t>(iy) * index_nx_ + ix]) {
        double top;
        if (it.kind == 0) {
          const BoxElement& b = boxes_[it.index];
          top = b.center.z() + b.size.z() / 2;
        } else if (it.kind == 1) {
          const RampElement& m = ramps_[it.index];
          top = std::max(m.from.z() + 0.0 * std::tan(m.angle),
                         m.from.z() + m.length * std::tan(m.angle));
        } else {
          const HeightFieldElement& h = heightfields_[it.index];
          top = h.base_z + *std::max_element(h.heights.begin(), h.heights.end()) + 1e-9;
        }
        block = std::max(block, top);
      }
    }
  for (int iy = 0; iy < index_ny_; ++iy)
    for (int ix = 0; ix < index_nx_; ++ix) {
      const size_t cell = static_cast<size_t>(iy) * index_nx_ + ix;
      const std::vector<IndexItem>& items = cells[cell];
      const double cx0 = x0 + ix * index_cell_, cy0 = y0 + iy * index_cell_;
      for (const IndexItem& it : items) {
        if (it.kind != 0) continue;
        const BoxElement& b = boxes_[it.index];
        const Cache& k = box_cache_[it.index];
        bool covers = true;
        for (const Vec2& corner :
             {Vec2(cx0, cy0), Vec2(cx0 + index_cell_, cy0), Vec2(cx0, cy0 + index_cell_),
              Vec2(cx0 + index_cell_, cy0 + index_cell_)}) {
          const Vec2 l = k.local(corner.x() - b.center.x(), corner.y() - b.center.y());
          covers = covers && std::abs(l.x()) <= b.size.x() / 2 && std::abs(l.y()) <= b.size.y() / 2;
        }
        if (!covers) continue;
        const double z = b.center.z() + b.size.z() / 2;
        bool highest = true;
        for (const IndexItem& other : items) {
          if (other.kind == 0 && other.index == it.index) continue;
          highest = highest && other.kind == 0 &&
                    boxes_[other.index].center.z() + boxes_[other.index].size.z() / 2 < z;
        }
        if (highest) {
          index_uniform_[cell] = it.index;
          index_top_[cell] = z;
        }
      }
    }
}

FootArray<Vec2> TerrainSpec::start_footprint() const {
  const double c = std::cos(start_.yaw), s = std::sin(start_.yaw);
  FootArray<Vec2> feet;
  for (const Foot f : kFeet) {
    const double bx = is_front(f) ? kStanceHalfLength : -kStanceHalfLength;
    const double by = is_left(f) ? kStanceHalfWidth : -kStanceHalfWidth;
    feet[idx(f)] = {start_.x + c * bx - s * by, start_.y + s * bx + c * by};
  }
  return feet;
}

void TerrainSpec::set_cost_params(const HeightDeviationParams& p) {
  cost_params_ = p;
  build_cost_grid();
}

bool TerrainSpec::has_friction_below(double mu) const {
  if (friction_ < mu) return true;
  for (const auto& b : boxes_)
    if (b.friction < mu) return true;  // NaN (the terrain's) compares false
  for (const auto& m : ramps_)
    if (m.friction < mu) return true;
  for (const auto& h : heightfields_)
    if (h.friction < mu) return true;
  return false;
}

void TerrainSpec::set_min_friction(double mu) {
  if (mu == min_friction_) return;
  // The costmap changes only if a surface lies below the old or the new threshold (the built-in
  // terrains are all 0.7: no second build after load).
  const bool changes = has_friction_below(std::max(mu, min_friction_));
  min_friction_ = mu;
  if (changes) build_cost_grid();
}

void TerrainSpec::build_cost_grid() {
  // The exact costmap (Sec. III-A 1): exact heights sampled on a 2 cm grid aligned with the
  // world origin, then the height-deviation feature of every cell and the drop rule (the same
  // two rules as the sensed map's, mapping::TerrainMap). One cell of margin around
  // the terrain so the edge cells see the unknown outside.
  if (min_allowed_height_) cost_params_.min_allowed_height = *min_allowed_height_;
  const double res = kCostCellSize;
  const long ix0 = static_cast<long>(std::floor(bounds_.min_x / res)) - 1;
  const long iy0 = static_cast<long>(std::floor(bounds_.min_y / res)) - 1;
  const long ix1 = static_cast<long>(std::ceil(bounds_.max_x / res)) + 1;
  const long iy1 = static_cast<long>(std::ceil(bounds_.max_y / res)) + 1;
  grid_nx_ = static_cast<int>(ix1 - ix0 + 1);
  grid_ny_ = static_cast<int>(iy1 - iy0 + 1);
  grid_origin_ = {ix0 * res, iy0 * res};
  std::vector<float> heights(static_cast<size_t>(grid_nx_) * grid_ny_);
  for (int iy = 0; iy < grid_ny_; ++iy)
    for (int ix = 0; ix < grid_nx_; ++ix)
      heights[static_cast<size_t>(iy) * grid_nx_ + ix] =
          static_cast<float>(height((ix0 + ix) * res, (iy0 + iy) * res));
  cost_grid_.assign(heights.size(), 1.0f);
  height_deviation_cost_layer(heights, grid_nx_, grid_ny_, res, cost_params_, cost_grid_);
  drop_cost_layer(heights, grid_nx_, grid_ny_, res, DropParams{}, cost_grid_);
  // Too slippery for a foothold: the friction rule (set_min_friction).
  if (min_friction_ > 0.0 && has_friction_below(min_friction_))
    for (int iy = 0; iy < grid_ny_; ++iy)
      for (int ix = 0; ix < grid_nx_; ++ix)
        if (friction((ix0 + ix) * res, (iy0 + iy) * res) < min_friction_)
          cost_grid_[static_cast<size_t>(iy) * grid_nx_ + ix] = 1.0f;
  cheap_ = std::make_shared<CheapCells>();  // a new costmap: distance_to_cheap's bound anew
}

// ---------------------------------------------------------------------------------------------
// Exact queries

// Boxes: the top face, in the box frame rotated by yaw.
inline void TerrainSpec::top_of_box(int i, double x, double y, Hit& best) const {
  const Cache& k = box_cache_[i];
  if (k.outside(x, y)) return;
  const BoxElement& b = boxes_[i];
  const Vec2 l = k.local(x - b.center.x(), y - b.center.y());
  if (std::abs(l.x()) > b.size.x() / 2 + kEdgeEps || std::abs(l.y()) > b.size.y() / 2 + kEdgeEps)
    return;
  const double z = b.center.z() + b.size.z() / 2;
  if (z > best.z) best = {0, static_cast<int>(i), z};
}

// Ramps: the plane z = from.z + u tan(angle) over 0 <= u <= length, |v| <= width / 2. The MJCF
// box's end faces are perpendicular to the slope, so at the high end the solid reaches
// thickness * |sin(angle)| further in plan view below the top edge: that sliver is part of
// the ground truth too (kind 3), so height() matches what the simulator's rays hit.
inline void TerrainSpec::top_of_ramp(int i, double x, double y, Hit& best) const {
  const Cache& k = ramp_cache_[i];
  if (k.outside(x, y)) return;
  const RampElement& m = ramps_[i];
  const Vec2 l = k.local(x - m.from.x(), y - m.from.y());
  const double u = l.x(), v = l.y();
  if (std::abs(v) > m.width / 2 + kEdgeEps) return;
  if (u >= -kEdgeEps && u <= m.length + kEdgeEps) {
    const double z = m.from.z() + std::clamp(u, 0.0, m.length) * std::tan(m.angle);
    if (z > best.z) best = {1, static_cast<int>(i), z};
    return;
  }
  // Beyond the high edge: the end face falls at cot(|angle|) per metre.
  const double du = m.angle > 0 ? u - m.length : -u;
  const double sa = std::abs(std::sin(m.angle));
  if (sa == 0.0 || du < 0.0 || du > m.thickness * sa) return;
  const double z_edge = m.from.z() + (m.angle > 0 ? m.length * std::tan(m.angle) : 0.0);
  const double z = z_edge - du * std::cos(m.angle) / sa;
  if (z > best.z) best = {3, static_cast<int>(i), z};
}

// Height fields: bilinear between samples.
inline void TerrainSpec::top_of_hfield(int i, double x, double y, Hit& best) const {
  if (hfield_cache_[i].outside(x, y)) return;
  const HeightFieldElement& h = heightfields_[i];
  const double fc =
      std::clamp((x - (h.center.x() - h.size.x() / 2)) / h.size.x(), 0.0, 1.0) * (h.cols - 1);
  const double fr =
      std::clamp((y - (h.center.y() - h.size.y() / 2)) / h.size.y(), 0.0, 1.0) * (h.rows - 1);
  const int c0 = std::min(static_cast<int>(fc), h.cols - 2);
  const int r0 = std::min(static_cast<int>(fr), h.rows - 2);
  const double tc = fc - c0, tr = fr - r0;
  const double* row0 = &h.heights[static_cast<size_t>(r0) * h.cols];
  const double* row1 = row0 + h.cols;
  const double z = h.base_z + (1 - tr) * ((1 - tc) * row0[c0] + tc * row0[c0 + 1]) +
                   tr * ((1 - tc) * row1[c0] + tc * row1[c0 + 1]);
  if (z > best.z) best = {2, static_cast<int>(i), z};
}

TerrainSpec::Hit TerrainSpec::top_at(double x, double y) const {
  constexpr Hit kNone{-1, -1, -std::numeric_limits<double>::infinity()};
  if (index_nx_ == 0) return kNone;
  const double fx = (x - index_origin_.x()) * index_inv_cell_;
  const double fy = (y - index_origin_.y()) * index_inv_cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < index_nx_ && fy < index_ny_)) return kNone;
  const size_t cell = static_cast<size_t>(static_cast<int>(fy)) * index_nx_ + static_cast<int>(fx);
  if (const int u = index_uniform_[cell]; u >= 0)
    return {0, u, boxes_[u].center.z() + boxes_[u].size.z() / 2};
  return top_at_cell(cell, x, y);
}

[[gnu::noinline]] TerrainSpec::Hit TerrainSpec::top_at_cell(size_t cell, double x,
                                                            double y) const {
  Hit best;
  best.z = -std::numeric_limits<double>::infinity();
  for (int k = index_start_[cell]; k < index_start_[cell + 1]; ++k) {
    const IndexItem& it = index_items_[k];
    switch (it.kind) {
      case 0:
        top_of_box(it.index, x, y, best);
        break;
      case 1:
        top_of_ramp(it.index, x, y, best);
        break;
      default:
        top_of_hfield(it.index, x, y, best);
    }
  }
  return best;
}

double TerrainSpec::height(double x, double y) const {
  // top_at's z, with a uniform cell's top read at once (no dependent load of its box).
  if (index_nx_ == 0) return kNaN;
  const double fx = (x - index_origin_.x()) * index_inv_cell_;
  const double fy = (y - index_origin_.y()) * index_inv_cell_;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < index_nx_ && fy < index_ny_)) return kNaN;
  const size_t cell = static_cast<size_t>(static_cast<int>(fy)) * index_nx_ + static_cast<int>(fx);
  if (const double z = index_top_[cell]; !std::isnan(z)) return z;
  const Hit hit = top_at_cell(cell, x, y);
  return hit.kind < 0 ? kNaN : hit.z;
}

double TerrainSpec::friction(double x, double y) const {
  const Hit hit = top_at(x, y);
  double mu = std::numeric_limits<double>::quiet_NaN();
  if (hit.kind == 0) mu = boxes_[hit.index].friction;
  if (hit.kind == 1) mu = ramps_[hit.index].friction;
  if (hit.kind == 2) mu = heightfields_[hit.index].friction;
  return std::isnan(mu) ? friction_ : mu;
}

Vec3 TerrainSpec::normal(double x, double y) const {
  const Hit hit = top_at(x, y);
  switch (hit.kind) {
    case 1: {
      // Ramp: the plane normal (-sin a, 0, cos a) in the ramp frame, turned by the yaw.
      const RampElement& m = ramps_[hit.index];
      const Cache& k = ramp_cache_[hit.index];
      const double sa = std::sin(m.angle), ca = std::cos(m.angle);
      return {-sa * k.c, -sa * k.s, ca};
    }
    case 2: {
      // Height field: the gradient of the bilinear patch under (x, y).
      const HeightFieldElement& h = heightfields_[hit.index];
      const double sx = h.size.x() / (h.cols - 1), sy = h.size.y() / (h.rows - 1);
      const double fc = std::clamp((x - (h.center.x() - h.size.x() / 2)) / sx, 0.0,
                                   static_cast<double>(h.cols - 1));
      const double fr = std::clamp((y - (h.center.y() - h.size.y() / 2)) / sy, 0.0,
                                   static_cast<double>(h.rows - 1));
      const int c0 = std::min(static_cast<int>(fc), h.cols - 2);
      const int r0 = std::min(static_cast<int>(fr), h.rows - 2);
      const double tc = fc - c0, tr = fr - r0;
      const double* row0 = &h.heights[static_cast<size_t>(r0) * h.cols];
      const double* row1 = row0 + h.cols;
      const double dzdx =
          ((1 - tr) * (row0[c0 + 1] - row0[c0]) + tr * (row1[c0 + 1] - row1[c0])) / sx;
      const double dzdy =
          ((1 - tc) * (row1[c0] - row0[c0]) + tc * (row1[c0 + 1] - row0[c0 + 1])) / sy;
      return Vec3(-dzdx, -dzdy, 1.0).normalized();
    }
    case 3: {
      // The ramp box's end face at the high end: its normal is the slope direction.
      const RampElement& m = ramps_[hit.index];
      const Cache& k = ramp_cache_[hit.index];
      const double sa = std::abs(std::sin(m.angle));
      const double cu = m.angle > 0 ? std::cos(m.angle) : -std::cos(m.angle);
      return {cu * k.c, cu * k.s, sa};
    }
    default:
      return Vec3::UnitZ();  // box tops, and no surface at all
  }
}

double TerrainSpec::cost(double x, double y) const {
  // Bilinear lookup in the precomputed grid; cells outside it are unknown (cost 1).
  const double fx = (x - grid_origin_.x()) / kCostCellSize;
  const double fy = (y - grid_origin_.y()) / kCostCellSize;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= grid_nx_ - 1 && fy <= grid_ny_ - 1)) return 1.0;
  const int ix = std::min(static_cast<int>(fx), grid_nx_ - 2);
  const int iy = std::min(static_cast<int>(fy), grid_ny_ - 2);
  const double tx = fx - ix, ty = fy - iy;
  const float* c0 = &cost_grid_[static_cast<size_t>(iy) * grid_nx_ + ix];
  const float* c1 = c0 + grid_nx_;
  return (1 - ty) * ((1 - tx) * c0[0] + tx * c0[1]) + ty * ((1 - tx) * c1[0] + tx * c1[1]);
}

// Two-pass chamfer transform with unit steps to all 8 neighbours (exact for the Chebyshev
// distance): each cell's distance in cells to the nearest cell with a corner at most `limit`.
void TerrainSpec::build_cheap_cells(CheapCells& c, double limit) const {
  c.limit = limit;
  const int nx = grid_nx_ - 1, ny = grid_ny_ - 1;
  if (nx < 1 || ny < 1) return;
  // A corner "at most limit" with a margin for the rounding of the bilinear weights.
  const double corner_limit = limit + 1e-9;
  constexpr std::uint16_t kFar = 60000;
  c.cells.assign(static_cast<size_t>(nx) * ny, kFar);
  auto at = [&](int ix, int iy) -> std::uint16_t& { return c.cells[static_cast<size_t>(iy) * nx + ix]; };
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const float* c0 = &cost_grid_[static_cast<size_t>(iy) * grid_nx_ + ix];
      const float* c1 = c0 + grid_nx_;
      if (std::min({c0[0], c0[1], c1[0], c1[1]}) <= corner_limit) at(ix, iy) = 0;
    }
  auto relax = [&](int ix, int iy, int jx, int jy) {
    if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) return;
    at(ix, iy) = std::min<std::uint16_t>(at(ix, iy), at(jx, jy) + 1);
  };
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      relax(ix, iy, ix - 1, iy);
      relax(ix, iy, ix - 1, iy - 1);
      relax(ix, iy, ix, iy - 1);
      relax(ix, iy, ix + 1, iy - 1);
    }
  for (int iy = ny - 1; iy >= 0; --iy)
    for (int ix = nx - 1; ix >= 0; --ix) {
      relax(ix, iy, ix + 1, iy);
      relax(ix, iy, ix + 1, iy + 1);
      relax(ix, iy, ix, iy + 1);
      relax(ix, iy, ix - 1, iy + 1);
    }
}

// A lower bound (m) of the distance from (x, y) to every point whose cost() is at most `limit`:
// 0 off the grid, or for a limit other than the one the cells were built for.
double TerrainSpec::cheap_distance_bound(double x, double y, double limit) const {
  CheapCells& c = *cheap_;
  std::call_once(c.built, [&] { build_cheap_cells(c, limit); });
  if (limit != c.limit || limit >= 1.0 || c.cells.empty()) return 0.0;  // off the grid costs 1
  // The cell cost() interpolates in at (x, y).
  const double fx = (x - grid_origin_.x()) / kCostCellSize;
  const double fy = (y - grid_origin_.y()) / kCostCellSize;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= grid_nx_ - 1 && fy <= grid_ny_ - 1)) return 0.0;
  const int ix = std::min(static_cast<int>(fx), grid_nx_ - 2);
  const int iy = std::min(static_cast<int>(fy), grid_ny_ - 2);
  const int d = c.cells[static_cast<size_t>(iy) * (grid_nx_ - 1) + ix];
  // Cells d apart leave d − 1 whole cells between them; less a nanometre for the rounding of the
  // points' cells.
  return d >= 2 ? (d - 1) * kCostCellSize - 1e-9 : 0.0;
}

double TerrainSpec::max_height(double x0, double y0, double x1, double y1) const {
  // The blocks of the cells top_at maps the box's corners to (its mapping is monotone in x and
  // y; a block index is the cell index over kMaxBlock, here from the scaled coordinate, which is
  // exact: kMaxBlock is a power of two), clipped to the index: outside it there is no surface.
  // Blocks, not cells: a looser bound for a quarter of the lookups or fewer (measured on the
  // stones and the stairs, 10 cm blocks skip 87 % and 85 % of the shins' sample runs, the cells
  // 88 % and 87 %, and the cost's rest was faster with the blocks).
  static_assert((kMaxBlock & (kMaxBlock - 1)) == 0);
  const double ninf = -std::numeric_limits<double>::infinity();
  const double inv = index_inv_cell_ * (1.0 / kMaxBlock);
  const double bx0 = (x0 - index_origin_.x()) * inv, by0 = (y0 - index_origin_.y()) * inv;
  const double bx1 = (x1 - index_origin_.x()) * inv, by1 = (y1 - index_origin_.y()) * inv;
  if (!(bx1 >= 0.0 && by1 >= 0.0 && bx0 < max_nx_ && by0 < max_ny_)) return ninf;
  const int ix0 = bx0 > 0.0 ? static_cast<int>(bx0) : 0, iy0 = by0 > 0.0 ? static_cast<int>(by0) : 0;
  const int ix1 = std::min(static_cast<int>(bx1), max_nx_ - 1);
  const int iy1 = std::min(static_cast<int>(by1), max_ny_ - 1);
  double m = ninf;
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double* row = &block_max_[static_cast<size_t>(iy) * max_nx_];
    for (int ix = ix0; ix <= ix1; ++ix) m = std::max(m, row[ix]);
  }
  return m;
}

double TerrainSpec::distance_to_cheap(double x, double y, double limit, double step,
                                      double range) const {
  return ring_search(x, y, limit, step, range, cheap_distance_bound(x, y, limit),
                     [this](double px, double py) { return TerrainSpec::cost(px, py); });
}

// ---------------------------------------------------------------------------------------------
// MJCF

namespace {

// Neutral colours per element kind (boxes grey, ramps blue-grey, height fields green-grey).
constexpr const char* kMatBox = "terrain_mat_box";
constexpr const char* kMatRamp = "terrain_mat_ramp";
constexpr const char* kMatHfield = "terrain_mat_hfield";

std::string quat_attr(const Quat& q) {
  return fmt(q.w()) + " " + fmt(q.x()) + " " + fmt(q.y()) + " " + fmt(q.z());
}

// Elevation range of a height field: MuJoCo scales [0, 1] data by size[2] above the geom origin.
std::pair<double, double> hfield_range(const HeightFieldElement& h) {
  const auto [lo, hi] = std::minmax_element(h.heights.begin(), h.heights.end());
  return {*lo, *hi};
}
double hfield_elevation(const HeightFieldElement& h) {
  const auto [lo, hi] = hfield_range(h);
  return hi - lo > 1e-9 ? hi - lo : 1.0;  // a flat field: any positive scale, data all 0
}

}  // namespace

std::string TerrainSpec::mjcf_assets() const {
  std::string s;
  s += "<material name=\"" + std::string(kMatBox) + "\" rgba=\"0.62 0.62 0.6 1\"/>\n";
  s += "<material name=\"" + std::string(kMatRamp) + "\" rgba=\"0.56 0.6 0.66 1\"/>\n";
  s += "<material name=\"" + std::string(kMatHfield) + "\" rgba=\"0.56 0.62 0.54 1\"/>\n";
  for (const auto& h : heightfields_) {
    // No `elevation` attribute in MuJoCo 2.2.2: the data comes from mjcf_hfield_data().
    s += "<hfield name=\"" + std::string(kMjcfPrefix) + h.name + "\" nrow=\"" +
         std::to_string(h.rows) + "\" ncol=\"" + std::to_string(h.cols) + "\" size=\"" +
         fmt(h.size.x() / 2) + " " + fmt(h.size.y() / 2) + " " + fmt(hfield_elevation(h)) + " " +
         fmt(h.thickness) + "\"/>\n";
  }
  return s;
}

std::string TerrainSpec::mjcf_worldbody() const {
  // Each element's own friction (else the terrain's): the feet's is below any (models/hyq), so
  // the contact takes this one.
  const auto common = [this](double mu) {
    return " friction=\"" + fmt(std::isnan(mu) ? friction_ : mu) +
           " 0.005 0.0001\" group=\"0\" contype=\"1\" conaffinity=\"1\"/>\n";
  };
  std::string s;
  for (const auto& b : boxes_) {
    const Quat q(Eigen::AngleAxisd(b.yaw, Vec3::UnitZ()));
    s += "<geom name=\"" + std::string(kMjcfPrefix) + b.name + "\" type=\"box\" pos=\"" +
         fmt3(b.center.x(), b.center.y(), b.center.z()) + "\" size=\"" +
         fmt3(b.size.x() / 2, b.size.y() / 2, b.size.z() / 2) + "\" quat=\"" + quat_attr(q) +
         "\" material=\"" + kMatBox + "\"" + common(b.friction);
  }
  for (const auto& m : ramps_) {
    // A box tilted by -angle about its y axis, whose top face is the ramp plane: the top face
    // centre lies at half the length up the slope, the box centre half a thickness below it.
    const Quat q(Eigen::AngleAxisd(m.yaw, Vec3::UnitZ()) *
                 Eigen::AngleAxisd(-m.angle, Vec3::UnitY()));
    const Vec3 top = m.from + q * Vec3(m.length / 2 / std::cos(m.angle), 0.0, 0.0);
    const Vec3 centre = top - q * Vec3(0.0, 0.0, m.thickness / 2);
    s += "<geom name=\"" + std::string(kMjcfPrefix) + m.name + "\" type=\"box\" pos=\"" +
         fmt3(centre.x(), centre.y(), centre.z()) + "\" size=\"" +
         fmt3(m.length / 2 / std::cos(m.angle), m.width / 2, m.thickness / 2) + "\" quat=\"" +
         quat_attr(q) + "\" material=\"" + kMatRamp + "\"" + common(m.friction);
  }
  for (const auto& h : heightfields_) {
    // The geom origin is at the lowest sample; MuJoCo puts the base below it.
    const double z0 = h.base_z + hfield_range(h).first;
    s += "<geom name=\"" + std::string(kMjcfPrefix) + h.name + "\" type=\"hfield\" hfield=\"" +
         kMjcfPrefix + h.name + "\" pos=\"" + fmt3(h.center.x(), h.center.y(), z0) +
         "\" material=\"" + kMatHfield + "\"" + common(h.friction);
  }
  return s;
}

std::string TerrainSpec::mjcf_standalone() const {
  return "<mujoco model=\"terrain_" + name_ + "\">\n<asset>\n" + mjcf_assets() +
         "</asset>\n<worldbody>\n<light pos=\"0 0 5\" dir=\"0 0 -1\" directional=\"true\"/>\n" +
         mjcf_worldbody() + "</worldbody>\n</mujoco>\n";
}

std::vector<MjcfHfieldData> TerrainSpec::mjcf_hfield_data() const {
  std::vector<MjcfHfieldData> out;
  for (const auto& h : heightfields_) {
    const double lo = hfield_range(h).first, scale = hfield_elevation(h);
    MjcfHfieldData d{kMjcfPrefix + h.name, h.rows, h.cols, {}};
    d.data.reserve(h.heights.size());
    for (const double v : h.heights) d.data.push_back(static_cast<float>((v - lo) / scale));
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace quadstep::terrain
