#include "quadstep/core/config.h"

#include <algorithm>

#include "quadstep/core/paths.h"

namespace quadstep {
namespace {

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

}  // namespace

Config Config::load_dir(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw_input_error(dir.string(), 0, "", "no such folder");
  Config cfg;
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const std::string section = f.stem().string();
    try {
      YAML::Node root = YAML::LoadFile(f.string());
      if (!root.IsMap()) throw_input_error(f.string(), 1, "", "top level must be a mapping");
      cfg.sections_[section] = root;
      cfg.files_[section] = f.string();
    } catch (const YAML::Exception& e) {
      throw_input_error(f.string(), e.mark.line + 1, "", e.msg);
    }
  }
  return cfg;
}

Config Config::load_default() { return load_dir(data_path("config")); }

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
  if (!(v > 0.0))
    throw_input_error(file_of(dotted), node(dotted).Mark().line + 1, dotted,
                      "must be positive, got " + std::to_string(v));
  return v;
}

std::vector<double> Config::get_list(const std::string& dotted, size_t expected_size) const {
  const auto v = get<std::vector<double>>(dotted);
  if (v.size() != expected_size)
    throw_input_error(
        file_of(dotted), node(dotted).Mark().line + 1, dotted,
        "needs " + std::to_string(expected_size) + " values, got " + std::to_string(v.size()));
  return v;
}

void Config::set(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw_input_error("--set", 0, assignment, "expected section.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  if (!has(key)) throw_input_error("--set", 0, key, "no such parameter in config/");
  const auto parts = split_dotted(key);
  if (parts.size() < 2) throw_input_error("--set", 0, key, "name a key inside the section");
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw_input_error("--set", 0, key, "value '" + value + "' is not valid YAML");
  }
  // Same kind of value as the default: a number stays a number, a list a list.
  const YAML::Node old = node(key);
  if (old.IsScalar() && !parsed.IsScalar())
    throw_input_error("--set", 0, key, "expects a single value");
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
      throw_input_error("--set", 0, key, "expects a number, got '" + value + "'");
  }
  if (old.IsSequence() && !parsed.IsSequence())
    throw_input_error("--set", 0, key, "expects a list like [1, 2, 3]");
  YAML::Node n;
  n.reset(sections_[parts.front()]);
  for (size_t i = 1; i + 1 < parts.size(); ++i) n.reset(n[parts[i]]);
  n[parts.back()] = parsed;
}

}  // namespace quadstep
