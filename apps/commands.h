#ifndef HSLAM_APPS_COMMANDS_H_
#define HSLAM_APPS_COMMANDS_H_

#include <memory>
#include <string>
#include <vector>

#include "apps/argument_parser.h"
#include "apps/interrupt.h"
#include "bag/bag_reader_options.h"
#include "core/carmen_reader.h"
#include "core/json_writer.h"
#include "core/log_source.h"
#include "core/resource_usage.h"
#include "core/sensor_data.h"
#include "core/status.h"

namespace hslam::apps {

// Each subcommand parses argv[2..argc) itself and returns the process exit code:
// 0 success, 2 bad input or usage (one-line reason on stderr), 1 internal or I/O failure
// (a full disk), 130 / 143 stopped by SIGINT / SIGTERM (partial outputs, marked so).
int RunInfoCommand(int argc, char** argv);
int RunSimulateCommand(int argc, char** argv);
int RunMapCommand(int argc, char** argv);
int RunEvaluateCommand(int argc, char** argv);
int RunCompareCommand(int argc, char** argv);
int RunLocalizeCommand(int argc, char** argv);
int RunConfigCommand(int argc, char** argv);
int RunRefineCommand(int argc, char** argv);

// Opens a log for a command that maps or localizes, in the format its first bytes name
// (bag/log_format.h), as a stream (each replay reads the file again; the log is never held
// whole): CARMEN with `options` (CarmenLogStream), a ROS 2 bag in MCAP form with
// `bag_options` (bag::BagLogStream). Warns (unless quiet) about skipped lines, odometry
// jumps, reordered time stamps and a truncated bag; fails when it has no front-laser scan,
// and on a ROS 1 bag or rosbag2 folder (not read yet).
Status OpenLogForMapping(const std::string& path, const CarmenReaderOptions& options,
                         const bag::BagReaderOptions& bag_options, bool quiet,
                         std::unique_ptr<RecordedLog>* log);

// The options that choose a bag's topics and frames (--scan-topic, --odom-topic,
// --imu-topic, --base-frame, --odom-frame, --laser-mount): declared on `parser`, then read
// back after parsing (a malformed --laser-mount is a usage error).
void AddBagOptions(ArgumentParser* parser);
constexpr const char* kBagOptions[] = {"--scan-topic", "--odom-topic", "--imu-topic",
                                       "--base-frame", "--odom-frame", "--laser-mount"};
Status GetBagOptions(const ArgumentParser& parser, bag::BagReaderOptions* options);

// A command stopped by a signal before it had anything to write: says so on stderr
// ("PREFIX: interrupted before any scan was placed; nothing written to DIR", DIR as it
// was) and returns the interrupted exit code.
int NothingWritten(const std::string& prefix, const InterruptFlag& interrupt,
                   const std::string& dir);

// The program's version (project(VERSION) in CMakeLists.txt).
constexpr const char* kHslamVersion = HSLAM_VERSION;

// What every report.json opens with, in this order: the version, the log, the map (when
// localizing), the method and mode, the motion, the seed, the --config file and the --set
// assignments (each only when given).
struct ReportHeader {
  std::string log_path;
  std::string map_path;  // "": not written
  std::string method;
  std::string mode;  // "": not written
  std::string motion;
  unsigned long long seed = 0;
  std::string config_path;
  std::vector<std::string> config_overrides;
};
void WriteReportHeader(const ReportHeader& header, JsonWriter* json);
// The run's times in report.json: wall_time_s, real_time_factor (the log's duration over
// the wall time) and ms_per_scan (mean, median, max, the first and the last tenth's means).
void WriteRunTimes(double wall_time_s, double log_duration_s, const TimingSummary& per_scan,
                   JsonWriter* json);

// The --config FILE and repeatable --set KEY=VALUE options of a command that reads the
// configuration; `example` is a key=value shown in the help.
void AddConfigurationOptions(const std::string& example, ArgumentParser* parser);

// A number in its shortest usual form ("0.05", "2691.4").
std::string Num(double value);

// Prints the status' reason on stderr and maps it to an exit code (0, 1 or 2).
int ExitCodeFor(const Status& status);

// Parses the subcommand's arguments. Returns -1 to go on, or the exit code to return now
// (0 after printing --help, 2 after a usage error).
int ParseOrExit(ArgumentParser& parser, int argc, char** argv);

}  // namespace hslam::apps

#endif  // HSLAM_APPS_COMMANDS_H_
