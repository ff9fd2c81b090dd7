// Bad input through the command line: a one-line reason naming the file (and line), exit
// code 2, never a crash; skipped lines are counted warnings unless --strict.
#include <bzlib.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::RunHslam;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

std::string GoodLines(int count) {
  std::string text;
  for (int i = 0; i < count; ++i) {
    const std::string t = std::to_string(100.0 + 0.2 * i);
    const std::string x = std::to_string(0.05 * i);
    text += "ODOM " + x + " 0 0 0.25 0 0 " + t + " h " + t + "\n";
    text += "FLASER 180";
    for (int b = 0; b < 180; ++b) text += b % 2 ? " 2.50" : " 3.00";
    text += " " + x + " 0 0 " + x + " 0 0 " + t + " h " + t + "\n";
  }
  return text;
}

int CountLines(const std::string& text) {
  int lines = 0;
  for (const char c : text) lines += c == '\n';
  return lines;
}

// Exit code 2 and exactly one line on stderr that contains `needle`.
void ExpectOneLineError(const std::string& command, const std::string& needle) {
  std::string out, err;
  EXPECT_EQ(RunHslam(command, &out, &err), 2) << command << "\n" << err;
  EXPECT_EQ(CountLines(err), 1) << err;
  EXPECT_NE(err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << err;
}

TEST(BadInputTest, FileLevelProblemsAreOneLineErrors) {
  TemporaryDirectory dir;
  for (const char* command : {"info", "map"}) {
    const std::string suffix = std::string(command) == "map" ? " --out " + dir.File("o") : "";
    ExpectOneLineError(std::string(command) + " " + dir.File("missing.clf") + suffix,
                       "missing.clf: no such file");
    ExpectOneLineError(std::string(command) + " " + dir.path() + suffix, "is a directory");
    WriteTextFile(dir.File("empty.clf"), "");
    ExpectOneLineError(std::string(command) + " " + dir.File("empty.clf") + suffix,
                       "empty.clf: empty file");
  }
}

TEST(BadInputTest, CorruptBzip2IsAnError) {
  TemporaryDirectory dir;
  std::string text = GoodLines(50);
  std::string compressed(text.size() + 1024, '\0');
  unsigned int size = compressed.size();
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(compressed.data(), &size, text.data(), text.size(), 9, 0, 0),
            BZ_OK);
  compressed.resize(size);
  for (size_t i = 60; i < compressed.size(); i += 13) compressed[i] ^= 0x33;
  WriteTextFile(dir.File("log.clf.bz2"), compressed);
  ExpectOneLineError("info " + dir.File("log.clf.bz2"), "bzip2");
  ExpectOneLineError("map " + dir.File("log.clf.bz2") + " --out " + dir.File("o"), "bzip2");
}

TEST(BadInputTest, BadLinesAreCountedAndStrictModeStopsAtTheFirst) {
  TemporaryDirectory dir;
  std::string text = GoodLines(10);
  text += "FLASER 180 1.0 2.0 3.0\n";                   // truncated
  text += "ODOM 1 x 0 0 0 0 200 h 200\n";               // non-numeric
  text += "FLASER 3 1 2 3 4 0 0 0 0 0 0 201 h 201\n";   // count disagrees
  text += "FLASER 3 nan -1 0 0 0 0 0 0 0 202 h 202\n";  // invalid beams: kept
  text += "BOGUS 1 2 3\n";                              // unknown type
  text += GoodLines(3);
  WriteTextFile(dir.File("bad.clf"), text);
  const int first_bad_line = CountLines(GoodLines(10)) + 1;

  std::string out, err;
  ASSERT_EQ(RunHslam("info " + dir.File("bad.clf"), &out, &err), 0) << err;
  EXPECT_NE(out.find("skipped lines: 4"), std::string::npos) << out;
  EXPECT_NE(err.find("bad.clf:" + std::to_string(first_bad_line) + ":"), std::string::npos) << err;
  EXPECT_NE(err.find("unknown message type 'BOGUS'"), std::string::npos) << err;
  EXPECT_NE(out.find("FLASER 14"), std::string::npos) << out;

  ExpectOneLineError("info --strict " + dir.File("bad.clf"),
                     "bad.clf:" + std::to_string(first_bad_line) + ":");
}

// Past the first 20, the bad lines are counted, not listed: one "... and N more" line.
TEST(BadInputTest, ManyBadLinesAreListedTwentyAndCountedBeyond) {
  TemporaryDirectory dir;
  std::string text = GoodLines(10);
  for (int i = 0; i < 35; ++i) text += "BOGUS " + std::to_string(i) + "\n";
  text += GoodLines(3);
  WriteTextFile(dir.File("many.clf"), text);
  std::string out, err;
  ASSERT_EQ(RunHslam("info " + dir.File("many.clf"), &out, &err), 0) << err;
  EXPECT_NE(out.find("skipped lines: 35"), std::string::npos) << out;
  EXPECT_EQ(CountLines(err), 21) << err;
  EXPECT_NE(err.find("... and 15 more"), std::string::npos) << err;
  ASSERT_EQ(RunHslam("map " + dir.File("many.clf") + " --method odometry --out " + dir.File("o"),
                     &out, &err),
            0)
      << err;
  EXPECT_NE(err.find("... and 15 more (skipped_lines in report.json)"), std::string::npos) << err;
}

// A grid option out of range names its key, its value and the limit it breaks.
TEST(BadInputTest, GridLimitsNameTheKeyAndTheLimit) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("ok.clf"), GoodLines(5));
  const std::string map = "map " + dir.File("ok.clf") + " --out " + dir.File("o") + " ";
  ExpectOneLineError(map + "--resolution 0.001",
                     "grid: max_range_m (30 m) must be > 0 and at most 8192 cells of "
                     "resolution_m (0.001 m): 8.192 m");
  ExpectOneLineError(map + "--set grid.resolution_m=0", "--set: grid: resolution_m must be");
  // A trajectory beyond the grid's extent is refused naming the scan, nothing written:
  // GoodLines moves 5 cm a scan; scan 3, 0.15 m from the first, is the first beyond
  // 60.12 m less twice the 30 m range.
  ExpectOneLineError(map + "--method odometry --set grid.max_extent_m=60.12",
                     "scan 3 (t = 100.600 s) takes the map beyond grid.max_extent_m");
  EXPECT_FALSE(std::filesystem::exists(dir.File("o/map.pgm")));
}

TEST(BadInputTest, UsageErrorsExitTwo) {
  ExpectOneLineError("info", "missing LOG");
  ExpectOneLineError("map somewhere.clf", "missing --out");
  ExpectOneLineError("info a.clf --frobnicate", "unknown option '--frobnicate'");
  std::string err;
  EXPECT_EQ(RunHslam("no-such-command", nullptr, &err), 2);
  EXPECT_NE(err.find("unknown command"), std::string::npos);
  EXPECT_EQ(RunHslam("", nullptr, nullptr), 2);
  std::string out;
  EXPECT_EQ(RunHslam("--help", &out, nullptr), 0);
  EXPECT_NE(out.find("simulate"), std::string::npos);
}

}  // namespace
}  // namespace hslam
