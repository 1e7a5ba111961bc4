#pragma once
// Parameters: every tunable number lives in config/<section>.yaml under its own name, with its
// source in a comment. A Config is the merged tree of those files; "section.key.sub" addresses
// a value. Overrides (--set section.key=value) may only replace keys that exist, so a typo is
// an error, not a silently ignored value. Every number read is finite (NaN and ±inf are input
// errors), a key appears once per mapping, and an error names where the value came from: the
// file and line, or the --set assignment that gave it.
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <type_traits>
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

  // Adds (or replaces) section `section` from the YAML text of `file` (what load_dir does for
  // each file; the fuzz target fuzz/fuzz_config.cc feeds it directly).
  void add_section(const std::string& section, const std::string& yaml_text,
                   const std::string& file);

  // Applies "section.key=value"; the value is parsed as YAML (number, bool, list, string).
  void set(const std::string& assignment);

  bool has(const std::string& dotted) const;

  // Typed lookup with a one-line error naming the file and field on a missing key or bad type.
  template <typename T>
  T get(const std::string& dotted) const {
    const YAML::Node n = node(dotted);
    T value;
    try {
      value = n.as<T>();
    } catch (const YAML::Exception&) {
      fail(dotted, "has the wrong type");
    }
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, float>) {
      if (!std::isfinite(value)) fail(dotted, "must be a finite number");
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : value)
        if (!std::isfinite(v)) fail(dotted, "must hold finite numbers");
    }
    return value;
  }
  template <typename T>
  T get(const std::string& dotted, const T& fallback) const {
    return has(dotted) ? get<T>(dotted) : fallback;
  }
  // A positive number (gains, masses, durations).
  double get_positive(const std::string& dotted) const;
  // A number in [lo, hi], an integer in [lo, hi] (sizes, counts: bounded so that no value can ask
  // for unbounded memory or time).
  double get_in(const std::string& dotted, double lo, double hi) const;
  long get_int_in(const std::string& dotted, long lo, long hi) const;
  // A fixed-length list of numbers.
  std::vector<double> get_list(const std::string& dotted, size_t expected_size) const;

  // The node itself (throws InputError if missing).
  YAML::Node node(const std::string& dotted) const;
  // The file a section came from, for error messages.
  std::string file_of(const std::string& dotted) const;
  // Where the value of `dotted` came from: "--set key=value" if an override gave it (or one of
  // its parents), else its file; line: its line in that file (0 for an override or a missing key).
  std::string origin(const std::string& dotted) const;
  int origin_line(const std::string& dotted) const;
  // The one-line input error for `dotted` with `problem`, naming its origin.
  [[noreturn]] void fail(const std::string& dotted, const std::string& problem) const;

 private:
  std::map<std::string, YAML::Node> sections_;
  std::map<std::string, std::string> files_;
  std::map<std::string, std::string> overrides_;  // key → "--set key=value"
};

// Throws InputError (file:line: key: "appears twice") if any mapping in `node` holds a key twice
// (yaml-cpp keeps both and reads the first, so a repeated key silently loses).
void reject_duplicate_keys(const YAML::Node& node, const std::string& file);

}  // namespace quadstep
