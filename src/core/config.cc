#include "quadstep/core/config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "quadstep/core/paths.h"

namespace quadstep {
namespace {

// A number as the user would write it (no trailing zeros).
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::vector<std::string> split_dotted(const std::string& dotted) {
  std::vector<std::string> parts;
  size_t start = 0;
  while (true) {
    const size_t dot = dotted.find('.', start);
    parts.push_back(dotted.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

// Throws InputError (`from`: `key`: "must be a finite number") if a number of `value` where
// `old` (the value it replaces) holds a number is NaN or infinite; lists and maps element-wise.
void reject_non_finite(const YAML::Node& value, const YAML::Node& old, const std::string& from,
                       const std::string& key) {
  if (value.IsScalar() && old.IsScalar()) {
    double v = 0.0;
    try {
      old.as<double>();
      v = value.as<double>();
    } catch (const YAML::Exception&) {
      return;  // not a number, or replacing a non-number: Config::get checks the type
    }
    if (!std::isfinite(v)) throw_input_error(from, 0, key, "must be a finite number");
  } else if (value.IsSequence() && old.IsSequence() && old.size() > 0) {
    for (const auto& item : value) reject_non_finite(item, old[0], from, key);
  } else if (value.IsMap() && old.IsMap()) {
    for (const auto& kv : value) {
      const YAML::Node o = old[kv.first.Scalar()];
      if (o) reject_non_finite(kv.second, o, from, key + "." + kv.first.Scalar());
    }
  }
}

}  // namespace

Config Config::load_dir(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw_input_error(dir.string(), 0, "", "no such folder");
  Config cfg;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  // Read whole (the size limit of read_input_file is itself a config value, run.limits.*).
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) throw_input_error(f.string(), 0, "", "cannot be read");
    std::stringstream text;
    text << in.rdbuf();
    cfg.add_section(f.stem().string(), text.str(), f.string());
  }
  return cfg;
}

void Config::add_section(const std::string& section, const std::string& yaml_text,
                         const std::string& file) {
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (!root.IsMap()) throw_input_error(file, 1, "", "top level must be a mapping");
    reject_duplicate_keys(root, file);
    sections_[section] = root;
    files_[section] = file;
  } catch (const YAML::Exception& e) {
    throw_input_error(file, e.mark.line + 1, "", e.msg);
  }
}

Config Config::load_default() { return load_dir(data_path("config")); }

void reject_duplicate_keys(const YAML::Node& node, const std::string& file) {
  if (node.IsMap()) {
    std::vector<std::string> keys;
    for (const auto& kv : node) {
      const std::string k = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) != keys.end())
        throw_input_error(file, kv.first.Mark().line + 1, k, "appears twice in its mapping");
      keys.push_back(k);
      reject_duplicate_keys(kv.second, file);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) reject_duplicate_keys(item, file);
  }
}

std::string Config::origin(const std::string& dotted) const {
  // The override of the key itself or of the nearest parent that was replaced whole.
  for (std::string k = dotted;;) {
    const auto it = overrides_.find(k);
    if (it != overrides_.end()) return it->second;
    const size_t dot = k.rfind('.');
    if (dot == std::string::npos) break;
    k.resize(dot);
  }
  return file_of(dotted);
}

int Config::origin_line(const std::string& dotted) const {
  if (origin(dotted) != file_of(dotted) || !has(dotted)) return 0;
  return node(dotted).Mark().line + 1;
}

void Config::fail(const std::string& dotted, const std::string& problem) const {
  throw_input_error(origin(dotted), origin_line(dotted), dotted, problem);
}

std::string Config::file_of(const std::string& dotted) const {
  const auto parts = split_dotted(dotted);
  const auto it = files_.find(parts.front());
  return it == files_.end() ? "config/" + parts.front() + ".yaml" : it->second;
}

bool Config::has(const std::string& dotted) const {
  const auto parts = split_dotted(dotted);
  const auto it = sections_.find(parts.front());
  if (it == sections_.end()) return false;
  // Node::reset rebinds; operator= would overwrite the referenced node (yaml-cpp semantics).
  YAML::Node n;
  n.reset(it->second);
  for (size_t i = 1; i < parts.size(); ++i) {
    if (!n.IsMap() || !n[parts[i]]) return false;
    n.reset(n[parts[i]]);
  }
  return true;
}

YAML::Node Config::node(const std::string& dotted) const {
  const auto parts = split_dotted(dotted);
  const auto it = sections_.find(parts.front());
  if (it == sections_.end()) throw_input_error(file_of(dotted), 0, dotted, "no such section");
  // yaml-cpp's operator[] on a non-const node would insert; walk a const view instead.
  const YAML::Node root = it->second;
  std::vector<YAML::Node> path{root};
  for (size_t i = 1; i < parts.size(); ++i) {
    const YAML::Node& cur = path.back();
    if (!cur.IsMap() || !cur[parts[i]]) throw_input_error(file_of(dotted), 0, dotted, "missing");
    path.push_back(cur[parts[i]]);
  }
  return path.back();
}

double Config::get_positive(const std::string& dotted) const {
  const double v = get<double>(dotted);
  if (!(v > 0.0)) fail(dotted, "must be positive, got " + std::to_string(v));
  return v;
}

double Config::get_in(const std::string& dotted, double lo, double hi) const {
  const double v = get<double>(dotted);
  if (!(v >= lo && v <= hi))
    fail(dotted, "must be in [" + num(lo) + ", " + num(hi) + "], got " + num(v));
  return v;
}

long Config::get_int_in(const std::string& dotted, long lo, long hi) const {
  const YAML::Node n = node(dotted);
  double d = 0.0;
  try {
    d = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(dotted, "has the wrong type");
  }
  if (!std::isfinite(d) || d != std::floor(d)) fail(dotted, "must be a whole number");
  if (!(d >= static_cast<double>(lo) && d <= static_cast<double>(hi)))
    fail(dotted, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                     num(d));
  return static_cast<long>(d);
}

std::vector<double> Config::get_list(const std::string& dotted, size_t expected_size) const {
  const auto v = get<std::vector<double>>(dotted);
  if (v.size() != expected_size)
    fail(dotted,
         "needs " + std::to_string(expected_size) + " values, got " + std::to_string(v.size()));
  return v;
}

void Config::set(const std::string& assignment) {
  // Every error names the assignment as the user typed it.
  const std::string from = "--set " + assignment;
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw_input_error(from, 0, assignment, "expected section.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (!has(key)) throw_input_error(from, 0, key, "no such parameter in config/");
  const auto parts = split_dotted(key);
  if (parts.size() < 2) throw_input_error(from, 0, key, "name a key inside the section");
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw_input_error(from, 0, key, "value '" + value + "' is not valid YAML");
  }
  // Same kind of value as the default: a number stays a number, a list a list.
  const YAML::Node old = node(key);
  if (old.IsScalar() && !parsed.IsScalar())
    throw_input_error(from, 0, key, "expects a single value");
  if (old.IsScalar()) {
    bool old_num = true, new_num = true;
    try {
      old.as<double>();
    } catch (...) {
      old_num = false;
    }
    try {
      parsed.as<double>();
    } catch (...) {
      new_num = false;
    }
    if (old_num && !new_num)
      throw_input_error(from, 0, key, "expects a number, got '" + value + "'");
  }
  if (old.IsSequence() && !parsed.IsSequence())
    throw_input_error(from, 0, key, "expects a list like [1, 2, 3]");
  YAML::Node n;
  n.reset(sections_[parts.front()]);
  for (size_t i = 1; i + 1 < parts.size(); ++i) n.reset(n[parts[i]]);
  reject_duplicate_keys(parsed, from);
  // No number of the config is NaN or infinite (Config::get rejects them when read): an override
  // that gives one is rejected now, also for a key this command never reads.
  reject_non_finite(parsed, old, from, key);
  n[parts.back()] = parsed;
  overrides_[key] = from;
}

}  // namespace quadstep
