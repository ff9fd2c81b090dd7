// The hslam command line: a thin dispatcher over the subcommands in commands.h.
#include <cstring>
#include <iostream>
#include <string>

#include "apps/commands.h"

namespace {

constexpr const char* kUsage =
    "usage: hslam COMMAND [ARGS]\n"
    "\n"
    "HybridSLAM: 2D laser SLAM (PSM + FastSLAM front end, Ceres pose-graph back end).\n"
    "\n"
    "commands:\n"
    "  info LOG                 counts, duration and sensor parameters of a log (CARMEN, MCAP)\n"
    "  simulate --world W --out DIR\n"
    "                           simulate a robot run in a built-in or image world\n"
    "  map LOG --out DIR        build a trajectory and an occupancy grid map from a log\n"
    "  refine RUN_DIR --log LOG --out DIR\n"
    "                           the back end alone over an earlier hybrid run\n"
    "  evaluate --trajectory T (--relations R | --groundtruth G)\n"
    "                           score a trajectory (relation metric, ATE, RPE)\n"
    "  compare LOG (--relations R | --groundtruth G) --methods LIST --out DIR\n"
    "                           run several methods, tabulate and plot their errors\n"
    "  localize LOG --map MAP.yaml --out DIR (--initial X,Y,THETA | --global)\n"
    "                           Monte Carlo localization in a saved map\n"
    "  config --dump            every configuration key of map --config, with defaults\n"
    "\n"
    "'hslam COMMAND --help' describes each command's options.\n";

}  // namespace

int main(int argc, char** argv) {
  using namespace hslam::apps;
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "--version") {
    std::cout << "hslam " << kHslamVersion << "\n";
    return 0;
  }
  try {
    if (command == "info") return RunInfoCommand(argc, argv);
    if (command == "simulate") return RunSimulateCommand(argc, argv);
    if (command == "map") return RunMapCommand(argc, argv);
    if (command == "refine") return RunRefineCommand(argc, argv);
    if (command == "evaluate") return RunEvaluateCommand(argc, argv);
    if (command == "compare") return RunCompareCommand(argc, argv);
    if (command == "localize") return RunLocalizeCommand(argc, argv);
    if (command == "config") return RunConfigCommand(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "hslam " << command << ": internal error: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "hslam: unknown command '" << command << "'\n" << kUsage;
  return 2;
}
