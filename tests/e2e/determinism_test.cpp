// Same log, seed and options: byte-identical outputs, run after run and whatever the
// filter's thread count (the particle loop's threads; every random draw is per particle
// and every sum is taken in index order). report.json differs by its timings only.
#include <gtest/gtest.h>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

TEST(DeterminismTest, SameSeedSameOutputsWithOneOrTwoThreads) {
  TemporaryDirectory dir;
  ASSERT_EQ(RunHslam("simulate --world office --seed 2 --out " + dir.File("sim")), 0);
  const std::string map =
      "map " + dir.File("sim/log.clf") + " --method hybrid --particles 20 --seed 7 --quiet --out ";
  ASSERT_EQ(RunHslam(map + dir.File("a") + " --threads 1"), 0);
  ASSERT_EQ(RunHslam(map + dir.File("b") + " --threads 1"), 0);
  ASSERT_EQ(RunHslam(map + dir.File("c") + " --threads 2"), 0);
  for (const char* file :
       {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "graph.g2o", "keyframes.tum"}) {
    const std::string a = ReadTextFile(dir.File("a/") + file);
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, ReadTextFile(dir.File("b/") + file)) << file << " differs between runs";
    EXPECT_EQ(a, ReadTextFile(dir.File("c/") + file)) << file << " differs with 2 threads";
  }
  // Another seed samples other particles: the trajectory changes.
  ASSERT_EQ(RunHslam("map " + dir.File("sim/log.clf") +
                     " --method hybrid --particles 20 --seed 8 --quiet --out " + dir.File("d")),
            0);
  EXPECT_NE(ReadTextFile(dir.File("a/trajectory.tum")), ReadTextFile(dir.File("d/trajectory.tum")));
}

}  // namespace
}  // namespace hslam
