#include "evaluation/metrics_json.h"

namespace hslam::evaluation {

void WriteMeanStd(const char* key, const MeanStd& value, JsonWriter* json) {
  json->Key(key).BeginObject();
  json->Key("mean").Value(value.mean).Key("std").Value(value.std);
  json->EndObject();
}

void WriteRelationStatistics(const RelationErrorStatistics& stats, JsonWriter* json) {
  json->Key("count").Value(stats.count);
  WriteMeanStd("translation_m", stats.translation_m, json);
  WriteMeanStd("rotation_deg", stats.rotation_deg, json);
  WriteMeanStd("translation_sq_m2", stats.translation_sq_m2, json);
  WriteMeanStd("rotation_sq_deg2", stats.rotation_sq_deg2, json);
}

void WriteErrorSummary(const char* key, const ErrorSummary& summary, JsonWriter* json) {
  json->Key(key).BeginObject();
  json->Key("count").Value(summary.count);
  json->Key("rmse").Value(summary.rmse);
  json->Key("mean").Value(summary.mean);
  json->Key("median").Value(summary.median);
  json->Key("max").Value(summary.max);
  json->EndObject();
}

}  // namespace hslam::evaluation
