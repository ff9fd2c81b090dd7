#ifndef HSLAM_FRONTEND_POLAR_SCAN_H_
#define HSLAM_FRONTEND_POLAR_SCAN_H_

#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "frontend/psm_options.h"

namespace hslam::frontend {

// A laser scan preprocessed for Polar Scan Matching (Diosi & Kleeman 2007, §3.1): ranges
// median-filtered, far and invalid readings tagged, points segmented, and the points'
// Cartesian coordinates in the laser frame cached. Built once per scan, matched many
// times (as reference or current scan).
struct PolarScan {
  double time_s = 0.0;
  double angle_min_rad = 0.0;
  double angle_increment_rad = 0.0;
  Pose2 T_robot_laser;
  std::vector<float> range_m;  // filtered; NaN where not usable
  std::vector<int> segment;    // segment id per bearing, 0 = not usable (isolated/invalid)
  std::vector<float> x_m;      // laser-frame point of each bearing (valid where segment > 0)
  std::vector<float> y_m;
  // Unit normal of the surface at each bearing, from its two neighbours (NaN where they
  // are not in the same segment): the point-to-line refinement leans on it.
  std::vector<float> normal_x;
  std::vector<float> normal_y;
  int valid_count = 0;

  int size() const { return static_cast<int>(range_m.size()); }
  bool IsValid(int i) const { return segment[i] > 0; }
  // Same beam geometry (PSM projects one scan onto the other's bearings).
  bool SameGeometry(const PolarScan& other) const;
};

// Fills `out` from `scan`, reusing its storage (no allocation once sized).
void PreparePolarScan(const LaserScan& scan, const PsmOptions& options, PolarScan* out);

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_POLAR_SCAN_H_
