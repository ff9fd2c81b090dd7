#include "core/trajectory_io.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/file_io.h"
#include "core/line_reader.h"
#include "core/text_parsing.h"

namespace hslam {

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# timestamp x y z qx qy qz qw\n";
  out.reserve(out.size() + trajectory.size() * 96);
  char line[160];
  for (const StampedPose& stamped : trajectory) {
    const double half = 0.5 * stamped.pose.yaw;
    std::snprintf(line, sizeof(line), "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", stamped.time_s,
                  stamped.pose.x, stamped.pose.y, std::sin(half), std::cos(half));
    out += line;
  }
  return out;
}

Status WriteTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  return WriteFileAtomically(path, FormatTumTrajectory(trajectory));
}

Status ReadTumTrajectory(const std::string& path, Trajectory* trajectory) {
  trajectory->clear();
  std::unique_ptr<LineReader> reader;
  Status status = LineReader::Open(path, &reader);
  if (!status.ok()) return status;
  std::string_view line;
  Tokens tokens;
  while (reader->Next(&line)) {
    Tokenize(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(reader->line_number()) + ": ";
    if (tokens.size() != 8)
      return Status::InvalidInput(where + "expected 8 values (t x y z qx qy qz qw), got " +
                                  std::to_string(tokens.size()));
    double v[8];
    for (int i = 0; i < 8; ++i)
      if (!ParseFiniteDouble(tokens[i], &v[i]))
        return Status::InvalidInput(where + "not a finite number: '" + std::string(tokens[i]) +
                                    "'");
    const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
    const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
    if (norm < 1e-6) return Status::InvalidInput(where + "zero quaternion");
    const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
    trajectory->push_back({v[0], Pose2(v[1], v[2], yaw)});
  }
  if (!reader->status().ok()) return reader->status();
  if (trajectory->empty()) return Status::InvalidInput(path + ": no poses in trajectory file");
  return Status::Ok();
}

}  // namespace hslam
