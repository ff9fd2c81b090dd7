#include "mapping/map_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "tests/testing/test_support.h"

namespace hslam::mapping {
namespace {

using ::hslam::testing::ReadTextFile;
using ::hslam::testing::TemporaryDirectory;
using ::hslam::testing::WriteTextFile;

MapImage SampleMap() {
  MapImage map;
  map.image = cv::Mat(37, 53, CV_8UC1);
  std::mt19937 rng(3);
  const std::uint8_t values[] = {0, 254, 205, 100};
  for (int r = 0; r < map.image.rows; ++r)
    for (int c = 0; c < map.image.cols; ++c) map.image.at<std::uint8_t>(r, c) = values[rng() % 4];
  map.resolution_m = 0.025;
  map.origin = Pose2(-12.5, 3.1, 0.1);
  map.occupied_thresh = 0.7;
  map.free_thresh = 0.15;
  return map;
}

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

// A valid map YAML with one line replaced (or removed when `replacement` is empty).
std::string YamlWith(const std::string& key, const std::string& replacement) {
  const std::pair<std::string, std::string> lines[] = {
      {"image", "image: map.pgm"},
      {"resolution", "resolution: 0.05"},
      {"origin", "origin: [-1.0, 2.0, 0]"},
      {"negate", "negate: 0"},
      {"occupied_thresh", "occupied_thresh: 0.65"},
      {"free_thresh", "free_thresh: 0.196"},
  };
  std::string text;
  for (const auto& [name, line] : lines) {
    if (name != key) {
      text += line + "\n";
    } else if (!replacement.empty()) {
      text += replacement + "\n";
    }
  }
  return text;
}

class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cv::Mat image(10, 20, CV_8UC1, cv::Scalar(205));
    ASSERT_TRUE(cv::imwrite(dir_.File("map.pgm"), image));
  }
  // Reads a YAML written with `text` and returns the error (the test fails on success).
  std::string ReadError(const std::string& text, const std::string& name = "map.yaml") {
    WriteTextFile(dir_.File(name), text);
    MapImage map;
    const Status status = ReadMapFiles(dir_.File(name), &map);
    EXPECT_FALSE(status.ok()) << text;
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
    EXPECT_EQ(status.message().find('\n'), std::string::npos) << status.message();
    EXPECT_NE(status.message().find(name), std::string::npos) << status.message();
    return status.message();
  }

  TemporaryDirectory dir_;
};

TEST_F(MapIoTest, RoundTripKeepsImageAndMetadataExactly) {
  const MapImage written = SampleMap();
  const std::string yaml = dir_.File("out/run1.yaml");
  ASSERT_TRUE(WriteMapFiles(yaml, written).ok());
  ASSERT_TRUE(std::filesystem::exists(dir_.File("out/run1.pgm")));
  EXPECT_EQ(ReadTextFile(dir_.File("out/run1.pgm")).substr(0, 2), "P5");  // binary PGM
  const std::string text = ReadTextFile(yaml);
  EXPECT_NE(text.find("image: run1.pgm"), std::string::npos) << text;
  EXPECT_NE(text.find("resolution: 0.025"), std::string::npos) << text;
  EXPECT_NE(text.find("origin: [-12.5, 3.1, 0.1]"), std::string::npos) << text;
  EXPECT_NE(text.find("negate: 0"), std::string::npos) << text;
  EXPECT_NE(text.find("mode: trinary"), std::string::npos) << text;

  MapImage read;
  const Status status = ReadMapFiles(yaml, &read);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(SameImage(read.image, written.image));
  EXPECT_EQ(read.resolution_m, written.resolution_m);
  EXPECT_EQ(read.origin.x, written.origin.x);
  EXPECT_EQ(read.origin.y, written.origin.y);
  EXPECT_EQ(read.origin.yaw, written.origin.yaw);
  EXPECT_EQ(read.occupied_thresh, written.occupied_thresh);
  EXPECT_EQ(read.free_thresh, written.free_thresh);
  EXPECT_EQ(read.negate, written.negate);
  EXPECT_EQ(read.mode, MapMode::kTrinary);
  // No temporary files are left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir_.File("out")))
    ++files;
  EXPECT_EQ(files, 2);
}

TEST_F(MapIoTest, ReadsRosStyleFilesWithRelativeAndAbsoluteImages) {
  std::filesystem::create_directories(dir_.File("maps/sub"));
  cv::Mat image(4, 6, CV_8UC1, cv::Scalar(254));
  image.at<std::uint8_t>(0, 0) = 0;
  ASSERT_TRUE(cv::imwrite(dir_.File("maps/sub/floor.png"), image));
  WriteTextFile(dir_.File("maps/floor.yaml"),
                "image: sub/floor.png\nresolution: 0.1\norigin: [1, -2, 0.0]\n"
                "negate: false\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n"
                "extra_key: ignored\n");
  MapImage map;
  Status status = ReadMapFiles(dir_.File("maps/floor.yaml"), &map);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(SameImage(map.image, image));
  EXPECT_EQ(map.resolution_m, 0.1);
  EXPECT_EQ(map.origin.x, 1.0);
  EXPECT_EQ(map.origin.y, -2.0);
  EXPECT_EQ(map.mode, MapMode::kScale);

  WriteTextFile(
      dir_.File("abs.yaml"),
      YamlWith("image", "image: " + dir_.File("maps/sub/floor.png")) + "negate_unused: 1\n");
  status = ReadMapFiles(dir_.File("abs.yaml"), &map);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(map.image.cols, 6);
}

TEST_F(MapIoTest, MissingFileAndDirectory) {
  MapImage map;
  Status status = ReadMapFiles(dir_.File("nope.yaml"), &map);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("nope.yaml"), std::string::npos);
  EXPECT_NE(status.message().find("no such file"), std::string::npos) << status.message();
  std::filesystem::create_directories(dir_.File("folder.yaml"));
  status = ReadMapFiles(dir_.File("folder.yaml"), &map);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("directory"), std::string::npos) << status.message();
}

TEST_F(MapIoTest, EachMissingKeyIsNamed) {
  ASSERT_TRUE([&] {
    WriteTextFile(dir_.File("ok.yaml"), YamlWith("", ""));
    MapImage map;
    return ReadMapFiles(dir_.File("ok.yaml"), &map).ok();
  }());
  for (const char* key :
       {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh"}) {
    const std::string message = ReadError(YamlWith(key, ""));
    EXPECT_NE(message.find(std::string("missing key '") + key + "'"), std::string::npos) << message;
  }
  EXPECT_NE(ReadError(YamlWith("resolution", "resolution:")).find("missing key 'resolution'"),
            std::string::npos);
}

TEST_F(MapIoTest, BadValuesAreNamed) {
  struct Case {
    std::string key;
    std::string line;
    std::string expected;
  };
  const Case cases[] = {
      {"resolution", "resolution: -0.05", "'resolution' = -0.05"},
      {"resolution", "resolution: 0", "'resolution' = 0"},
      {"resolution", "resolution: 25", "'resolution' = 25"},
      {"resolution", "resolution: 1e-7", "'resolution'"},
      {"resolution", "resolution: abc", "'resolution': expected a finite number, got 'abc'"},
      {"resolution", "resolution: .nan", "'resolution'"},
      {"resolution", "resolution: [1, 2]", "got a list"},
      {"origin", "origin: [1, 2]", "'origin': expected [x, y, yaw]"},
      {"origin", "origin: 3", "'origin'"},
      {"origin", "origin: [1, x, 0]", "'origin' element 1"},
      {"negate", "negate: 2", "'negate'"},
      {"negate", "negate: maybe", "'negate'"},
      {"occupied_thresh", "occupied_thresh: 1.5", "'occupied_thresh' = 1.5"},
      {"free_thresh", "free_thresh: 0.9", "'free_thresh' = 0.9: must be below occupied_thresh"},
      {"image", "image: [a, b]", "'image': expected a file name"},
      {"image", "mode: fancy\nimage: map.pgm", "'mode'"},
  };
  for (const Case& c : cases) {
    const std::string message = ReadError(YamlWith(c.key, c.line));
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.line << " -> " << message;
  }
}

TEST_F(MapIoTest, GarbageIsAnErrorNotACrash) {
  std::string message = ReadError("image: [unclosed\nresolution: {: :\n");
  EXPECT_NE(message.find("YAML"), std::string::npos) << message;
  message = ReadError("- 1\n- 2\n");
  EXPECT_NE(message.find("not a YAML map"), std::string::npos) << message;
  message = ReadError("");
  EXPECT_NE(message.find("not a YAML map"), std::string::npos) << message;
  message = ReadError(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xff", 18));
  EXPECT_FALSE(message.empty());
  ReadError("image: map.pgm\nimage: other.pgm\n");  // duplicate keys, the rest missing
}

// Found by fuzz/map_io_fuzzer: yaml-cpp quotes the character it rejects raw (here, after
// NULs, a newline), and an image name may hold control characters too. Both are shown
// escaped, so the error stays one line.
TEST_F(MapIoTest, ErrorsStayOneLine) {
  std::string message = ReadError(std::string("\0\0\0\0\0\0\0\n\xf8\xf8", 10));
  EXPECT_NE(message.find("map.yaml:2: YAML error: unknown escape character: \\x0a"),
            std::string::npos)
      << message;
  message = ReadError(YamlWith("image", "image: \"missing\\r\\n.pgm\""));
  EXPECT_NE(message.find("missing\\x0d\\x0a.pgm: no such file"), std::string::npos) << message;
  EXPECT_EQ(message.find('\r'), std::string::npos) << message;
}

TEST_F(MapIoTest, ImageProblemsAreNamed) {
  std::string message = ReadError(YamlWith("image", "image: missing.pgm"));
  EXPECT_NE(message.find("missing.pgm"), std::string::npos) << message;
  EXPECT_NE(message.find("no such file"), std::string::npos) << message;

  WriteTextFile(dir_.File("junk.pgm"), "this is not an image at all");
  message = ReadError(YamlWith("image", "image: junk.pgm"));
  EXPECT_NE(message.find("junk.pgm: cannot be decoded"), std::string::npos) << message;

  // A header that claims 50000 × 50000 pixels is refused before anything is allocated.
  WriteTextFile(dir_.File("huge.pgm"), "P5\n# comment\n50000 50000\n255\n\x01\x02");
  message = ReadError(YamlWith("image", "image: huge.pgm"));
  EXPECT_NE(message.find("50000 x 50000"), std::string::npos) << message;

  std::string png_header("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\x00\x01\x00\x00\x00\x00\x00\x10", 24);
  WriteTextFile(dir_.File("wide.png"), png_header + std::string(13, '\0'));
  message = ReadError(YamlWith("image", "image: wide.png"));
  EXPECT_NE(message.find("65536 x 16"), std::string::npos) << message;

  std::filesystem::create_directories(dir_.File("adir.pgm"));
  message = ReadError(YamlWith("image", "image: adir.pgm"));
  EXPECT_NE(message.find("directory"), std::string::npos) << message;
}

// A truncated image gives our one line and nothing else on stderr (OpenCV prints its own
// decoder error there unless it is kept quiet).
TEST_F(MapIoTest, ATruncatedImageIsOurLineAlone) {
  WriteTextFile(dir_.File("cut.pgm"), std::string("P5\n20 10\n255\n") + std::string(50, 'x'));
  ::testing::internal::CaptureStderr();
  const std::string message = ReadError(YamlWith("image", "image: cut.pgm"));
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(message.find("cut.pgm: cannot be decoded"), std::string::npos) << message;
  EXPECT_EQ(printed, "");
}

TEST_F(MapIoTest, WriterRejectsBadMaps) {
  MapImage map = SampleMap();
  map.resolution_m = -1.0;
  EXPECT_FALSE(WriteMapFiles(dir_.File("a.yaml"), map).ok());
  map = SampleMap();
  map.image = cv::Mat();
  EXPECT_FALSE(WriteMapFiles(dir_.File("a.yaml"), map).ok());
  map = SampleMap();
  map.image = cv::Mat(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_FALSE(WriteMapFiles(dir_.File("a.yaml"), map).ok());
  map = SampleMap();
  map.free_thresh = 0.9;
  EXPECT_FALSE(WriteMapFiles(dir_.File("a.yaml"), map).ok());
  EXPECT_FALSE(std::filesystem::exists(dir_.File("a.pgm")));
  EXPECT_FALSE(WriteMapFiles(dir_.File("map.pgm"), SampleMap()).ok());  // would overwrite
  WriteTextFile(dir_.File("file"), "x");
  EXPECT_FALSE(WriteMapFiles(dir_.File("file/map.yaml"), SampleMap()).ok());
}

TEST(TrinaryImageTest, AppliesThresholdsAndNegate) {
  MapImage map;
  map.image = (cv::Mat_<std::uint8_t>(1, 5) << 0, 254, 205, 100, 230);
  cv::Mat trinary = TrinaryImage(map);
  // p = (255 - v) / 255: 1.0, 0.004, 0.196, 0.61, 0.098.
  EXPECT_TRUE(SameImage(trinary, (cv::Mat_<std::uint8_t>(1, 5) << 0, 254, 205, 205, 254)));
  map.negate = true;
  trinary = TrinaryImage(map);
  EXPECT_TRUE(SameImage(trinary, (cv::Mat_<std::uint8_t>(1, 5) << 254, 0, 0, 205, 0)));
  map.negate = false;
  map.mode = MapMode::kRaw;
  map.image = (cv::Mat_<std::uint8_t>(1, 4) << 0, 100, 50, 255);
  trinary = TrinaryImage(map);
  EXPECT_TRUE(SameImage(trinary, (cv::Mat_<std::uint8_t>(1, 4) << 254, 0, 205, 205)));
}

}  // namespace
}  // namespace hslam::mapping
