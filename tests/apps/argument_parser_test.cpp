#include "apps/argument_parser.h"

#include <gtest/gtest.h>

#include <vector>

namespace hslam::apps {
namespace {

struct Argv {
  explicit Argv(std::vector<std::string> args) : storage(std::move(args)) {
    for (std::string& s : storage) pointers.push_back(s.data());
  }
  int argc() const { return static_cast<int>(pointers.size()); }
  char** argv() { return pointers.data(); }
  std::vector<std::string> storage;
  std::vector<char*> pointers;
};

ArgumentParser MakeParser() {
  ArgumentParser parser("map", "Builds a map.");
  parser.AddPositional("LOG", "the log");
  parser.AddOption("--out", "DIR", "output folder", std::nullopt, true);
  parser.AddOption("--particles", "N", "particle count", "50");
  parser.AddOption("--gain", "X", "a gain", "0.5");
  parser.AddFlag("--quiet", "less output");
  return parser;
}

TEST(ArgumentParserTest, ParsesPositionalsOptionsFlagsAndDefaults) {
  ArgumentParser parser = MakeParser();
  Argv args({"hslam", "map", "log.clf", "--out", "dir", "--gain=0.25", "--quiet"});
  ASSERT_TRUE(parser.Parse(args.argc(), args.argv(), 2).ok());
  EXPECT_EQ(parser.Positional(0), "log.clf");
  EXPECT_EQ(parser.Get("--out"), "dir");
  EXPECT_TRUE(parser.Has("--quiet"));
  EXPECT_FALSE(parser.Has("--particles"));
  int particles = 0;
  ASSERT_TRUE(parser.GetInt("--particles", &particles).ok());
  EXPECT_EQ(particles, 50);
  double gain = 0.0;
  ASSERT_TRUE(parser.GetDouble("--gain", &gain).ok());
  EXPECT_DOUBLE_EQ(gain, 0.25);
}

TEST(ArgumentParserTest, UsageErrorsAreInvalidInputWithReason) {
  const auto error_of = [](std::vector<std::string> args) {
    ArgumentParser parser = MakeParser();
    Argv argv(std::move(args));
    return parser.Parse(argv.argc(), argv.argv(), 2);
  };
  Status status = error_of({"hslam", "map", "log", "--out", "d", "--bogus"});
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_NE(status.message().find("unknown option '--bogus'"), std::string::npos);
  status = error_of({"hslam", "map", "log"});
  EXPECT_NE(status.message().find("missing --out"), std::string::npos) << status.message();
  status = error_of({"hslam", "map", "--out", "d"});
  EXPECT_NE(status.message().find("missing LOG"), std::string::npos) << status.message();
  status = error_of({"hslam", "map", "log", "--out"});
  EXPECT_NE(status.message().find("needs a value"), std::string::npos) << status.message();
  status = error_of({"hslam", "map", "a", "b", "--out", "d"});
  EXPECT_NE(status.message().find("unexpected argument 'b'"), std::string::npos);
  status = error_of({"hslam", "map", "a", "--out", "d", "--quiet=yes"});
  EXPECT_NE(status.message().find("takes no value"), std::string::npos);
  // An option given twice, and a forgotten value before the next option.
  status = error_of({"hslam", "map", "a", "--out", "x", "--out", "y"});
  EXPECT_NE(status.message().find("--out given twice"), std::string::npos) << status.message();
  status = error_of({"hslam", "map", "a", "--out", "--quiet"});
  EXPECT_NE(status.message().find("--out needs a value"), std::string::npos) << status.message();
}

// "--" ends the options: a log whose name starts with "--" is still a log; and a value
// that looks like an option can be given inline.
TEST(ArgumentParserTest, DoubleDashEndsOptionsAndInlineValuesMayLookLikeOptions) {
  ArgumentParser parser = MakeParser();
  Argv args({"hslam", "map", "--out=--odd", "--quiet", "--", "--log.clf"});
  ASSERT_TRUE(parser.Parse(args.argc(), args.argv(), 2).ok());
  EXPECT_EQ(parser.Positional(0), "--log.clf");
  EXPECT_EQ(parser.Get("--out"), "--odd");
  EXPECT_TRUE(parser.Has("--quiet"));
}

TEST(ArgumentParserTest, RejectsMalformedNumbers) {
  ArgumentParser parser = MakeParser();
  Argv args({"hslam", "map", "log", "--out", "d", "--particles", "12x", "--gain", "nan"});
  ASSERT_TRUE(parser.Parse(args.argc(), args.argv(), 2).ok());
  int particles = 0;
  EXPECT_FALSE(parser.GetInt("--particles", &particles).ok());
  double gain = 0.0;
  EXPECT_FALSE(parser.GetDouble("--gain", &gain).ok());
}

TEST(ArgumentParserTest, HelpListsEveryOptionWithDefaults) {
  ArgumentParser parser = MakeParser();
  Argv args({"hslam", "map", "--help"});
  ASSERT_TRUE(parser.Parse(args.argc(), args.argv(), 2).ok());
  EXPECT_TRUE(parser.help_requested());
  const std::string help = parser.Help();
  for (const char* needle : {"usage: hslam map LOG --out DIR", "--particles N", "(default: 50)",
                             "--quiet", "Builds a map."})
    EXPECT_NE(help.find(needle), std::string::npos) << needle << "\n" << help;
}

TEST(ArgumentParserTest, RepeatedOptionKeepsEveryValueInOrder) {
  ArgumentParser parser = MakeParser();
  parser.AddRepeatedOption("--set", "KEY=VALUE", "override one key");
  Argv args({"hslam", "map", "log", "--out", "d", "--set", "a.b=1", "--set=c=2", "--set", "a.b=3"});
  ASSERT_TRUE(parser.Parse(args.argc(), args.argv(), 2).ok());
  EXPECT_EQ(parser.GetAll("--set"), (std::vector<std::string>{"a.b=1", "c=2", "a.b=3"}));
  EXPECT_EQ(parser.Get("--set"), "a.b=3");
  EXPECT_TRUE(parser.GetAll("--particles").empty());
  EXPECT_NE(parser.Help().find("[--set KEY=VALUE ...]"), std::string::npos) << parser.Help();

  ArgumentParser unused = MakeParser();
  unused.AddRepeatedOption("--set", "KEY=VALUE", "override one key");
  Argv plain({"hslam", "map", "log", "--out", "d"});
  ASSERT_TRUE(unused.Parse(plain.argc(), plain.argv(), 2).ok());
  EXPECT_FALSE(unused.Has("--set"));
  EXPECT_TRUE(unused.GetAll("--set").empty());
}

}  // namespace
}  // namespace hslam::apps
