// CARMEN log reader. Message layouts follow the CARMEN logger's own header comments:
//   ODOM x y theta tv rv accel ts host logger_ts
//   FLASER|RLASER n r1..rn x y theta odom_x odom_y odom_theta ts host logger_ts
//   ROBOTLASER1|2 type start_angle fov resolution max_range accuracy remission_mode
//       n r1..rn m e1..em laser_x laser_y laser_theta robot_x robot_y robot_theta
//       tv rv forward_safety side_safety turn_axis ts host logger_ts
//   RAWLASER1..4 type start_angle fov resolution max_range accuracy remission_mode
//       n r1..rn m e1..em ts host logger_ts
//   IMU gyro_z accel_x accel_y ts host logger_ts              (HybridSLAM's planar IMU)
//   IMU ax ay az q0 q1 q2 q3 mx my mz gx gy gz ts host logger_ts   (CARMEN's IMU)
//   PARAM name value [ts host logger_ts]
#include "core/carmen_reader.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <set>

#include "core/line_reader.h"
#include "core/message_reorderer.h"
#include "core/text_parsing.h"

namespace hslam {
namespace {

constexpr int kMaxBeams = 100000;
const std::set<std::string_view> kIgnoredMessages = {
    "SYNC",    "TRUEPOS",      "NMEA-GGA",        "NMEA-RMC",   "SONAR",
    "BUMPER",  "SCANMARK",     "POSITIONLASER",   "VECTORMOVE", "ROBOTVELOCITY",
    "GPSNMEA", "BASEVELOCITY", "FOLLOWTRAJECTORY"};

// FLASER carries no angles: a 180-degree sweep starting at -90 degrees. 181 (or 361)
// beams include both ends; 180 (or 360) beams stop one step short of +90 degrees.
void SetLegacyLaserGeometry(int beams, LaserScan* scan) {
  scan->angle_min_rad = -M_PI / 2.0;
  scan->angle_increment_rad = (beams % 2 == 1) ? M_PI / (beams - 1) : M_PI / beams;
}

// Ranges are stored as float: a reading beyond float's range, or one that rounds to zero,
// is as invalid as NaN or a negative one (it would otherwise become inf or 0).
float ToRange(double value) {
  constexpr float kInvalid = std::numeric_limits<float>::quiet_NaN();
  if (!std::isfinite(value) || value <= 0.0 || value > std::numeric_limits<float>::max())
    return kInvalid;
  const float range = static_cast<float>(value);
  return range > 0.0f ? range : kInvalid;
}

class LineParser {
 public:
  LineParser(const Tokens& tokens, SensorLog* log) : tokens_(tokens), log_(log) {}

  // Parses one message; on failure returns false with the reason in *why.
  bool Parse(std::string* why) {
    const std::string_view type = tokens_[0];
    if (type == "ODOM") return ParseOdometry(why);
    if (type == "FLASER") return ParseLegacyLaser(0, why);
    if (type == "RLASER") return ParseLegacyLaser(1, why);
    if (type == "ROBOTLASER1") return ParseRobotLaser(0, why);
    if (type == "ROBOTLASER2") return ParseRobotLaser(1, why);
    if (type.size() == 9 && type.substr(0, 8) == "RAWLASER" && type[8] >= '1' && type[8] <= '4')
      return ParseRawLaser(type[8] - '1', why);
    if (type == "IMU") return ParseImu(why);
    if (type == "PARAM") return ParseParam(why);
    *why = "unknown message type '" + std::string(type) + "'";
    return false;
  }

 private:
  bool Fail(std::string* why, const std::string& reason) {
    *why = reason;
    return false;
  }

  bool Number(size_t i, double* value, std::string* why) {
    if (i >= tokens_.size()) return Fail(why, "line ends early (truncated?)");
    if (!ParseFiniteDouble(tokens_[i], value))
      return Fail(why, "not a finite number: '" + std::string(tokens_[i]) + "'");
    return true;
  }

  bool Numbers(size_t first, int count, double* values, std::string* why) {
    for (int k = 0; k < count; ++k)
      if (!Number(first + k, &values[k], why)) return false;
    return true;
  }

  // The trailing "ts host logger_ts" (logger_ts optional) must end the line exactly.
  bool Timestamp(size_t i, double* time_s, std::string* why) {
    const size_t remaining = tokens_.size() > i ? tokens_.size() - i : 0;
    if (remaining < 2 || remaining > 3)
      return Fail(why, "expected 'timestamp host logger_timestamp' at value " + std::to_string(i) +
                           ", the line has " + std::to_string(tokens_.size()) + " values");
    return Number(i, time_s, why);
  }

  bool BeamCount(size_t i, int* beams, std::string* why) {
    if (i >= tokens_.size()) return Fail(why, "line ends early (truncated?)");
    if (!ParseInt(tokens_[i], beams) || *beams <= 0 || *beams > kMaxBeams)
      return Fail(why, "bad beam count '" + std::string(tokens_[i]) + "' (1.." +
                           std::to_string(kMaxBeams) + ")");
    return true;
  }

  bool Ranges(size_t first, int beams, LaserScan* scan, std::string* why) {
    if (first + beams > tokens_.size())
      return Fail(why, "beam count " + std::to_string(beams) + " disagrees with the line's " +
                           std::to_string(tokens_.size() - first) + " remaining values");
    scan->ranges_m.resize(beams);
    for (int k = 0; k < beams; ++k) {
      double value = 0.0;
      if (!ParseDouble(tokens_[first + k], &value))
        return Fail(why, "range " + std::to_string(k) + " is not a number: '" +
                             std::string(tokens_[first + k]) + "'");
      scan->ranges_m[k] = ToRange(value);
    }
    return true;
  }

  bool ParseOdometry(std::string* why) {
    double v[6];
    OdometryReading reading;
    if (!Numbers(1, 6, v, why) || !Timestamp(7, &reading.time_s, why)) return false;
    reading.pose = Pose2(v[0], v[1], v[2]);
    reading.tv_mps = v[3];
    reading.rv_radps = v[4];
    log_->odometry.push_back(reading);
    return true;
  }

  bool ParseLegacyLaser(int sensor_id, std::string* why) {
    int beams = 0;
    if (!BeamCount(1, &beams, why)) return false;
    // One beam spans no sweep: its bearing would be -90 degrees + 0 * inf.
    if (beams < 2) return Fail(why, "a FLASER/RLASER sweep needs at least 2 beams");
    LaserScan scan;
    scan.sensor_id = sensor_id;
    SetLegacyLaserGeometry(beams, &scan);
    if (sensor_id == 1) scan.T_robot_laser = Pose2(0.0, 0.0, M_PI);
    double pose[6];
    if (!Ranges(2, beams, &scan, why) || !Numbers(2 + beams, 6, pose, why) ||
        !Timestamp(8 + beams, &scan.time_s, why))
      return false;
    scan.odom_pose = Pose2(pose[3], pose[4], pose[5]);
    scan.range_max_m = 0.0;  // resolved after reading (PARAM or the largest reading)
    log_->scans.push_back(std::move(scan));
    return true;
  }

  // The shared header of ROBOTLASER and RAWLASER; returns the index after the remissions.
  bool ParseLaserConfigAndRanges(int sensor_id, LaserScan* scan, size_t* next, std::string* why) {
    double config[6];  // type start_angle fov resolution max_range accuracy
    if (!Numbers(1, 6, config, why)) return false;
    int beams = 0;
    if (!BeamCount(8, &beams, why) || !Ranges(9, beams, scan, why)) return false;
    if (!(config[3] > 0.0) || !(config[4] > 0.0))
      return Fail(why, "angular resolution and maximum range must be positive");
    if (!std::isfinite(config[1] + (beams - 1) * config[3]))
      return Fail(why, "start angle + (beams - 1) x resolution is not a finite bearing");
    scan->sensor_id = sensor_id;
    scan->angle_min_rad = config[1];
    scan->angle_increment_rad = config[3];
    scan->range_max_m = config[4];
    int remissions = 0;
    const size_t remission_count_at = 9 + static_cast<size_t>(beams);
    if (remission_count_at >= tokens_.size() ||
        !ParseInt(tokens_[remission_count_at], &remissions) || remissions < 0 ||
        remissions > kMaxBeams)
      return Fail(why, "bad remission count");
    *next = remission_count_at + 1 + remissions;
    if (*next > tokens_.size()) return Fail(why, "line ends early (truncated?)");
    return true;
  }

  bool ParseRobotLaser(int sensor_id, std::string* why) {
    LaserScan scan;
    size_t i = 0;
    if (!ParseLaserConfigAndRanges(sensor_id, &scan, &i, why)) return false;
    double v[11];  // laser pose, robot pose, tv rv forward_safety side_safety turn_axis
    if (!Numbers(i, 11, v, why) || !Timestamp(i + 11, &scan.time_s, why)) return false;
    const Pose2 laser(v[0], v[1], v[2]);
    const Pose2 robot(v[3], v[4], v[5]);
    scan.T_robot_laser = Between(robot, laser);
    if (!std::isfinite(scan.T_robot_laser.x) || !std::isfinite(scan.T_robot_laser.y))
      return Fail(why, "the laser and robot poses are too far apart to give a mounting");
    scan.odom_pose = robot;
    log_->scans.push_back(std::move(scan));
    return true;
  }

  bool ParseRawLaser(int sensor_id, std::string* why) {
    LaserScan scan;
    size_t i = 0;
    if (!ParseLaserConfigAndRanges(sensor_id, &scan, &i, why)) return false;
    if (!Timestamp(i, &scan.time_s, why)) return false;
    log_->scans.push_back(std::move(scan));
    return true;
  }

  bool ParseImu(std::string* why) {
    ImuReading reading;
    const size_t n = tokens_.size();
    if (n >= 6 && n <= 7) {  // IMU gyro_z accel_x accel_y ts host [logger_ts]
      double v[3];
      if (!Numbers(1, 3, v, why) || !Timestamp(4, &reading.time_s, why)) return false;
      reading.gyro_z_radps = v[0];
      reading.accel_x_mps2 = v[1];
      reading.accel_y_mps2 = v[2];
    } else if (n >= 16 && n <= 17) {  // CARMEN: accel xyz, quaternion, magnetometer, gyro xyz
      double v[13];
      if (!Numbers(1, 13, v, why) || !Timestamp(14, &reading.time_s, why)) return false;
      reading.accel_x_mps2 = v[0];
      reading.accel_y_mps2 = v[1];
      reading.gyro_z_radps = v[12];
    } else {
      return Fail(why, "IMU line with " + std::to_string(n) +
                           " values (expected 'IMU gyro_z accel_x accel_y ts host logger_ts')");
    }
    log_->imu.push_back(reading);
    return true;
  }

  bool ParseParam(std::string* why) {
    if (tokens_.size() < 3) return Fail(why, "PARAM needs a name and a value");
    log_->params[std::string(tokens_[1])] = std::string(tokens_[2]);
    return true;
  }

  const Tokens& tokens_;
  SensorLog* log_;
};

double ParamOr(const SensorLog& log, const std::string& name, double fallback) {
  const auto it = log.params.find(name);
  double value = 0.0;
  if (it == log.params.end() || !ParseFiniteDouble(it->second, &value)) return fallback;
  return value;
}

// FLASER/RLASER carry neither the laser mounting nor the maximum range: take them from
// PARAM lines, or else the largest reading of that laser (the sensor's max-range code,
// e.g. 81.83 m in intel, 50 m in aces).
struct LegacyLasers {
  double range_max_m[2] = {0.0, 0.0};
  Pose2 T_robot_laser[2];
};

bool IsLegacy(const LaserScan& scan) { return scan.sensor_id < 2 && scan.range_max_m == 0.0; }

// Raises largest[sensor] to the scan's largest finite reading (legacy lasers only).
void NoteLargestReading(const LaserScan& scan, double largest[2]) {
  if (!IsLegacy(scan)) return;
  for (const float r : scan.ranges_m)
    if (std::isfinite(r)) largest[scan.sensor_id] = std::max(largest[scan.sensor_id], double(r));
}

LegacyLasers ResolveLegacyLasers(const SensorLog& log, const double largest[2]) {
  LegacyLasers lasers;
  const double front_offset = ParamOr(log, "robot_frontlaser_offset", 0.0);
  const double rear_offset = ParamOr(log, "robot_rearlaser_offset", 0.0);
  for (int sensor = 0; sensor < 2; ++sensor) {
    const char* max_param = sensor == 0 ? "robot_front_laser_max" : "robot_rear_laser_max";
    double range_max = ParamOr(log, max_param, 0.0);
    if (range_max <= 0.0) range_max = largest[sensor];
    lasers.range_max_m[sensor] = std::max(range_max, 0.1);
    lasers.T_robot_laser[sensor] =
        sensor == 0 ? Pose2(front_offset, 0.0, 0.0) : Pose2(rear_offset, 0.0, M_PI);
  }
  return lasers;
}

void ApplyLegacyLasers(const LegacyLasers& lasers, LaserScan* scan) {
  if (!IsLegacy(*scan)) return;
  scan->range_max_m = lasers.range_max_m[scan->sensor_id];
  scan->T_robot_laser = lasers.T_robot_laser[scan->sensor_id];
}

void ResolveLegacyLaserParameters(SensorLog* log) {
  double largest[2] = {0.0, 0.0};
  for (const LaserScan& scan : log->scans) NoteLargestReading(scan, largest);
  const LegacyLasers lasers = ResolveLegacyLasers(*log, largest);
  for (LaserScan& scan : log->scans) ApplyLegacyLasers(lasers, &scan);
}

}  // namespace

namespace {

// Re-bases odometry poses, in file order, past jumps faster than a robot drives: the jump
// becomes no motion, and every later pose is moved by the same rigid offset, so the
// motion after the jump is kept (and a spike's return jump undoes its offset).
class OdometryJumpFilter {
 public:
  explicit OdometryJumpFilter(double max_speed_mps) : max_speed_mps_(max_speed_mps) {}

  // Re-bases *pose (at time_s); returns the jump (metres) when it was one, else 0.
  double Apply(double time_s, Pose2* pose) {
    Pose2 corrected = offset_ * *pose;
    double jump = 0.0;
    if (last_ && max_speed_mps_ > 0.0) {
      // Stamps may step back or repeat (reordered messages): a tenth of a second at least.
      const double dt = std::max(std::abs(time_s - last_time_s_), kMinIntervalS);
      const double distance = (corrected.translation() - last_->translation()).norm();
      if (distance > kMinJumpM && distance > max_speed_mps_ * dt) {
        offset_ = Pose2(last_->x, last_->y, corrected.yaw) * pose->Inverse();
        jump = distance;
        corrected = offset_ * *pose;
      }
    }
    *pose = corrected;
    last_ = corrected;
    last_time_s_ = time_s;
    return jump;
  }

 private:
  static constexpr double kMinIntervalS = 0.1;
  static constexpr double kMinJumpM = 1.0;
  const double max_speed_mps_;
  Pose2 offset_;
  std::optional<Pose2> last_;
  double last_time_s_ = 0.0;
};

// What a parsed line added to the log.
enum class Added { kNothing, kScan, kOdometry, kImu };

// Reads every line of `path` into *log (messages, counts, skipped lines with their
// warnings, odometry jumps), calling `after` with what each parsed line added; `after` may
// take the message out of the log (a stream keeps none), and stops the reading by
// returning false. Errors: the file cannot be read,
// is empty, holds no message, or (strict) has a bad line.
template <typename After>
Status ParseLines(const std::string& path, const CarmenReaderOptions& options, SensorLog* log,
                  After&& after) {
  std::unique_ptr<LineReader> reader;
  Status status = LineReader::Open(path, &reader);
  if (!status.ok()) return status;

  std::string_view line;
  Tokens tokens;
  tokens.reserve(512);
  std::string why;
  int lines = 0;
  bool any_message = false;
  OdometryJumpFilter jumps(options.max_odometry_speed_mps);
  // Re-bases the pose of the message just read, if it carries one, and warns of a jump.
  const auto check_jump = [&](Pose2* pose, double time_s) {
    const double jump = jumps.Apply(time_s, pose);
    if (jump <= 0.0) return;
    ++log->odometry_jumps;
    if (static_cast<int>(log->jump_warnings.size()) < options.max_kept_warnings) {
      char text[160];
      std::snprintf(text, sizeof(text),
                    "odometry jumps %.6g m, faster than %.6g m/s: taken as no motion", jump,
                    options.max_odometry_speed_mps);
      log->jump_warnings.push_back(path + ":" + std::to_string(reader->line_number()) + ": " +
                                   text);
    }
  };
  while (reader->Next(&line)) {
    ++lines;
    Tokenize(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string_view type = tokens[0];
    if (kIgnoredMessages.count(type) > 0) {
      ++log->message_counts[std::string(type)];
      continue;
    }
    LineParser parser(tokens, log);
    const std::size_t odometry_before = log->odometry.size(), scans_before = log->scans.size(),
                      imu_before = log->imu.size();
    if (parser.Parse(&why)) {
      ++log->message_counts[std::string(type)];
      Added added = Added::kNothing;
      if (log->odometry.size() > odometry_before) {
        check_jump(&log->odometry.back().pose, log->odometry.back().time_s);
        added = Added::kOdometry;
      } else if (log->scans.size() > scans_before) {
        if (log->scans.back().odom_pose)
          check_jump(&*log->scans.back().odom_pose, log->scans.back().time_s);
        added = Added::kScan;
      } else if (log->imu.size() > imu_before) {
        added = Added::kImu;
      }
      any_message = any_message || added != Added::kNothing;
      if (!after(added)) return Status::Ok();
      continue;
    }
    const std::string message =
        path + ":" + std::to_string(reader->line_number()) + ": " + PrintableText(why);
    if (options.strict) return Status::InvalidInput(message);
    ++log->skipped_lines;
    if (static_cast<int>(log->warnings.size()) < options.max_kept_warnings)
      log->warnings.push_back(message + " (line skipped)");
  }
  if (!reader->status().ok()) return reader->status();
  if (lines == 0) return Status::InvalidInput(path + ": empty file");
  if (!any_message) {
    std::string reason = path + ": no CARMEN messages read";
    if (!log->warnings.empty()) reason += "; first problem: " + log->warnings.front();
    return Status::InvalidInput(reason);
  }
  return Status::Ok();
}

}  // namespace

Status ReadCarmenLog(const std::string& path, const CarmenReaderOptions& options, SensorLog* log) {
  *log = SensorLog();
  if (Status s = ParseLines(path, options, log, [](Added) { return true; }); !s.ok()) return s;

  ResolveLegacyLaserParameters(log);
  const auto by_time = [](const auto& a, const auto& b) { return a.time_s < b.time_s; };
  const auto count_backwards = [](const auto& messages) {
    int count = 0;
    for (std::size_t i = 1; i < messages.size(); ++i)
      count += messages[i].time_s < messages[i - 1].time_s;
    return count;
  };
  log->reordered_messages =
      count_backwards(log->scans) + count_backwards(log->odometry) + count_backwards(log->imu);
  std::stable_sort(log->scans.begin(), log->scans.end(), by_time);
  std::stable_sort(log->odometry.begin(), log->odometry.end(), by_time);
  std::stable_sort(log->imu.begin(), log->imu.end(), by_time);
  if (log->odometry.empty()) {
    for (const LaserScan& scan : log->scans)
      if (scan.sensor_id == 0 && scan.odom_pose)
        log->odometry.push_back({scan.time_s, *scan.odom_pose, 0.0, 0.0});
    log->odometry_from_scans = !log->odometry.empty();
  }
  log->BuildEventStream();
  return Status::Ok();
}

Status ScanCarmenLog(const std::string& path, const CarmenReaderOptions& options,
                     const CarmenVisitor& visit, SensorLog* summary) {
  // Pass 1: the PARAM lines and each legacy laser's largest reading; nothing kept.
  SensorLog first;
  double largest[2] = {0.0, 0.0};
  const auto drop = [](SensorLog* log, Added added) {
    if (added == Added::kScan) log->scans.pop_back();
    if (added == Added::kOdometry) log->odometry.pop_back();
    if (added == Added::kImu) log->imu.pop_back();
  };
  if (Status s = ParseLines(path, options, &first,
                            [&](Added added) {
                              if (added == Added::kScan)
                                NoteLargestReading(first.scans.back(), largest);
                              drop(&first, added);
                              return true;
                            });
      !s.ok())
    return s;
  const LegacyLasers lasers = ResolveLegacyLasers(first, largest);

  // Pass 2: each message completed and handed on, then dropped.
  *summary = SensorLog();
  double last_s[3] = {-std::numeric_limits<double>::infinity(),
                      -std::numeric_limits<double>::infinity(),
                      -std::numeric_limits<double>::infinity()};
  const auto stamp = [&](int kind, double time_s) {
    summary->reordered_messages += time_s < last_s[kind];
    last_s[kind] = time_s;
  };
  return ParseLines(path, options, summary, [&](Added added) {
    if (added == Added::kScan) {
      LaserScan& scan = summary->scans.back();
      ApplyLegacyLasers(lasers, &scan);
      stamp(0, scan.time_s);
      if (visit.scan) visit.scan(scan);
    } else if (added == Added::kOdometry) {
      stamp(1, summary->odometry.back().time_s);
      if (visit.odometry) visit.odometry(summary->odometry.back());
    } else if (added == Added::kImu) {
      stamp(2, summary->imu.back().time_s);
      if (visit.imu) visit.imu(summary->imu.back());
    }
    drop(summary, added);
    return true;
  });
}

Status CarmenLogStream::Open(const std::string& path, const CarmenReaderOptions& options,
                             std::unique_ptr<CarmenLogStream>* stream) {
  std::unique_ptr<CarmenLogStream> opened(new CarmenLogStream(path, options));
  SensorLog& summary = opened->summary_;
  Counts& counts = opened->counts_;
  double largest[2] = {0.0, 0.0};
  double last_s[3];
  std::fill(last_s, last_s + 3, -std::numeric_limits<double>::infinity());
  StampWindow stamps;
  int scans_with_pose = 0;
  // Reordering as ReadCarmenLog counts it (per kind), the window over every message.
  const auto stamp = [&](int kind, double time_s) {
    summary.reordered_messages += time_s < last_s[kind];
    last_s[kind] = time_s;
    stamps.Add(time_s);
  };
  const Status status = ParseLines(path, options, &summary, [&](Added added) {
    if (added == Added::kScan) {
      const LaserScan& scan = summary.scans.back();
      NoteLargestReading(scan, largest);
      stamp(0, scan.time_s);
      counts.front_scans += scan.sensor_id == 0 ? 1 : 0;
      scans_with_pose += scan.sensor_id == 0 && scan.odom_pose ? 1 : 0;
      summary.scans.pop_back();
    } else if (added == Added::kOdometry) {
      stamp(1, summary.odometry.back().time_s);
      ++counts.odometry;
      summary.odometry.pop_back();
    } else if (added == Added::kImu) {
      stamp(2, summary.imu.back().time_s);
      ++counts.imu;
      summary.imu.pop_back();
    }
    return true;
  });
  if (!status.ok()) return status;
  const LegacyLasers lasers = ResolveLegacyLasers(summary, largest);
  for (int sensor = 0; sensor < 2; ++sensor) {
    opened->legacy_range_max_m_[sensor] = lasers.range_max_m[sensor];
    opened->legacy_T_robot_laser_[sensor] = lasers.T_robot_laser[sensor];
  }
  if (counts.odometry == 0 && scans_with_pose > 0) {
    opened->odometry_from_scans_ = summary.odometry_from_scans = true;
    counts.odometry = scans_with_pose;
  }
  opened->window_s_ = stamps.window_s();
  opened->duration_s_ = stamps.duration_s();
  *stream = std::move(opened);
  return Status::Ok();
}

Status CarmenLogStream::Replay(const LogVisitor& visit) const {
  LegacyLasers lasers;
  for (int sensor = 0; sensor < 2; ++sensor) {
    lasers.range_max_m[sensor] = legacy_range_max_m_[sensor];
    lasers.T_robot_laser[sensor] = legacy_T_robot_laser_[sensor];
  }
  MessageReorderer reorderer(window_s_);
  SensorLog scratch;  // the message being read; the counts and warnings Open() kept
  bool go_on = true;
  const Status status = ParseLines(path_, options_, &scratch, [&](Added added) {
    if (added == Added::kScan) {
      LaserScan& scan = scratch.scans.back();
      if (scan.sensor_id == 0) {
        ApplyLegacyLasers(lasers, &scan);
        if (odometry_from_scans_ && scan.odom_pose)
          reorderer.Push(OdometryReading{scan.time_s, *scan.odom_pose, 0.0, 0.0});
        reorderer.Push(std::move(scan));
      }
      scratch.scans.pop_back();
    } else if (added == Added::kOdometry) {
      reorderer.Push(scratch.odometry.back());
      scratch.odometry.pop_back();
    } else if (added == Added::kImu) {
      reorderer.Push(scratch.imu.back());
      scratch.imu.pop_back();
    }
    scratch.warnings.clear();
    scratch.jump_warnings.clear();
    go_on = reorderer.Emit(visit, false);
    return go_on;
  });
  if (!status.ok()) return status;
  if (go_on) reorderer.Emit(visit, true);
  return Status::Ok();
}

}  // namespace hslam
