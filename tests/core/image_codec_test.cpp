// The image codecs, loaded on first use from the module beside the executable.
#include "core/image_codec.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::TemporaryDirectory;

// What EncodeImage writes, ReadImageFile reads back, and OpenCV itself decodes alike.
TEST(ImageCodecTest, EncodesAndReadsBackAPngAndAPgm) {
  TemporaryDirectory dir;
  cv::Mat image(7, 5, CV_8UC1);
  for (int r = 0; r < image.rows; ++r)
    for (int c = 0; c < image.cols; ++c) image.at<unsigned char>(r, c) = (r * 31 + c * 7) % 256;
  for (const std::string extension : {".png", ".pgm"}) {
    SCOPED_TRACE(extension);
    std::vector<unsigned char> bytes;
    ASSERT_TRUE(EncodeImage(extension, image, &bytes).ok());
    const std::string path = dir.File("image" + extension);
    testing::WriteTextFile(path, std::string(bytes.begin(), bytes.end()));
    cv::Mat read;
    ASSERT_TRUE(ReadImageFile(path, cv::IMREAD_GRAYSCALE, &read).ok());
    ASSERT_EQ(read.size(), image.size());
    EXPECT_EQ(cv::countNonZero(read != image), 0);
    EXPECT_EQ(cv::countNonZero(cv::imread(path, cv::IMREAD_GRAYSCALE) != image), 0);
  }
  // Not an image: read, but empty.
  testing::WriteTextFile(dir.File("junk.png"), "not a png");
  cv::Mat junk;
  ASSERT_TRUE(ReadImageFile(dir.File("junk.png"), cv::IMREAD_GRAYSCALE, &junk).ok());
  EXPECT_TRUE(junk.empty());
  std::vector<unsigned char> bytes;
  EXPECT_EQ(EncodeImage(".nosuchformat", cv::Mat(2, 2, CV_8UC1), &bytes).code(),
            Status::Code::kInternal);
}

// A binary without the module beside it says which file it cannot load, exit 1, and
// commands that touch no image still run.
TEST(ImageCodecTest, AMissingModuleIsAnErrorNamingIt) {
  TemporaryDirectory dir;
  const std::string binary = dir.File("hslam");
  std::filesystem::copy_file(testing::HslamBinary(), binary);
  std::filesystem::permissions(binary, std::filesystem::perms::owner_all);
  testing::WriteTextFile(dir.File("world.pgm"), "P5\n4 4\n255\n" + std::string(16, '\0'));
  const std::string run = binary + " simulate --world " + dir.File("world.pgm") + " --waypoints " +
                          dir.File("none.txt") + " --out " + dir.File("o") + " 2>" +
                          dir.File("err.txt");
  testing::WriteTextFile(dir.File("none.txt"), "1 1\n2 2\n");
  const int status = std::system(run.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = testing::ReadTextFile(dir.File("err.txt"));
  EXPECT_NE(err.find("cannot load the image codecs (" + dir.File("libhslam_image_codecs.so")),
            std::string::npos)
      << err;
  EXPECT_EQ(std::system((binary + " --version >/dev/null").c_str()), 0);
}

}  // namespace
}  // namespace hslam
