#include <cstdio>
#include <iostream>

#include "apps/commands.h"

namespace hslam::apps {

void WriteReportHeader(const ReportHeader& header, JsonWriter* json) {
  json->Key("hslam_version").Value(kHslamVersion);
  json->Key("log").Value(header.log_path);
  if (!header.map_path.empty()) json->Key("map").Value(header.map_path);
  json->Key("method").Value(header.method);
  if (!header.mode.empty()) json->Key("mode").Value(header.mode);
  json->Key("motion").Value(header.motion);
  json->Key("seed").Value(static_cast<long long>(header.seed));
  if (!header.config_path.empty()) json->Key("config").Value(header.config_path);
  if (!header.config_overrides.empty()) {
    json->Key("config_overrides").BeginArray();
    for (const std::string& assignment : header.config_overrides) json->Value(assignment);
    json->EndArray();
  }
}

void AddConfigurationOptions(const std::string& example, ArgumentParser* parser) {
  parser->AddOption("--config", "FILE", "configuration file (YAML; see hslam config --dump)");
  parser->AddRepeatedOption("--set", "KEY=VALUE",
                            "override one configuration key (e.g. " + example + ")");
}

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

int NothingWritten(const std::string& prefix, const InterruptFlag& interrupt,
                   const std::string& dir) {
  std::cerr << prefix << ": interrupted before any scan was placed; nothing written to " << dir
            << "\n";
  return interrupt.exit_code();
}

int ExitCodeFor(const Status& status) {
  if (status.ok()) return 0;
  std::cerr << status.message() << "\n";
  return status.code() == Status::Code::kInvalidInput ? 2 : 1;
}

namespace {

// Warns (unless quiet) of what reading the log found: skipped lines, odometry jumps,
// reordered time stamps (a stream's summary).
void WarnOfReading(const std::string& path, const SensorLog& log, bool quiet) {
  if (log.skipped_lines > 0 && !quiet) {
    for (const std::string& warning : log.warnings) std::cerr << "warning: " << warning << "\n";
    const std::size_t unshown = static_cast<std::size_t>(log.skipped_lines) - log.warnings.size();
    if (unshown > 0)
      std::cerr << "warning: ... and " << unshown << " more (skipped_lines in report.json)\n";
    std::cerr << "warning: " << log.skipped_lines << " bad lines skipped in " << path << "\n";
  }
  if (log.odometry_jumps > 0 && !quiet) {
    for (const std::string& warning : log.jump_warnings)
      std::cerr << "warning: " << warning << "\n";
    std::cerr << "warning: " << log.odometry_jumps << " odometry jumps taken as no motion in "
              << path << "\n";
  }
  if (log.reordered_messages > 0 && !quiet)
    std::cerr << "warning: " << log.reordered_messages
              << " messages with time stamps going backwards were put in time order in " << path
              << "\n";
}

Status NoFrontLaser(const std::string& path) {
  return Status::InvalidInput(path + ": no laser scans (front laser) in log");
}

}  // namespace

Status OpenLogForMapping(const std::string& path, const CarmenReaderOptions& options, bool quiet,
                         std::unique_ptr<RecordedLog>* log) {
  std::unique_ptr<CarmenLogStream> stream;
  if (Status s = CarmenLogStream::Open(path, options, &stream); !s.ok()) return s;
  *log = std::move(stream);
  WarnOfReading(path, (*log)->summary(), quiet);
  return (*log)->counts().front_scans == 0 ? NoFrontLaser(path) : Status::Ok();
}

int ParseOrExit(ArgumentParser& parser, int argc, char** argv) {
  const Status status = parser.Parse(argc, argv, 2);
  if (!status.ok()) return ExitCodeFor(status);
  if (parser.help_requested()) {
    std::cout << parser.Help();
    return 0;
  }
  return -1;
}

}  // namespace hslam::apps
