#pragma once
// Checks every command makes before it starts work (docs/hardening.md): its parameters loaded
// with their --set overrides, its output folder writable, its numbers finite and within the
// bounds of config/run.yaml limits.*. Each failure is an InputError naming the option: one line,
// exit code 2, nothing run and nothing written.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::apps {

// The parameters of a command: --config DIR (empty: the data root's config/) with the --set
// overrides applied; the input limits of that config (run.limits.*) installed for the terrain
// reader.
Config load_config(const std::string& dir, const std::vector<std::string>& sets);

// An output folder: a folder already, or creatable (its nearest existing ancestor a folder), and
// a file can be created in it (a probe file made and removed again; the folder itself is not
// created here). Otherwise "OPTION: 'DIR' ...".
void require_writable_dir(const std::string& option, const std::filesystem::path& dir);
// An output file: not a folder, and its folder writable as above.
void require_writable_file(const std::string& option, const std::filesystem::path& file);

// A number from the command line: finite and within [lo, hi] ((lo, hi] if `lo_open`); `bound`
// names where the bounds come from (e.g. "run.limits.max_duration"). Returns `v`.
double require_in(const std::string& option, double v, double lo, double hi, bool lo_open,
                  const std::string& unit, const std::string& bound);
// A goal x: finite and on the terrain's plan-view extent.
void require_goal_on(const std::string& option, double x, const terrain::TerrainSpec& spec);
// At most `max` items (seeds, instances) from `option`, `bound` naming the limit.
void require_count(const std::string& option, std::size_t n, long max, const std::string& bound);

// --jobs: in [1, run.limits.max_jobs].
void require_jobs(const Config& cfg, int jobs);

}  // namespace quadstep::apps
