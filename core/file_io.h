#ifndef HSLAM_CORE_FILE_IO_H_
#define HSLAM_CORE_FILE_IO_H_

#include <sys/types.h>

#include <string>

#include "core/status.h"

namespace hslam {

// Writes `content` to `path` atomically: into a new temporary file beside it (a name no
// one can predict, created with O_EXCL | O_NOFOLLOW, so a planted file or symlink is never
// written through), flushed to disk, then renamed over the target, so a reader never sees
// a half-written file. The file gets the usual 0666 & ~umask mode. A failed write (a full
// disk, a file size limit) is IoError with the errno text; the temporary file is removed.
Status WriteFileAtomically(const std::string& path, const std::string& content);

// Creates the folder (and its parents) if missing; fails if it exists as a file.
Status EnsureDirectory(const std::string& path);

// Checks that `path` names a readable regular file: the one-line reason otherwise.
Status CheckReadableFile(const std::string& path);

// Appends printf-style text of any length to *out: what the writers format their lines
// with, so that no value is ever cut (a 1e308 coordinate has 309 digits).
void AppendFormatted(std::string* out, const char* format, ...)
    __attribute__((format(printf, 2, 3)));

// The process' file-creation mask (read once).
mode_t ProcessUmask();

}  // namespace hslam

#endif  // HSLAM_CORE_FILE_IO_H_
