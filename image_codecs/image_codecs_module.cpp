// The image codecs as a module of their own (libhslam_image_codecs.so), loaded by
// core/image_codec.cpp on first use: OpenCV's imgcodecs links GDAL and with it some
// hundred libraries, whose loading alone takes 52 MB resident before main, which a
// command that reads and writes no image (info, evaluate, config) should not pay.
// C linkage, so that the loader finds the two functions by name; OpenCV's exceptions
// stay in here.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

extern "C" {

// cv::imread(path, flags) into *image; false (and *image empty) when it cannot be read.
__attribute__((visibility("default"))) bool HslamReadImage(const char* path, int flags,
                                                           cv::Mat* image) {
  try {
    *image = cv::imread(path, flags);
  } catch (const cv::Exception&) {
    image->release();
  }
  return !image->empty();
}

// cv::imencode(extension, image, bytes, params); false when it fails.
__attribute__((visibility("default"))) bool HslamEncodeImage(const char* extension,
                                                             const cv::Mat* image,
                                                             const std::vector<int>* params,
                                                             std::vector<unsigned char>* bytes) {
  try {
    return cv::imencode(extension, *image, *bytes, *params);
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // extern "C"
