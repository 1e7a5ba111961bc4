// libFuzzer target: the parameter files (config/*.yaml) and --set overrides, as a user hands them
// to --config DIR and --set KEY=VALUE. The default config is loaded once; each input replaces one
// section's file with its text and then applies its overrides. Input: the first byte picks the
// section (modulo their number); the text up to a line "--set" is that file; every later line is
// one assignment. What follows is what every command does before it starts work: the run limits
// (run.limits.*) read and checked, and every value of the default config read back with the type
// its default has, as the modules read them.
// Seeds: fuzz/corpus/config/ (config files and overrides, valid and not).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "quadstep/core/config.h"
#include "quadstep/core/input_limits.h"
#include "quadstep/core/paths.h"

namespace {

std::vector<std::string> g_sections;  // section names of the default config (its file stems)
std::vector<std::string> g_texts;     // their files' texts
std::vector<std::string> g_leaves;    // every scalar and list key of the default config
std::vector<YAML::Node> g_defaults;   // their default values (the type to read them as)

void collect(const YAML::Node& n, const std::string& key) {
  if (n.IsMap()) {
    for (const auto& kv : n) collect(kv.second, key + "." + kv.first.Scalar());
  } else {
    g_leaves.push_back(key);
    g_defaults.push_back(n);
  }
}

// Reads `key` as its default is read: a number, a list of numbers, a bool or a string.
void read_like_default(const quadstep::Config& cfg, const std::string& key, const YAML::Node& def) {
  if (def.IsSequence()) {
    bool numbers = def.size() > 0;
    for (const auto& item : def)
      numbers = numbers && item.IsScalar() && [&] {
        try {
          item.as<double>();
          return true;
        } catch (const YAML::Exception&) {
          return false;
        }
      }();
    if (numbers) (void)cfg.get_list(key, def.size());
    return;
  }
  if (!def.IsScalar()) return;
  try {
    def.as<double>();
    (void)cfg.get<double>(key);
    (void)cfg.get_in(key, -1e9, 1e9);
    return;
  } catch (const YAML::Exception&) {
  }
  try {
    def.as<bool>();
    (void)cfg.get<bool>(key);
    return;
  } catch (const YAML::Exception&) {
  }
  (void)cfg.get<std::string>(key);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The default files' texts, kept: each input builds its Config afresh from them (YAML nodes
  // are shared on copy, so an override would otherwise leak into the next input).
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(quadstep::data_path("config")))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    g_sections.push_back(f.stem().string());
    g_texts.push_back(text.str());
  }
  const quadstep::Config cfg = quadstep::Config::load_default();
  for (const auto& s : g_sections) collect(cfg.node(s), s);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || g_sections.empty()) return 0;
  const std::string& section = g_sections[data[0] % g_sections.size()];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const size_t split = text.find("\n--set\n");
  const std::string file_text = text.substr(0, split);
  std::vector<std::string> sets;
  if (split != std::string::npos)
    for (size_t a = split + 7; a < text.size();) {
      const size_t e = std::min(text.find('\n', a), text.size());
      sets.push_back(text.substr(a, e - a));
      a = e + 1;
    }
  quadstep::fuzz::expect_input_errors_only([&] {
    quadstep::Config cfg;
    for (size_t i = 0; i < g_sections.size(); ++i)
      if (g_sections[i] != section)
        cfg.add_section(g_sections[i], g_texts[i], "config/" + g_sections[i] + ".yaml");
    cfg.add_section(section, file_text, "config/" + section + ".yaml");
    for (const auto& s : sets) cfg.set(s);
    (void)quadstep::InputLimits::from_config(cfg);
    for (size_t i = 0; i < g_leaves.size(); ++i) {
      // Each key on its own: a missing or mistyped key fails that read only.
      quadstep::fuzz::expect_input_errors_only(
          [&] { read_like_default(cfg, g_leaves[i], g_defaults[i]); });
      (void)cfg.origin(g_leaves[i]);
    }
  });
  return 0;
}
