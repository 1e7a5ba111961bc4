#pragma once
// Bounds on what a user can hand quadstep, so that no input asks for unbounded memory or time:
// the size of an input file and the extent of a terrain. The values live in config/run.yaml
// (run.limits.*, each with its reason); the command line installs the ones of its --config and
// --set, anything else reads the default config folder's once.
#include <filesystem>
#include <string>

#include "quadstep/core/config.h"

namespace quadstep {

struct InputLimits {
  long file_bytes = 0;            // the largest terrain or family file read, bytes
  double coordinate = 0.0;        // |x|, |y|, |z| of any point a terrain file gives, m
  double element_size = 0.0;      // the extent of one terrain element (box side, ramp length), m
  double plan_area = 0.0;         // the terrain's plan-view bounding box, m²
  long heightfield_samples = 0;   // rows × cols of one height field

  // run.limits.* of `cfg`, each checked (positive, bounded).
  static InputLimits from_config(const Config& cfg);
};

// The limits in force: the installed ones, else those of the default config folder (read once).
const InputLimits& input_limits();
// Makes `limits` the ones in force (the command line, after its --config and --set).
void install_input_limits(const InputLimits& limits);

// The whole of a regular file of at most input_limits().file_bytes; an InputError naming the file
// otherwise (missing, a folder, unreadable, or larger: read no further than the limit).
std::string read_input_file(const std::filesystem::path& path);

}  // namespace quadstep
