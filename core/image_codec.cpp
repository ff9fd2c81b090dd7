#include "core/image_codec.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <mutex>

namespace hslam {
namespace {

constexpr const char* kModule = "libhslam_image_codecs.so";

using ReadFunction = bool (*)(const char*, int, cv::Mat*);
using EncodeFunction = bool (*)(const char*, const cv::Mat*, const std::vector<int>*,
                                std::vector<unsigned char>*);

struct Codecs {
  ReadFunction read = nullptr;
  EncodeFunction encode = nullptr;
  std::string error;  // why they could not be loaded
};

// The folder of this executable (from /proc/self/exe), with a trailing slash; "" if unknown.
std::string ExecutableDirectory() {
  char path[PATH_MAX];
  const ssize_t length = ::readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (length <= 0) return "";
  const std::string executable(path, static_cast<std::size_t>(length));
  const std::size_t slash = executable.rfind('/');
  return slash == std::string::npos ? "" : executable.substr(0, slash + 1);
}

// Loaded once: beside the executable, else wherever the dynamic loader finds it.
const Codecs& LoadedCodecs() {
  static Codecs codecs;
  static std::once_flag once;
  std::call_once(once, [] {
    const std::string beside = ExecutableDirectory() + kModule;
    void* module = ::dlopen(beside.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (module == nullptr) module = ::dlopen(kModule, RTLD_NOW | RTLD_LOCAL);
    if (module == nullptr) {
      const char* why = ::dlerror();
      codecs.error = std::string("cannot load the image codecs (") + beside +
                     "): " + (why != nullptr ? why : "unknown error");
      return;
    }
    codecs.read = reinterpret_cast<ReadFunction>(::dlsym(module, "HslamReadImage"));
    codecs.encode = reinterpret_cast<EncodeFunction>(::dlsym(module, "HslamEncodeImage"));
    if (codecs.read == nullptr || codecs.encode == nullptr)
      codecs.error = beside + ": not the image codecs module (a function is missing)";
  });
  return codecs;
}

}  // namespace

Status ReadImageFile(const std::string& path, int flags, cv::Mat* image) {
  const Codecs& codecs = LoadedCodecs();
  image->release();
  if (!codecs.error.empty()) return Status::Internal(codecs.error);
  codecs.read(path.c_str(), flags, image);
  return Status::Ok();
}

Status EncodeImage(const std::string& extension, const cv::Mat& image,
                   std::vector<unsigned char>* bytes, const std::vector<int>& params) {
  const Codecs& codecs = LoadedCodecs();
  if (!codecs.error.empty()) return Status::Internal(codecs.error);
  if (!codecs.encode(extension.c_str(), &image, &params, bytes))
    return Status::Internal("encoding an image as " + extension + " failed");
  return Status::Ok();
}

}  // namespace hslam
