// --config across the commands (apps/config's LoadConfigFile): a folder given as the
// configuration file is bad input, exit 2, one line "is a directory".
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

using testing::RunHslam;
using testing::TemporaryDirectory;

TEST(ConfigOptionTest, AFolderAsConfigurationIsExit2InEveryCommand) {
  TemporaryDirectory dir;
  const std::string log = dir.File("corridor.clf");
  testing::WriteTextFile(log, testing::CorridorLog(20));
  testing::WriteTextFile(dir.File("g.tum"), "10 1 2 0 0 0 0 1\n11 2 2 0 0 0 0 1\n");
  std::filesystem::create_directory(dir.File("configs"));
  const std::string config = " --config " + dir.File("configs");
  for (const std::string& command :
       {"map " + log + " --out " + dir.File("o"), std::string("config --dump"),
        "localize " + log + " --map " + dir.File("m.yaml") + " --global --out " + dir.File("o"),
        "refine " + dir.File("r") + " --log " + log + " --out " + dir.File("o"),
        "compare " + log + " --groundtruth " + dir.File("g.tum") + " --methods psm --out " +
            dir.File("o")}) {
    std::string err;
    EXPECT_EQ(RunHslam(command + config, nullptr, &err), 2) << command << "\n" << err;
    EXPECT_NE(err.find(dir.File("configs") + ": is a directory"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.File("o")));
}

}  // namespace
}  // namespace hslam::apps
