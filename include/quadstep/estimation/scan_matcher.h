#pragma once
// The scan-to-map correction (issue 25 item 3; the paper's ref [49] corrects its leg-inertial
// odometry with LiDAR scan matching): each depth scan, registered with the estimated pose,
// against a reference height grid kept from the scans themselves. A cell of the reference
// (ref_cell wide) holds the mean height of the first ref_points points that fell in it and is
// frozen from then on, so the reference is the terrain as the estimate saw it when it first saw
// it (unquantized, unlike the occupancy map's voxels, and not dragged along by later drift). A
// point within max_range of the sensor, above a frozen cell whose heights spread by at most
// ref_spread (a flat patch: no edge), on a surface the terrain map says faces up (normal z ≥
// min_normal_z), has the residual r_j = p_j,z − h_ref; residuals beyond max_residual are left
// out, and the base is −mean(r_j) higher than estimated, with the mean's variance σ²/n, at least
// min_sigma². (A fit of the tilt beside the height, the points' lever arms about the base, was
// tried and dropped: the points lie 0.5-1 m ahead in a narrow field of view, so height and pitch
// are nearly collinear, and the fit's height came out centimetres off.) A fixed grid of
// ref_size² cells addressed modulo its size (each holds its cell's key: another cell's points
// start it anew): constant memory, no allocation per scan.
#include <vector>

#include "quadstep/core/config.h"
#include "quadstep/core/types.h"
#include "quadstep/terrain/terrain_model.h"

namespace quadstep::estimation {

struct ScanMatcherParams {
  bool enabled = true;
  int max_points = 1500;         // points used of a scan (evenly strided)
  int min_points = 200;          // fewer matched points: no correction
  double max_residual = 0.05;    // m: a point further from the map's surface is left out
  double min_normal_z = 0.7;     // surfaces facing up (≤ 45°)
  double point_sigma = 0.01;     // m: a point's distance to the map's surface, 1 σ
  double min_sigma = 0.005;      // m: the correction's σ is at least this (the map's own error
                                 // is shared by every point: it does not average out)
  double max_correction = 0.05;  // m: a larger δz is not trusted (no correction)
  double ref_cell = 0.02;        // m: the reference grid's cell
  int ref_points = 10;           // points a reference cell averages before it is frozen
  double ref_spread = 0.004;     // m: a frozen cell's heights spread by at most this (std)
  int ref_size = 1024;           // cells per side of the reference grid (modulo addressing)
  double max_range = 1.0;        // m: only points this close to the sensor (its error grows as d²)
  static ScanMatcherParams from_config(const Config& cfg);
};

struct ScanMatch {
  bool ok = false;
  double dz = 0.0, variance = 0.0;  // the height correction (m, world up) and its variance
  int points = 0;                   // matched
  double residual_rms = 0.0;        // before the correction, m
};

class ScanMatcher {
 public:
  explicit ScanMatcher(const ScanMatcherParams& params);
  // `points`: the scan in the world frame as the estimate registered it, seen from `origin` (the
  // sensor); `base`: the estimated base position; `map`: the terrain map (for which surfaces face
  // up).
  ScanMatch match(const std::vector<Vec3>& points, const Vec3& origin, const Vec3& base,
                  const terrain::TerrainModel& map) const;
  // Adds the scan's points (as registered after the correction) to the reference's cells that
  // are not frozen yet.
  void add_to_reference(const std::vector<Vec3>& points, const Vec3& origin);
  const ScanMatcherParams& params() const { return p_; }

 private:
  struct Cell {
    long ix = 0, iy = 0;  // the cell this slot holds
    int n = 0;
    double sum = 0.0, sum_sq = 0.0;
  };
  const Cell* frozen(double x, double y) const;
  ScanMatcherParams p_;
  std::vector<Cell> ref_;
};

}  // namespace quadstep::estimation
