#pragma once
// Parameters: every tunable number lives in config/<section>.yaml under its own name, with its
// source in a comment. A Config is the merged tree of those files; "section.key.sub" addresses
// a value. Overrides (--set section.key=value) may only replace keys that exist, so a typo is
// an error, not a silently ignored value.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "quadstep/core/error.h"

namespace quadstep {

class Config {
 public:
  // Loads every *.yaml in `dir`; the file stem is the section name.
  static Config load_dir(const std::filesystem::path& dir);
  // The default config folder (data_path("config")).
  static Config load_default();

  // Applies "section.key=value"; the value is parsed as YAML (number, bool, list, string).
  void set(const std::string& assignment);

  bool has(const std::string& dotted) const;

  // Typed lookup with a one-line error naming the file and field on a missing key or bad type.
  template <typename T>
  T get(const std::string& dotted) const {
    const YAML::Node n = node(dotted);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw_input_error(file_of(dotted), n.Mark().line + 1, dotted, "has the wrong type");
    }
  }
  template <typename T>
  T get(const std::string& dotted, const T& fallback) const {
    return has(dotted) ? get<T>(dotted) : fallback;
  }
  // A positive number (gains, masses, durations).
  double get_positive(const std::string& dotted) const;
  // A fixed-length list of numbers.
  std::vector<double> get_list(const std::string& dotted, size_t expected_size) const;

  // The node itself (throws InputError if missing).
  YAML::Node node(const std::string& dotted) const;
  // The file a section came from, for error messages.
  std::string file_of(const std::string& dotted) const;

 private:
  std::map<std::string, YAML::Node> sections_;
  std::map<std::string, std::string> files_;
};

}  // namespace quadstep
