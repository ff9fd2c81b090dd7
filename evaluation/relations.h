#ifndef HSLAM_EVALUATION_RELATIONS_H_
#define HSLAM_EVALUATION_RELATIONS_H_

#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"
#include "core/trajectory_io.h"

namespace hslam::evaluation {

// One hand-made relation of Kümmerle et al. 2009: the robot pose at time t2 expressed in
// the frame of the robot pose at time t1.
struct Relation {
  double t1_s = 0.0;
  double t2_s = 0.0;
  Pose2 T_1_2;
};

// Reads a relations file (plain, .gz or .bz2): one relation per line,
// "t1 t2 x y z roll pitch yaw" (seconds, metres, radians; z, roll and pitch are parsed
// but ignored, the metric is planar). Blank lines and lines starting with '#' are skipped.
// Any other malformed line is an error naming file:line; so is a file with no relation.
Status ReadRelations(const std::string& path, std::vector<Relation>* relations);

// Mean and standard deviation of one error sequence. The deviation is the sample one
// (divides by n - 1), as in the published numbers of Hess et al. 2016 that the README
// quotes; NaN when there are fewer than two values (mean NaN for none).
struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
};

// The relation-metric statistics over one set of relations.
struct RelationErrorStatistics {
  int count = 0;              // relations that entered the statistics
  MeanStd translation_m;      // |δ.xy − r.xy|
  MeanStd rotation_deg;       // |wrap(δ.yaw − r.yaw)|
  MeanStd translation_sq_m2;  // squared translational errors
  MeanStd rotation_sq_deg2;   // squared rotational errors, in degrees²
};

struct RelationMetricOptions {
  // A relation's pose at t1 (t2) is the trajectory pose with the nearest timestamp, and
  // only if it lies within this many seconds (Kümmerle et al. match laser timestamps).
  double max_time_difference_s = 0.1;
  // Relations with |t2 − t1| up to this span also enter the "local" statistics.
  double local_max_span_s = 5.0;

  bool IsValid(std::string* why) const;
};

struct RelationMetricResult {
  int relations = 0;              // relations given
  int unmatched = 0;              // relations without a pose within the tolerance at t1 or t2
  RelationErrorStatistics all;    // every matched relation
  RelationErrorStatistics local;  // matched relations with |t2 − t1| <= local_max_span_s
};

// The relation metric of Kümmerle et al. 2009 of `trajectory` (any time order) against
// `relations`. Never fails: with no matched relation `all.count` is 0 and the statistics
// are NaN; callers decide whether that is an error. The options must be valid.
RelationMetricResult EvaluateRelations(const Trajectory& trajectory,
                                       const std::vector<Relation>& relations,
                                       const RelationMetricOptions& options = {});

}  // namespace hslam::evaluation

#endif  // HSLAM_EVALUATION_RELATIONS_H_
