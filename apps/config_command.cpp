// `hslam config --dump`: the configuration schema with its defaults, or the configuration
// a `--config FILE --set KEY=VALUE ...` combination gives.
#include <iostream>

#include "apps/commands.h"
#include "apps/config.h"

namespace hslam::apps {
namespace {

constexpr const char* kSummary =
    "Prints every configuration key of `hslam map --config` with a one-line description:\n"
    "the defaults, or the result of a configuration file and --set overrides (checked as\n"
    "map checks them). `hslam config --dump > my.yaml` starts a configuration file.";

}  // namespace

int RunConfigCommand(int argc, char** argv) {
  ArgumentParser parser("config", kSummary);
  parser.AddFlag("--dump", "print the configuration as YAML on stdout");
  parser.AddOption("--config", "FILE", "start from this configuration file");
  parser.AddRepeatedOption("--set", "KEY=VALUE", "override one key (e.g. frontend.energy_c=80)");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;
  if (!parser.Has("--dump"))
    return ExitCodeFor(Status::InvalidInput("hslam config: nothing to do; give --dump"));
  HslamConfig config;
  if (Status s = BuildConfig(parser.Get("--config"), parser.GetAll("--set"), &config); !s.ok())
    return ExitCodeFor(Status::InvalidInput("hslam config: " + s.message()));
  std::cout << DumpConfig(config);
  return 0;
}

}  // namespace hslam::apps
