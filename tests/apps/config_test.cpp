#include "apps/config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

using testing::TemporaryDirectory;

// Writes `text` to DIR/name and loads it onto *config.
Status LoadText(const TemporaryDirectory& dir, const std::string& text, HslamConfig* config,
                const std::string& name = "config.yaml") {
  testing::WriteTextFile(dir.File(name), text);
  return LoadConfigFile(dir.File(name), config);
}

bool Contains(const std::string& text, const std::string& needle) {
  return text.find(needle) != std::string::npos;
}

// The values of the dump, in key order ("key: value" lines; comments and section headers
// left out).
std::vector<std::string> DumpedValues(const std::string& dump) {
  std::vector<std::string> values;
  std::istringstream lines(dump);
  for (std::string line; std::getline(lines, line);) {
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    const size_t colon = line.find(": ");
    if (colon != std::string::npos) values.push_back(line.substr(colon + 2));
  }
  return values;
}

// A value different from `value` of the same kind (number, integer, boolean or enum) that
// ApplyOverride accepts for `key`.
std::string OtherValue(const std::string& key, const std::string& value) {
  if (value == "true") return "false";
  if (value == "false") return "true";
  if (value.find_first_not_of("-0123456789") == std::string::npos)
    return std::to_string(std::stoll(value) + 1);
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (*end == '\0') return std::to_string(number + 1.0);
  for (const char* name :
       {"laser", "likelihood-field", "per-particle", "scalar", "filter", "huber"}) {
    HslamConfig config;
    if (ApplyOverride(key + "=" + name, &config).ok()) return name;
  }
  return "?";
}

TEST(ConfigTest, DumpLoadsBackToTheDefaults) {
  TemporaryDirectory dir;
  const HslamConfig defaults;
  HslamConfig loaded;
  loaded.frontend.energy_c = 7.0;
  loaded.laser_odometry.psm.median_window = 9;
  loaded.frontend.fusion.mode = frontend::FusedPredictionMode::kScalar;
  loaded.localization.likelihood.beam_stride = 1;
  loaded.reader.strict = true;
  ASSERT_TRUE(LoadText(dir, DumpConfig(defaults), &loaded).ok());
  EXPECT_EQ(DumpConfig(loaded), DumpConfig(defaults));
  EXPECT_EQ(loaded.frontend.energy_c, defaults.frontend.energy_c);
  EXPECT_EQ(loaded.laser_odometry.psm.median_window, 5);
  EXPECT_EQ(loaded.laser_odometry.psm.search_window_rad,
            defaults.laser_odometry.psm.search_window_rad);
  EXPECT_EQ(loaded.frontend.fusion.mode, frontend::FusedPredictionMode::kPerDirection);
  EXPECT_EQ(loaded.localization.likelihood.beam_stride,
            defaults.localization.likelihood.beam_stride);
  EXPECT_FALSE(loaded.reader.strict);
}

// Each key changes its own value and nothing else: no key is bound to another's field,
// and none is missing from the dump.
TEST(ConfigTest, EveryKeyIsItsOwnField) {
  const std::vector<std::string> keys = ConfigKeys();
  EXPECT_GT(keys.size(), 140u);
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  const std::string default_dump = DumpConfig(HslamConfig());
  const std::vector<std::string> defaults = DumpedValues(default_dump);
  ASSERT_EQ(defaults.size(), keys.size()) << default_dump;
  for (size_t i = 0; i < keys.size(); ++i) {
    HslamConfig config;
    const std::string other = OtherValue(keys[i], defaults[i]);
    ASSERT_TRUE(ApplyOverride(keys[i] + "=" + other, &config).ok()) << keys[i] << "=" << other;
    const std::vector<std::string> changed = DumpedValues(DumpConfig(config));
    ASSERT_EQ(changed.size(), keys.size());
    for (size_t j = 0; j < keys.size(); ++j) {
      if (j == i)
        EXPECT_NE(changed[j], defaults[j]) << keys[i];
      else
        EXPECT_EQ(changed[j], defaults[j]) << keys[i] << " changed " << keys[j];
    }
  }
}

TEST(ConfigTest, FileSetsOnlyTheKeysItNames) {
  TemporaryDirectory dir;
  HslamConfig config;
  ASSERT_TRUE(LoadText(dir,
                       "# a comment\n"
                       "frontend:\n"
                       "  energy_c: 80\n"
                       "  particles:\n"
                       "    count: 7\n"
                       "  motion: imu-psm\n"
                       "  fusion: {mode: scalar}\n"
                       "  refine: false\n"
                       "psm:\n"
                       "  max_range_m: 8.5\n"
                       "grid:\n"
                       "  resolution_m: 0.1\n"
                       "localization:\n"
                       "  global_likelihood:\n"
                       "    sigma_hit_m: 0.3\n"
                       "reader:\n",
                       &config)
                  .ok());
  EXPECT_EQ(config.frontend.energy_c, 80.0);
  EXPECT_EQ(config.frontend.particles.count, 7);
  EXPECT_EQ(config.frontend.motion, frontend::MotionSource::kImuPsm);
  EXPECT_EQ(config.frontend.fusion.mode, frontend::FusedPredictionMode::kScalar);
  EXPECT_FALSE(config.frontend.refine);
  EXPECT_EQ(config.laser_odometry.psm.max_range_m, 8.5);
  EXPECT_EQ(config.grid.resolution_m, 0.1);
  EXPECT_EQ(config.FilterOptions().grid.resolution_m, 0.1);
  EXPECT_EQ(config.localization.global_likelihood.sigma_hit_m, 0.3);
  // Untouched keys keep their defaults.
  const HslamConfig defaults;
  EXPECT_EQ(config.frontend.energy_k_t, defaults.frontend.energy_k_t);
  EXPECT_EQ(config.laser_odometry.psm.min_range_m, defaults.laser_odometry.psm.min_range_m);
  EXPECT_EQ(config.localization.likelihood.sigma_hit_m,
            defaults.localization.likelihood.sigma_hit_m);

  HslamConfig empty;
  ASSERT_TRUE(LoadText(dir, "", &empty, "empty.yaml").ok());
  EXPECT_EQ(DumpConfig(empty), DumpConfig(defaults));
}

TEST(ConfigTest, UnknownKeyNamesTheKeyAndLine) {
  TemporaryDirectory dir;
  HslamConfig config;
  Status status = LoadText(dir, "frontend:\n  energy_c: 80\n  particles:\n    cuont: 7\n", &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_TRUE(Contains(status.message(), dir.File("config.yaml") + ":4:5: unknown key "
                                                                   "'frontend.particles.cuont'"))
      << status.message();
  status = LoadText(dir, "psm:\n  max_range_m: 8\nfrontnd:\n  energy_c: 80\n", &config);
  EXPECT_TRUE(Contains(status.message(), ":3:1: unknown key 'frontnd'")) << status.message();
  // laser_odometry.psm is the psm section, not a nested one.
  status = LoadText(dir, "laser_odometry:\n  psm:\n    max_range_m: 8\n", &config);
  EXPECT_TRUE(Contains(status.message(), ":2:3: unknown key 'laser_odometry.psm'"))
      << status.message();
  status = LoadText(dir, "grid:\n  resolution_m: 0.1\n  resolution_m: 0.2\n", &config);
  EXPECT_TRUE(Contains(status.message(), ":3:3: duplicate key 'grid.resolution_m'"))
      << status.message();
}

TEST(ConfigTest, WrongTypeNamesTheKeyAndLine) {
  TemporaryDirectory dir;
  HslamConfig config;
  const auto error_of = [&](const std::string& text) {
    return LoadText(dir, text, &config).message();
  };
  EXPECT_TRUE(Contains(error_of("frontend:\n  energy_c: eighty\n"),
                       ":2:13: frontend.energy_c: expects a number, got 'eighty'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  particles:\n    count: 7.5\n"),
                       ":3:12: frontend.particles.count: expects an integer, got '7.5'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  seed: -3\n"),
                       "frontend.seed: expects a non-negative integer, got '-3'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  refine: yes\n"),
                       ":2:11: frontend.refine: expects true or false, got 'yes'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  map_mode: sparse\n"),
                       "frontend.map_mode: expects one of weighted|per-particle, got 'sparse'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  energy_c: [1, 2]\n"),
                       ":2:13: frontend.energy_c: expects a number, got a list"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  energy_c:\n"),
                       ":2:3: frontend.energy_c: expects a number, got nothing"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  energy_c: .inf\n"), "expects a number"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  particles: 7\n"),
                       ":2:14: 'frontend.particles' must be a mapping of keys, got '7'"));
  EXPECT_TRUE(Contains(error_of("- a\n- b\n"), ":1:1: the configuration must be a mapping"));
}

// Keys, values and yaml-cpp's own messages echo the file: their line breaks and other
// control characters are escaped, so every error stays one line (fuzz/config_fuzzer).
TEST(ConfigTest, ErrorsEchoingTheInputStayOneLine) {
  TemporaryDirectory dir;
  HslamConfig config;
  const auto error_of = [&](const std::string& text) {
    const Status status = LoadText(dir, text, &config);
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
    EXPECT_EQ(status.message().find_first_of("\n\r"), std::string::npos) << status.message();
    return status.message();
  };
  // The fuzzer's finding: yaml-cpp's "unknown escape character" message ended in a newline.
  const char finding[] =
      "fronten\xff\0\n  particles:\n\x01   cuont\0\0\0\0\0\0\0\x1e\x11: \xff\0"
      "8\n";
  EXPECT_TRUE(Contains(error_of(std::string(finding, sizeof(finding) - 1)), "YAML syntax error"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  energy_c: \"eighty\\nnine\"\n"),
                       ":2:13: frontend.energy_c: expects a number, got 'eighty\\nnine'"));
  EXPECT_TRUE(Contains(error_of("\"fron\\r\\n\\ttend\": 1\n"), "unknown key 'fron\\r\\n\\ttend'"));
  EXPECT_TRUE(Contains(error_of("frontend:\n  particles: \"7\\e[2J\"\n"),
                       "'frontend.particles' must be a mapping of keys, got '7\\x1b[2J'"));
  EXPECT_EQ(ApplyOverride("frontend.energy_c=a\nb", &config).message(),
            "--set frontend.energy_c=a\\nb: expects a number, got 'a\\nb'");
}

TEST(ConfigTest, BadFilesAndInvalidValuesAreInvalidInput) {
  TemporaryDirectory dir;
  HslamConfig config;
  Status status = LoadText(dir, "frontend:\n  energy_c: -1\n", &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_TRUE(Contains(status.message(), dir.File("config.yaml") + ": frontend: energy_c"))
      << status.message();
  status = LoadText(dir, "psm:\n  median_window: 4\n", &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput) << status.message();
  status = LoadText(dir, "frontend: [1, 2\n", &config);
  EXPECT_TRUE(Contains(status.message(), "YAML syntax error")) << status.message();
  status = LoadConfigFile(dir.File("missing.yaml"), &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_TRUE(Contains(status.message(), "missing.yaml")) << status.message();
  // A second document would be ignored without a word; a lone one (and an empty file) loads.
  status = LoadText(dir, "frontend:\n  energy_c: 50\n---\nfrontend:\n  energy_c: 70\n", &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_TRUE(Contains(status.message(), "holds more than one YAML document")) << status.message();
  // yaml-cpp 0.7's LoadAll never returns on this input (found by the config fuzzer); the
  // document count must not hang on it.
  status = LoadText(dir,
                    std::string("{psm: {max_range_m: 8.5, mi\xff\xff\xff\xff\xff\xff\xff\xffm: "
                                "0.05}, grfrontend.energy_c: 0.025},\x0a reader: "
                                "{max_kept_warnings: 0}, frontend: {vion_m: 0.025}\x0a",
                                133),
                    &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput) << status.message();
  HslamConfig fresh;
  const Status one = LoadText(dir, "---\nfrontend:\n  energy_c: 50\n", &fresh);
  EXPECT_TRUE(one.ok()) << one.message();
  EXPECT_EQ(fresh.frontend.energy_c, 50.0);
  const Status empty = LoadText(dir, "", &fresh);
  EXPECT_TRUE(empty.ok()) << empty.message();
}

TEST(ConfigTest, OverridesParseNestedKeysAndRejectBadOnes) {
  HslamConfig config;
  ASSERT_TRUE(ApplyOverride("frontend.energy_c=80", &config).ok());
  ASSERT_TRUE(ApplyOverride("frontend.particles.count = 7", &config).ok());
  ASSERT_TRUE(ApplyOverride("frontend.fusion.mode=scalar", &config).ok());
  ASSERT_TRUE(ApplyOverride("localization.motion.alpha1=1e-3", &config).ok());
  ASSERT_TRUE(ApplyOverride("reader.strict=true", &config).ok());
  EXPECT_EQ(config.frontend.energy_c, 80.0);
  EXPECT_EQ(config.frontend.particles.count, 7);
  EXPECT_EQ(config.frontend.fusion.mode, frontend::FusedPredictionMode::kScalar);
  EXPECT_EQ(config.localization.motion.alpha1, 1e-3);
  EXPECT_TRUE(config.reader.strict);

  const std::string before = DumpConfig(config);
  const auto error_of = [&](const std::string& assignment) {
    const Status status = ApplyOverride(assignment, &config);
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput) << assignment;
    return status.message();
  };
  EXPECT_EQ(error_of("frontend.energy_cc=80"),
            "--set frontend.energy_cc=80: unknown key 'frontend.energy_cc' (hslam config --dump "
            "lists every key)");
  EXPECT_EQ(error_of("frontend.energy_c=abc"),
            "--set frontend.energy_c=abc: expects a number, got 'abc'");
  EXPECT_EQ(error_of("frontend.particles.count=many"),
            "--set frontend.particles.count=many: expects an integer, got 'many'");
  EXPECT_EQ(error_of("frontend.particles=7"),
            "--set frontend.particles=7: 'frontend.particles' is a section, not a key");
  EXPECT_EQ(error_of("frontend.energy_c"), "--set expects KEY=VALUE, got 'frontend.energy_c'");
  EXPECT_TRUE(Contains(error_of("frontend.energy_c="), "got ''"));
  EXPECT_EQ(DumpConfig(config), before);  // failed overrides change nothing
}

TEST(ConfigTest, BuildConfigLayersFileThenOverridesThenValidates) {
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("c.yaml"), "frontend:\n  energy_c: 80\n  energy_k_t: 2\n");
  HslamConfig config;
  ASSERT_TRUE(BuildConfig(dir.File("c.yaml"), {"frontend.energy_c=60"}, &config).ok());
  EXPECT_EQ(config.frontend.energy_c, 60.0);
  EXPECT_EQ(config.frontend.energy_k_t, 2.0);
  const Status status = BuildConfig("", {"frontend.particles.count=0"}, &config);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_TRUE(Contains(status.message(), "--set: frontend: particles")) << status.message();
}

// The shipped default file is what `hslam config --dump` prints (regenerate it with
// `hslam config --dump > data/config/default.yaml` after changing an option).
TEST(ConfigTest, ShippedDefaultIsTheDumpOfTheDefaults) {
  const std::string path = std::string(HSLAM_SOURCE_DIR) + "/data/config/default.yaml";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_EQ(testing::ReadTextFile(path), DumpConfig(HslamConfig()));
  HslamConfig loaded;
  loaded.frontend.particles.count = 3;
  ASSERT_TRUE(LoadConfigFile(path, &loaded).ok());
  EXPECT_EQ(DumpConfig(loaded), DumpConfig(HslamConfig()));
}

// Cartographer's configuration-files test: every shipped file loads and validates.
TEST(ConfigTest, EveryShippedConfigurationLoads) {
  const std::string folder = std::string(HSLAM_SOURCE_DIR) + "/data/config";
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(folder)) {
    const std::string extension = entry.path().extension().string();
    if (extension != ".yaml" && extension != ".yml") continue;
    HslamConfig config;
    const Status status = LoadConfigFile(entry.path().string(), &config);
    EXPECT_TRUE(status.ok()) << status.message();
    ++files;
  }
  EXPECT_GE(files, 1);
}

}  // namespace
}  // namespace hslam::apps
