#pragma once
// The closed-loop suite over terrain families (`quadstep bench --family`, `run --family`): an
// instance of a family (terrain::TerrainFamily) walked by the coupled planner and the WBC on the
// exact or the sensed map, judged by the course bar, and its failure classified (fell, stalled,
// touch-down above the bar, controller failure, short of the goal) with its place.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/eval/course_run.h"
#include "quadstep/terrain/terrain_family.h"
#include "quadstep/terrain/terrain_spec.h"

namespace quadstep::eval {

// The simulated time a course gets: run.time_base + run.time_per_metre × |goal − start| (as
// `quadstep run`), the goal at world x `goal_x` on the terrain's goal line (default: its goal).
double course_duration(const terrain::TerrainSpec& spec, const Config& config,
                       std::optional<double> goal_x = std::nullopt);

// "1..10", "3", "1,4,7", "1..3,8" → the instance seeds, in order (each at least 1, none twice).
// Throws InputError naming `field` on anything else.
std::vector<std::uint64_t> parse_instances(const std::string& text, const std::string& field);

// The failure classes, in the order of CourseRun::failure.
const std::vector<std::string>& failure_kinds();

// One instance walked: the instance's YAML is written to `dir`/NAME.yaml (atomically) and run
// from there (so the run's terrain is the file a person can open).
struct FamilyRun {
  std::string family, instance, map;
  std::uint64_t seed = 0;
  int solver_seed = 1;
  std::filesystem::path terrain_file;
  CourseRun course;
  CourseRun::Failure failure;  // kind "" when crossed
};
FamilyRun run_family_instance(const terrain::TerrainFamily& family, std::uint64_t seed,
                              const std::string& map, int solver_seed, const Config& config,
                              const std::filesystem::path& dir, bool log);

}  // namespace quadstep::eval
