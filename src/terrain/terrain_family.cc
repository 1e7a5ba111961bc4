#include "quadstep/terrain/terrain_family.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "quadstep/core/error.h"
#include "quadstep/core/input_limits.h"
#include "quadstep/core/paths.h"

namespace quadstep::terrain {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Below this absolute height a cell is a forbidden foothold in the gap, stone and combined
// families (the IJRR terrain_map.yaml min_allowed_height, reference/terrains.md §1).
constexpr double kMinAllowed = -0.10;

// A parameter a generator reads: its name, the values a family file may give it (what still
// builds a sensible terrain, not what the robot can cross: the family files choose that), unit.
struct ParamDef {
  const char* name;
  double lo, hi;
  bool integer;
  const char* unit;
};

const std::map<std::string, std::vector<ParamDef>>& generators() {
  static const std::map<std::string, std::vector<ParamDef>> g = {
      // A start platform to gap_start, a gap over a forbidden floor, a goal platform
      // height_change higher (IJRR gap25 layout, reference/terrains.md §3).
      {"gap",
       {{"gap_start", 0.45, 2.0, false, "m"},
        {"gap_width", 0.0, 1.0, false, "m"},
        {"height_change", -0.3, 0.3, false, "m"},
        {"goal_length", 0.6, 3.0, false, "m"},
        {"platform_width", 0.7, 3.0, false, "m"}}},
      // Rows of two stones (and an odd one between two rows) between two platforms over a
      // forbidden floor (stepping_stones, reference/terrains.md §7).
      {"stones",
       {{"stone_count", 2, 16, true, ""},
        {"stone_size", 0.12, 0.4, false, "m"},
        {"row_spacing", 0.15, 0.6, false, "m"},
        {"first_gap", 0.0, 0.4, false, "m"},
        {"last_gap", 0.0, 0.4, false, "m"},
        {"lateral_offset", 0.0, 0.5, false, "m"},
        {"jitter", 0.0, 0.1, false, "m"},
        {"stone_top", -0.08, 0.2, false, "m"},
        {"height_spread", 0.0, 0.15, false, "m"},
        {"yaw_spread", 0.0, 90.0, false, "deg"}}},
      // steps_up risers to a top landing, and with descend = 1 as many down (long_stairs,
      // reference/terrains.md §4).
      {"stairs",
       {{"steps_up", 1, 6, true, ""},
        {"descend", 0, 1, true, ""},
        {"riser", 0.02, 0.25, false, "m"},
        {"tread", 0.15, 1.0, false, "m"},
        {"top_length", 0.4, 2.0, false, "m"},
        {"stair_width", 0.6, 3.0, false, "m"},
        {"first_riser", 0.45, 2.0, false, "m"}}},
      // One to three stacked pallets, each tier_inset shorter at both ends (pallet, step_pallets,
      // reference/terrains.md §5-6).
      {"pallet",
       {{"tiers", 1, 3, true, ""},
        {"tier_height", 0.02, 0.25, false, "m"},
        {"pallet_start", 0.45, 2.0, false, "m"},
        {"pallet_length", 0.5, 4.0, false, "m"},
        {"tier_inset", 0.2, 1.0, false, "m"},
        {"pallet_width", 0.6, 3.0, false, "m"}}},
      // A ramp up to a landing (terrains/ramp10.yaml).
      {"ramp",
       {{"ramp_angle", 1.0, 25.0, false, "deg"},
        {"ramp_length", 0.5, 4.0, false, "m"},
        {"ramp_width", 0.8, 3.0, false, "m"},
        {"ramp_start", 0.45, 2.0, false, "m"},
        {"landing_length", 1.0, 3.0, false, "m"}}},
      // A ramp, a landing, a gap, a platform, a step up or down to the goal platform (paper
      // Fig. 13/14: "a ramp of 10 degree, then a gap of 15 cm and finally a step with 15 cm").
      {"combined",
       {{"ramp_angle", 1.0, 25.0, false, "deg"},
        {"ramp_length", 0.5, 3.0, false, "m"},
        {"ramp_start", 0.45, 2.0, false, "m"},
        {"landing_length", 0.5, 2.0, false, "m"},
        {"gap_width", 0.0, 1.0, false, "m"},
        {"platform_length", 0.5, 2.0, false, "m"},
        {"step_height", -0.25, 0.25, false, "m"},
        {"goal_length", 0.6, 3.0, false, "m"},
        {"course_width", 0.7, 3.0, false, "m"}}},
  };
  return g;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v == 0.0 ? 0.0 : v);
  return buf;
}


// Uniform draws from the raw 64-bit stream (std::uniform_real_distribution's output is not the
// same across standard libraries).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double unit() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double real(double a, double b) { return a + (b - a) * unit(); }
  long integer(long a, long b) {
    return a + static_cast<long>(rng_() % static_cast<std::uint64_t>(b - a + 1));
  }

 private:
  std::mt19937_64 rng_;
};

// Rounded to 0.1 mm (0.01°) so that the instance's YAML and its reported values agree.
double round_to(double v, double step) { return std::round(v / step) * step + 0.0; }

// A YAML single-quoted scalar on one line.
std::string quoted(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// The terrains/*.yaml text of an instance.
class Emitter {
 public:
  void box(const std::string& name, double x0, double x1, double y_half, double z0, double z1,
           double yaw_deg = 0.0) {
    box_c(name, 0.5 * (x0 + x1), 0.0, x1 - x0, 2 * y_half, z0, z1, yaw_deg);
  }
  // A box by its centre and extents in its frame, solid from z0 up to z1.
  void box_c(const std::string& name, double cx, double cy, double lx, double ly, double z0,
             double z1, double yaw_deg = 0.0) {
    boxes_ += "  - {name: " + name + ", center: [" + num(cx) + ", " + num(cy) + ", " +
              num(0.5 * (z0 + z1)) + "], size: [" + num(lx) + ", " + num(ly) + ", " +
              num(z1 - z0) + "]" + (yaw_deg != 0.0 ? ", yaw_deg: " + num(yaw_deg) : "") + "}\n";
  }
  void ramp(const std::string& name, double x0, double z0, double length, double width,
            double angle_deg) {
    ramps_ += "  - {name: " + name + ", from: [" + num(x0) + ", 0.0, " + num(z0) +
              "], length: " + num(length) + ", width: " + num(width) +
              ", angle_deg: " + num(angle_deg) + ", yaw_deg: 0.0, thickness: 0.1}\n";
  }
  void append(const Emitter& o) {
    boxes_ += o.boxes_;
    ramps_ += o.ramps_;
  }
  std::string text(const std::string& header, const std::string& name, const std::string& desc,
                   const std::string& source, double friction, bool forbidden_floor,
                   double goal_x) const {
    std::string t = header;
    t += "name: " + name + "\n";
    t += "description: " + quoted(desc) + "\n";
    t += "source: " + quoted(source) + "\n";
    t += "friction: " + num(friction) + "\n";
    if (forbidden_floor) t += "min_allowed_height: " + num(kMinAllowed) + "\n";
    t += "start: {x: 0.0, y: 0.0, yaw_deg: 0.0}\n";
    t += "goal: {x: " + num(goal_x) + ", y: 0.0}\n";
    t += "boxes:\n" + boxes_;
    if (!ramps_.empty()) t += "ramps:\n" + ramps_;
    return t;
  }

 private:
  std::string boxes_, ramps_;
};

// What a generator returns besides the boxes: the goal, whether the floor is forbidden, a
// one-line summary of the drawn geometry.
struct Layout {
  double goal_x = 0.0;
  bool forbidden_floor = false;
  std::string summary;
};

using Params = std::map<std::string, double>;

Layout gen_gap(const Params& p, Draw&, Emitter& e) {
  const double x_gap = p.at("gap_start"), w = p.at("gap_width"), dh = p.at("height_change");
  const double len = p.at("goal_length"), half = 0.5 * p.at("platform_width");
  // The lower platform at the IJRR +0.02, the floor at -0.12 (below min_allowed_height).
  const double floor = -0.12, z_start = 0.02 + std::max(0.0, -dh), z_goal = 0.02 + std::max(0.0, dh);
  const double x_goal0 = x_gap + w, x_end = x_goal0 + len;
  e.box("floor", -0.975, x_end + 0.5, half + 0.5, floor - 0.1, floor);
  e.box("start_platform", -0.6, x_gap, half, floor, z_start);
  e.box("goal_platform", x_goal0, x_end, half, floor, z_goal);
  char s[160];
  std::snprintf(s, sizeof s, "a %.0f cm gap at x %.2f, the far platform %+.0f cm", 100 * w, x_gap,
                100 * dh);
  return {0.5 * (x_goal0 + x_end), true, s};
}

Layout gen_stones(const Params& p, Draw& d, Emitter& e) {
  const int count = static_cast<int>(p.at("stone_count"));
  const double size = p.at("stone_size"), pitch = p.at("row_spacing");
  const double lateral = p.at("lateral_offset"), jitter = p.at("jitter");
  const double top = p.at("stone_top"), spread = p.at("height_spread");
  const double yaw_spread = p.at("yaw_spread");
  // stepping_stones.launch: floor -0.24, start platform x -0.48..0.72 (y ±0.40), platforms top 0,
  // the goal platform 0.8 long and 1.2 wide.
  const double floor = -0.24, x_start_end = 0.72;
  Emitter stones;
  const int rows = count / 2;
  const double x_row0 = x_start_end + p.at("first_gap") + 0.5 * size;
  int k = 0;
  auto stone = [&](double cx, double cy) {
    const double x = round_to(cx + d.real(-jitter, jitter), 1e-4);
    const double y = round_to(cy + d.real(-jitter, jitter), 1e-4);
    const double z = round_to(top + d.real(0.0, spread), 1e-4);
    const double yaw = round_to(d.real(-yaw_spread, yaw_spread), 1e-2);
    stones.box_c("stone" + std::to_string(++k), x, y, size, size, floor, z, yaw);
  };
  for (int r = 0; r < rows; ++r) {
    const double x = x_row0 + r * pitch;
    stone(x, lateral);
    stone(x, -lateral);
    // The odd stone: between the middle rows (after the last row if there is one), on the line.
    if (count % 2 == 1 && r == (rows - 1) / 2) stone(x + 0.5 * pitch, 0.0);
  }
  const double x_last = x_row0 + (rows - 1) * pitch;
  const double x_goal0 = x_last + 0.5 * size + p.at("last_gap"), x_goal1 = x_goal0 + 0.8;
  e.box("floor", -0.73, x_goal1 + 0.6, 1.25, floor - 0.1, floor);
  e.box("start_platform", -0.48, x_start_end, 0.4, floor, 0.0);
  e.box("goal_platform", x_goal0, x_goal1, 0.6, floor, 0.0);
  e.append(stones);
  char s[200];
  std::snprintf(s, sizeof s,
                "%d stones of %.0f cm, rows %.0f cm apart, tops %+.0f to %+.0f cm, yaw within "
                "±%.0f deg",
                count, 100 * size, 100 * pitch, 100 * top, 100 * (top + spread), yaw_spread);
  return {0.5 * (x_goal0 + x_goal1), true, s};
}

Layout gen_stairs(const Params& p, Draw&, Emitter& e) {
  const int up = static_cast<int>(p.at("steps_up"));
  const bool down = p.at("descend") > 0.5;
  const double riser = p.at("riser"), tread = p.at("tread"), top_len = p.at("top_length");
  const double half = 0.5 * p.at("stair_width"), x0 = p.at("first_riser");
  // Up: steps 1..up-1 one tread long, then the top landing; down: the same treads back to 0.
  double x = x0;
  for (int k = 1; k < up; ++k, x += tread)
    e.box("up" + std::to_string(k), x, x + tread, half, 0.0, k * riser);
  const double x_top0 = x;
  e.box("top", x, x + top_len, half, 0.0, up * riser);
  x += top_len;
  if (down)
    for (int k = 1; k < up; ++k, x += tread)
      e.box("down" + std::to_string(k), x, x + tread, half, 0.0, (up - k) * riser);
  const double x_last = x;  // the last riser down (or the top landing's far edge)
  // The goal: past the last riser with all four feet (stairs.yaml: 0.62 past it), else the top's
  // middle (bench.yaml's stairs course).
  const double goal = down ? x_last + 0.62 : x_top0 + 0.5 * top_len;
  Emitter floor;
  floor.box("floor", -0.75, std::max(x_last, goal) + 1.0, half + 0.5, -0.1, 0.0);
  floor.append(e);
  e = floor;
  char s[160];
  std::snprintf(s, sizeof s, "%d risers of %.0f cm up%s, %.0f cm treads, %.2f m top", up,
                100 * riser, down ? " and down" : "", 100 * tread, top_len);
  return {goal, false, s};
}

Layout gen_pallet(const Params& p, Draw&, Emitter& e) {
  const int tiers = static_cast<int>(p.at("tiers"));
  const double h = p.at("tier_height"), x0 = p.at("pallet_start"), len = p.at("pallet_length");
  const double inset = p.at("tier_inset"), half = 0.5 * p.at("pallet_width");
  const double x_end = x0 + len;
  e.box("floor", -0.6, x_end + 1.5, std::max(1.5, half + 0.5), -0.1, 0.0);
  for (int k = 0; k < tiers; ++k)
    e.box("tier" + std::to_string(k + 1), x0 + k * inset, x_end - k * inset, half, 0.0,
          (k + 1) * h);
  char s[160];
  std::snprintf(s, sizeof s, "%d tier(s) of %.0f cm, %.2f m long, %.0f cm treads at the ends",
                tiers, 100 * h, len, 100 * inset);
  // Past the pallet with all four feet (pallet.yaml: 0.65 past its end).
  return {x_end + 0.65, false, s};
}

Layout gen_ramp(const Params& p, Draw&, Emitter& e) {
  const double a = p.at("ramp_angle"), len = p.at("ramp_length"), w = p.at("ramp_width");
  const double x0 = p.at("ramp_start"), land = p.at("landing_length");
  const double rise = len * std::tan(a * kDeg), x1 = x0 + len;
  e.box("floor", -1.5, x1 + land + 0.4, std::max(1.5, 0.5 * w + 0.5), -0.1, 0.0);
  e.box("landing", x1, x1 + land, 0.5 * w, 0.0, rise);
  e.ramp("ramp", x0, 0.0, len, w, a);
  char s[160];
  std::snprintf(s, sizeof s, "a %.1f deg ramp %.2f m long rising %.0f cm", a, len, 100 * rise);
  // On the landing with all four feet past the ramp's end (ramp10.yaml: 1.0 past it).
  return {x1 + std::min(1.0, land - 0.3), false, s};
}

Layout gen_combined(const Params& p, Draw&, Emitter& e) {
  const double a = p.at("ramp_angle"), len = p.at("ramp_length"), x0 = p.at("ramp_start");
  const double land = p.at("landing_length"), gap = p.at("gap_width");
  const double plat = p.at("platform_length"), step = p.at("step_height");
  const double goal_len = p.at("goal_length"), half = 0.5 * p.at("course_width");
  const double floor = -0.30;  // below min_allowed_height: the gap and the sides are forbidden
  const double rise = len * std::tan(a * kDeg), x1 = x0 + len;
  const double x_gap = x1 + land, x_plat = x_gap + gap, x_step = x_plat + plat;
  const double x_end = x_step + goal_len;
  e.box("floor", -1.0, x_end + 0.5, half + 0.5, floor - 0.1, floor);
  e.box("start_ground", -1.0, x0, half, floor, 0.0);
  e.ramp("ramp", x0, 0.0, len, 2 * half, a);
  e.box("landing", x1, x_gap, half, floor, rise);
  e.box("platform", x_plat, x_step, half, floor, rise);
  e.box("goal_platform", x_step, x_end, half, floor, rise + step);
  char s[200];
  std::snprintf(s, sizeof s, "a %.1f deg ramp (%.0f cm up), a %.0f cm gap, a %+.0f cm step", a,
                100 * rise, 100 * gap, 100 * step);
  return {0.5 * (x_step + x_end), true, s};
}

using Generator = Layout (*)(const Params&, Draw&, Emitter&);
Generator generator_of(const std::string& kind) {
  static const std::map<std::string, Generator> g = {
      {"gap", gen_gap},       {"stones", gen_stones}, {"stairs", gen_stairs},
      {"pallet", gen_pallet}, {"ramp", gen_ramp},     {"combined", gen_combined}};
  return g.at(kind);
}

// The fewest and most of a parameter over its range (for the checks that span parameters).
double lo(const std::vector<ParamRange>& r, const std::string& n) {
  for (const auto& p : r)
    if (p.name == n) return p.min;
  throw std::out_of_range(n);
}
double hi(const std::vector<ParamRange>& r, const std::string& n) {
  for (const auto& p : r)
    if (p.name == n) return p.max;
  throw std::out_of_range(n);
}

}  // namespace

double FamilyInstance::param(const std::string& n) const {
  for (const auto& [k, v] : params)
    if (k == n) return v;
  throw std::out_of_range("no parameter " + n);
}

const std::vector<std::string>& TerrainFamily::kinds() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> out;
    for (const auto& [name, defs] : generators()) out.push_back(name);
    return out;
  }();
  return k;
}

std::vector<std::string> TerrainFamily::builtin_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(data_path("terrains/families"), ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml")
      names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

TerrainFamily TerrainFamily::load(const std::string& name_or_path) {
  const std::filesystem::path p(name_or_path);
  const bool is_path = name_or_path.find('/') != std::string::npos || p.extension() == ".yaml" ||
                       p.extension() == ".yml";
  if (is_path) return parse(read_input_file(p), p.string());
  const auto file = data_path("terrains/families/" + name_or_path + ".yaml");
  if (!std::filesystem::is_regular_file(file)) {
    std::string list;
    for (const auto& n : builtin_names()) list += (list.empty() ? "" : ", ") + n;
    throw_input_error("--family", 0, name_or_path,
                      "unknown terrain family (built-in: " + list +
                          "; or give a path to a .yaml file)");
  }
  return parse(read_input_file(file), file.string());
}

TerrainFamily TerrainFamily::parse(const std::string& yaml_text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw_input_error(file, e.mark.line + 1, "", "malformed YAML: " + e.msg);
  }
  auto fail = [&](const YAML::Node& n, const std::string& field, const std::string& problem) {
    throw_input_error(file, n.IsDefined() ? n.Mark().line + 1 : 0, field, problem);
  };
  if (!root.IsMap()) fail(root, "", "the top level must be a mapping");
  static const std::set<std::string> kTop = {"name", "kind", "description", "source", "friction",
                                             "params"};
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (!kTop.count(key))
      fail(kv.first, key,
           "unknown field (allowed: name, kind, description, source, friction, params)");
  }
  auto text = [&](const std::string& key) {
    const YAML::Node n = root[key];
    if (!n) fail(root, key, "missing required field");
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, key, "must be a non-empty string");
    return n.Scalar();
  };
  TerrainFamily f;
  f.file_ = file;
  f.name_ = text("name");
  for (char c : f.name_)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
      fail(root["name"], "name", "must be letters, digits, '_' or '-'");
  f.kind_ = text("kind");
  f.description_ = text("description");
  if (f.description_.find('\n') != std::string::npos)
    fail(root["description"], "description", "must be one line");
  f.source_ = text("source");
  const auto gen = generators().find(f.kind_);
  if (gen == generators().end()) {
    std::string list;
    for (const auto& k : kinds()) list += (list.empty() ? "" : ", ") + k;
    fail(root["kind"], "kind", "unknown generator '" + f.kind_ + "' (known: " + list + ")");
  }
  if (const YAML::Node n = root["friction"]) {
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, "friction", "must be a number");
    }
    if (!(v > 0.0)) fail(n, "friction", "must be positive");
    f.friction_ = v;
  }
  const YAML::Node params = root["params"];
  if (!params) fail(root, "params", "missing required field");
  if (!params.IsMap()) fail(params, "params", "must be a mapping of parameter: [min, max]");
  std::string allowed;
  for (const ParamDef& d : gen->second) allowed += (allowed.empty() ? "" : ", ") + std::string(d.name);
  for (const auto& kv : params) {
    const std::string key = kv.first.Scalar();
    const bool known = std::any_of(gen->second.begin(), gen->second.end(),
                                   [&](const ParamDef& d) { return key == d.name; });
    if (!known)
      fail(kv.first, "params." + key,
           "unknown parameter of a " + f.kind_ + " family (allowed: " + allowed + ")");
  }
  for (const ParamDef& d : gen->second) {
    const std::string field = "params." + std::string(d.name);
    const YAML::Node n = params[d.name];
    if (!n) fail(params, field, "missing required parameter (a " + f.kind_ + " family needs " +
                                    allowed + ")");
    std::vector<double> v;
    auto number = [&](const YAML::Node& x) {
      double r = 0;
      if (!x.IsScalar()) fail(x, field, "must be a number or [min, max]");
      try {
        r = x.as<double>();
      } catch (const YAML::Exception&) {
        fail(x, field, "must be a number or [min, max], got '" + x.Scalar() + "'");
      }
      if (!std::isfinite(r)) fail(x, field, "must be finite");
      return r;
    };
    if (n.IsSequence()) {
      if (n.size() != 2) fail(n, field, "must be [min, max] (two numbers)");
      v = {number(n[0]), number(n[1])};
    } else {
      v = {number(n), number(n)};
    }
    if (v[0] > v[1]) fail(n, field, "min " + num(v[0]) + " is above max " + num(v[1]));
    if (v[0] < d.lo || v[1] > d.hi)
      fail(n, field,
           "[" + num(v[0]) + ", " + num(v[1]) + "] is outside [" + num(d.lo) + ", " + num(d.hi) +
               "]" + (*d.unit ? std::string(" ") + d.unit : std::string()));
    if (d.integer && (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1])))
      fail(n, field, "must be whole numbers");
    f.ranges_.push_back({d.name, v[0], v[1], d.integer, d.unit});
  }
  // Checks across parameters: every instance must be a terrain the generator can draw.
  const YAML::Node& pn = params;
  if (f.kind_ == "pallet" &&
      lo(f.ranges_, "pallet_length") - 2 * (hi(f.ranges_, "tiers") - 1) * hi(f.ranges_, "tier_inset") <
          0.3)
    fail(pn["tier_inset"], "params.tier_inset",
         "too wide for the shortest pallet_length: the top tier would be under 0.3 m");
  if (f.kind_ == "stones" && lo(f.ranges_, "stone_top") < kMinAllowed + 0.02)
    fail(pn["stone_top"], "params.stone_top", "a stone would be a forbidden foothold");
  if (f.kind_ == "stairs" && lo(f.ranges_, "top_length") < 0.8)
    fail(pn["top_length"], "params.top_length",
         "must be at least 0.8 m: the robot's stance (0.74 m) stands on the top of an up-only stair");
  if (f.kind_ == "ramp" && lo(f.ranges_, "landing_length") < 1.0)
    fail(pn["landing_length"], "params.landing_length", "must be at least 1.0 m");
  if (f.kind_ == "combined" &&
      lo(f.ranges_, "ramp_length") * std::tan(lo(f.ranges_, "ramp_angle") * kDeg) +
              lo(f.ranges_, "step_height") <
          kMinAllowed + 0.05)
    fail(pn["step_height"], "params.step_height",
         "a step down below the ramp's lowest rise would put the goal platform in the forbidden "
         "band (under " + num(kMinAllowed + 0.05) + " m)");
  return f;
}

const ParamRange& TerrainFamily::range(const std::string& n) const {
  for (const auto& r : ranges_)
    if (r.name == n) return r;
  throw std::out_of_range("no parameter " + n);
}

FamilyInstance TerrainFamily::instantiate(std::uint64_t seed) const {
  Draw d(seed);
  Params p;
  std::vector<std::pair<std::string, double>> drawn;
  // Family-level parameters first, in the family's order; the generator's per-element draws
  // (stones) follow from the same stream.
  for (const ParamRange& r : ranges_) {
    const double v = r.integer ? static_cast<double>(d.integer(static_cast<long>(r.min),
                                                               static_cast<long>(r.max)))
                               : round_to(d.real(r.min, r.max), r.unit == "deg" ? 1e-2 : 1e-4);
    p[r.name] = std::clamp(v, r.min, r.max);
    drawn.emplace_back(r.name, p[r.name]);
  }
  Emitter e;
  const Layout l = generator_of(kind_)(p, d, e);
  const std::string name = name_ + "_s" + std::to_string(seed);
  std::string header = "# Instance " + std::to_string(seed) + " of the terrain family " + name_ +
                       " (" + file_ + "), made by `quadstep terrains --family " + name_ +
                       " --seed " + std::to_string(seed) + "`.\n# Drawn:";
  for (const auto& [k, v] : drawn) header += " " + k + " " + num(v);
  header += "\n";
  const std::string yaml =
      e.text(header, name, name_ + " " + std::to_string(seed) + ": " + l.summary,
             "terrain family " + name_ + " seed " + std::to_string(seed) + " (" + source_ + ")",
             friction_, l.forbidden_floor, round_to(l.goal_x, 1e-4));
  TerrainSpec spec = TerrainSpec::parse(yaml, name + ".yaml (family " + file_ + ")");
  return FamilyInstance{name, seed, std::move(drawn), yaml, std::move(spec)};
}

}  // namespace quadstep::terrain
