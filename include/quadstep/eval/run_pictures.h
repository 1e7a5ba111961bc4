#pragma once
// Run pictures: the log of a run (log.csv from RunRecorder) turned into PNGs a person can read
// at a glance — CoM tracking, joint torques against their limits, and the terrain seen from
// above with the executed touch-downs and the CoM path (DESIGN.md "Outputs of a run").
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "quadstep/terrain/terrain_spec.h"
#include "quadstep/viz/image.h"

namespace quadstep::eval {

// log.csv parsed column by column (values as doubles, "nan" kept as NaN).
class RunLog {
 public:
  // Throws InputError ("log.csv:line: ...") on an empty text, a row with the wrong number of
  // fields or a value that is not a number. `label` names the source in messages.
  static RunLog parse(const std::string& csv, const std::string& label = "log.csv");

  bool has(const std::string& column) const { return index_.count(column) != 0; }
  // Throws InputError naming the missing column.
  const std::vector<double>& column(const std::string& name) const;
  std::size_t rows() const { return rows_; }
  const std::vector<std::string>& names() const { return names_; }

 private:
  std::string label_;
  std::vector<std::string> names_;
  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<double>> columns_;
  std::size_t rows_ = 0;
};

// A foot touch-down seen in the log: the first logged row of a contact (contact_<leg> 0 -> 1,
// or in contact on the first row), with the foot position logged on that row.
struct TouchDown {
  Foot foot;
  double t;
  Vec3 position;
};
// Empty if the log has no foot_<leg>_x/y/z columns.
std::vector<TouchDown> touch_downs(const RunLog& log);

struct RunPictureOptions {
  double torque_limit = 150.0;  // [N m] drawn as ±limit on the torque plot
  // top_view.png shows the exact height-deviation cost (the paper's Fig. 12 grey scale);
  // also write top_view_height.png with the heights (viridis).
  bool height_view = true;
  // Map area around the run: the path's bounding box plus this margin, within the terrain.
  double margin = 1.0;  // [m]
  // The map the planner used when it is not the exact terrain (`quadstep run --map sensed`):
  // also write top_view_sensed.png, its cost at the end of the run on the same cells (unknown
  // cells in the unknown colour), with the same touch-downs and CoM path.
  const terrain::TerrainModel* sensed_map = nullptr;
};

// Writes tracking.png, torques.png and top_view.png (and top_view_height.png, and
// top_view_sensed.png with a sensed map) into `dir`
// (created), each through a temporary name. Returns the files written. Throws InputError on a
// malformed log (see RunLog::parse) or when the log lacks t / com_* columns; a log without
// torque columns skips torques.png, one without foot columns draws no touch-downs.
std::vector<std::filesystem::path> write_run_pictures(const std::filesystem::path& dir,
                                                      const std::string& csv,
                                                      const terrain::TerrainSpec& terrain,
                                                      const RunPictureOptions& options);
// The same with default options and the given torque limit.
std::vector<std::filesystem::path> write_run_pictures(const std::filesystem::path& dir,
                                                      const std::string& csv,
                                                      const terrain::TerrainSpec& terrain,
                                                      double torque_limit);

// One run of a course drawn with others on one top view (quadstep report: every seed of a
// planner): its CoM path and executed touch-downs, and a label for the legend ("seed 3").
struct RunTrace {
  std::string label;
  std::vector<Vec2> com;
  std::vector<std::pair<Foot, Vec2>> touchdowns;
  bool crossed = true;
};
// The exact terrain cost around every trace (the paper's Fig. 12 grey scale), each run's path and
// touch-downs in its own colour (the touch-down marker by leg, as top_view.png), a failed run's
// path dashed-looking thin. `max_pixels`: the longer side of the map.
viz::Image course_top_view(const terrain::TerrainSpec& terrain, const std::vector<RunTrace>& runs,
                           const std::string& title, int max_pixels = 900);

}  // namespace quadstep::eval
