#ifndef HSLAM_BACKEND_KEYFRAME_H_
#define HSLAM_BACKEND_KEYFRAME_H_

#include <memory>

#include "core/pose2.h"
#include "core/sensor_data.h"

namespace hslam::backend {

// A pose-graph node of the hybrid pipeline: one scan of the best particle's trajectory
// (SPEC §2.8). Its id is its index in the back end's keyframe list and its node id.
struct Keyframe {
  int id = 0;
  // Index of the scan among the log's front-laser scans, and its time.
  int scan_index = 0;
  double time_s = 0.0;
  // The scan, the keyframe's own: the log is streamed, not kept.
  std::shared_ptr<const LaserScan> scan;
  // Path length travelled from the first keyframe (metres, along the sequential edges).
  double travelled_m = 0.0;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_KEYFRAME_H_
