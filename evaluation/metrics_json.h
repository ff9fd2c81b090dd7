#ifndef HSLAM_EVALUATION_METRICS_JSON_H_
#define HSLAM_EVALUATION_METRICS_JSON_H_

#include "core/json_writer.h"
#include "evaluation/relations.h"
#include "evaluation/trajectory_metrics.h"

// The JSON layout of the metrics, shared by `hslam evaluate --json` and `hslam compare`'s
// table.json so that scripts read both the same way.

namespace hslam::evaluation {

// "key": {"mean": m, "std": s}
void WriteMeanStd(const char* key, const MeanStd& value, JsonWriter* json);
// "count", then "translation_m", "rotation_deg" and their squared variants as mean/std.
void WriteRelationStatistics(const RelationErrorStatistics& stats, JsonWriter* json);
// "key": {"count", "rmse", "mean", "median", "max"}
void WriteErrorSummary(const char* key, const ErrorSummary& summary, JsonWriter* json);

}  // namespace hslam::evaluation

#endif  // HSLAM_EVALUATION_METRICS_JSON_H_
