#ifndef HSLAM_CORE_FILE_IO_H_
#define HSLAM_CORE_FILE_IO_H_

#include <string>

#include "core/status.h"

namespace hslam {

// Writes `content` to `path` atomically: into a temporary file beside it, then renamed
// over the target, so a reader never sees a half-written file.
Status WriteFileAtomically(const std::string& path, const std::string& content);

// Creates the folder (and its parents) if missing; fails if it exists as a file.
Status EnsureDirectory(const std::string& path);

// Checks that `path` names a readable regular file: the one-line reason otherwise.
Status CheckReadableFile(const std::string& path);

}  // namespace hslam

#endif  // HSLAM_CORE_FILE_IO_H_
