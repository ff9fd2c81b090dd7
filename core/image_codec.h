#ifndef HSLAM_CORE_IMAGE_CODEC_H_
#define HSLAM_CORE_IMAGE_CODEC_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/status.h"

// Image files through OpenCV's codecs, loaded on first use from the module
// libhslam_image_codecs.so beside the executable (image_codecs/): imgcodecs links GDAL and
// some hundred libraries, 52 MB resident before main, which a command that touches no
// image does not pay. Thread-safe.

namespace hslam {

// cv::imread(path, flags) (e.g. cv::IMREAD_GRAYSCALE): *image empty when the file cannot
// be decoded. Internal when the codecs cannot be loaded (the message says why).
Status ReadImageFile(const std::string& path, int flags, cv::Mat* image);

// cv::imencode(extension, image, *bytes, params) (extension such as ".png"); Internal when
// the codecs cannot be loaded or the encoding fails.
Status EncodeImage(const std::string& extension, const cv::Mat& image,
                   std::vector<unsigned char>* bytes, const std::vector<int>& params = {});

}  // namespace hslam

#endif  // HSLAM_CORE_IMAGE_CODEC_H_
