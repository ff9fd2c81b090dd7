#include "apps/output_transaction.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "core/file_io.h"

namespace hslam::apps {
namespace fs = std::filesystem;
namespace {

constexpr const char* kLockSuffix = ".hslam-lock";
constexpr const char* kStageInfix = ".hslam-stage-";
constexpr const char* kOldInfix = ".hslam-old-";
// mkdtemp's random part.
constexpr std::size_t kRandomChars = 6;

std::string Errno() { return std::strerror(errno); }

// Flushes a folder's entries (renames into and out of it) to disk; best effort.
void SyncFolder(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// A staging or old-outputs folder of DIR: ".NAME" + infix + exactly six random characters,
// so DIR "a" never takes the folders of a DIR named "a.hslam-stage-x".
bool IsLeftover(const std::string& entry, const std::string& name) {
  for (const char* infix : {kStageInfix, kOldInfix}) {
    const std::string prefix = "." + name + infix;
    if (entry.size() == prefix.size() + kRandomChars &&
        entry.compare(0, prefix.size(), prefix) == 0)
      return true;
  }
  return false;
}

// One of the command's outputs, or a temporary file of one that a killed run left.
bool IsOutput(const std::string& entry, const std::vector<std::string>& outputs) {
  return std::any_of(outputs.begin(), outputs.end(), [&entry](const std::string& name) {
    return entry == name || entry.rfind(name + ".tmp.", 0) == 0;
  });
}

// The pid a lock file holds ("unknown" when unreadable).
std::string LockOwner(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof(text) - 1, 0);
  const long pid = n > 0 ? std::strtol(text, nullptr, 10) : 0;
  return pid > 0 ? std::to_string(pid) : "unknown";
}

// Renames with RENAME_EXCHANGE: both paths stay occupied throughout. False with errno
// EINVAL or ENOSYS where the file system or the kernel cannot.
bool ExchangeFolders(const std::string& a, const std::string& b) {
  return ::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0;
}

}  // namespace

Status OutputTransaction::Begin(const std::string& dir, std::vector<std::string> outputs,
                                std::unique_ptr<OutputTransaction>* transaction) {
  transaction->reset();
  if (dir.empty()) return Status::InvalidInput("'' is not a folder name (--out)");
  std::error_code error;
  fs::path path = fs::absolute(dir, error).lexically_normal();
  if (!path.has_filename()) path = path.parent_path();  // "out/" is "out"
  if (!path.has_filename() || path.filename() == "..")
    return Status::InvalidInput(dir + ": give a folder below it (outputs replace DIR as a whole)");
  if (fs::is_symlink(fs::symlink_status(path, error))) {
    path = fs::canonical(path, error);
    if (error) return Status::InvalidInput(dir + ": " + error.message());
  }
  const fs::file_status status = fs::status(path, error);
  if (fs::exists(status) && !fs::is_directory(status))
    return Status::InvalidInput(dir + ": exists and is not a directory");
  // Swapping DIR would leave a shell inside it in a deleted folder.
  std::error_code cwd_error, canonical_error;
  const fs::path cwd = fs::current_path(cwd_error);
  const fs::path canonical = fs::weakly_canonical(path, canonical_error);
  if (!cwd_error && !canonical_error) {
    const fs::path inside = cwd.lexically_relative(canonical);
    if (!inside.empty() && *inside.begin() != "..")
      return Status::InvalidInput(dir +
                                  ": holds the current directory; outputs replace DIR as a "
                                  "whole, give it from outside");
  }

  std::unique_ptr<OutputTransaction> t(new OutputTransaction());
  t->given_ = dir;
  t->dir_ = path.string();
  t->parent_ = path.parent_path().string();
  t->name_ = path.filename().string();
  t->outputs_ = std::move(outputs);
  fs::create_directories(t->parent_, error);
  if (error)
    return Status::InvalidInput(dir + ": cannot create folder " + t->parent_ + ": " +
                                error.message());

  // flock is released by the kernel when the process dies, however it dies. The file is
  // removed under the lock on the way out, so after taking it the path must still name
  // the file locked (else it was removed meanwhile: try again).
  t->lock_path_ = t->parent_ + "/." + t->name_ + kLockSuffix;
  for (int attempt = 0; t->lock_fd_ < 0; ++attempt) {
    const int fd = ::open(t->lock_path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) return Status::InvalidInput(dir + ": cannot write beside it: " + Errno());
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const std::string why = errno == EWOULDBLOCK ? "" : Errno();
      const std::string owner = LockOwner(fd);
      ::close(fd);
      if (!why.empty()) return Status::InvalidInput(dir + ": cannot lock: " + why);
      return Status::InvalidInput(dir + " is in use by hslam (pid " + owner + ")");
    }
    struct stat opened = {}, named = {};
    if (::fstat(fd, &opened) == 0 && ::lstat(t->lock_path_.c_str(), &named) == 0 &&
        opened.st_dev == named.st_dev && opened.st_ino == named.st_ino) {
      t->lock_fd_ = fd;
    } else {
      ::close(fd);
      if (attempt == 100)
        return Status::InvalidInput(dir + ": cannot lock: lock file keeps changing");
    }
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::pwrite(t->lock_fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size()) ||
      ::ftruncate(t->lock_fd_, static_cast<off_t>(pid.size())) != 0)
    return Status::InvalidInput(dir + ": cannot write beside it: " + Errno());

  // Holding the lock, no other run writes to DIR: any staging folder of it is a killed
  // run's.
  for (const fs::directory_entry& entry : fs::directory_iterator(t->parent_, error))
    if (IsLeftover(entry.path().filename().string(), t->name_)) fs::remove_all(entry.path(), error);

  std::string staging = t->parent_ + "/." + t->name_ + kStageInfix + "XXXXXX";
  if (::mkdtemp(staging.data()) == nullptr)
    return Status::InvalidInput(dir + ": cannot write in " + t->parent_ + ": " + Errno());
  t->staging_ = staging;
  if (fs::is_directory(status) && ::access(t->dir_.c_str(), W_OK | X_OK) != 0)
    return Status::InvalidInput(dir + ": not writable: " + Errno());
  *transaction = std::move(t);
  return Status::Ok();
}

OutputTransaction::~OutputTransaction() {
  std::error_code ignored;
  if (!committed_ && !staging_.empty()) fs::remove_all(staging_, ignored);
  if (lock_fd_ >= 0) {
    ::unlink(lock_path_.c_str());  // still holding the lock: see Begin
    ::close(lock_fd_);
  }
}

Status OutputTransaction::AsWrittenToDir(const Status& status) const {
  std::string message = status.message();
  for (std::size_t at = message.find(staging_); !staging_.empty() && at != std::string::npos;
       at = message.find(staging_, at + given_.size()))
    message.replace(at, staging_.size(), given_);
  switch (status.code()) {
    case Status::Code::kOk:
      return status;
    case Status::Code::kInvalidInput:
      return Status::InvalidInput(message);
    case Status::Code::kIoError:
      return Status::IoError(message);
    case Status::Code::kInternal:
      break;
  }
  return Status::Internal(message);
}

Status OutputTransaction::Commit() {
  struct stat existing = {};
  const bool dir_exists = ::stat(dir_.c_str(), &existing) == 0 && S_ISDIR(existing.st_mode);
  // mkdtemp made the folder private; DIR keeps its mode, a new DIR gets the usual one.
  const mode_t mode = dir_exists ? existing.st_mode & 07777 : 0777 & ~ProcessUmask();
  if (::chmod(staging_.c_str(), mode) != 0)
    return Status::IoError(given_ + ": cannot set permissions: " + Errno());

  // Entries of DIR that are not this command's outputs go along with the new outputs.
  std::vector<std::string> carried;
  const auto carry_back = [&] {
    for (const std::string& name : carried)
      std::rename((staging_ + "/" + name).c_str(), (dir_ + "/" + name).c_str());
  };
  if (dir_exists) {
    std::error_code error;
    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_, error))
      names.push_back(entry.path().filename().string());
    if (error) return Status::IoError(given_ + ": cannot list: " + error.message());
    for (const std::string& name : names) {
      if (IsOutput(name, outputs_)) continue;
      if (std::rename((dir_ + "/" + name).c_str(), (staging_ + "/" + name).c_str()) != 0) {
        const std::string why = Errno();
        carry_back();
        return Status::IoError(given_ + "/" + name + ": cannot keep it: " + why);
      }
      carried.push_back(name);
    }
  }
  SyncFolder(staging_);

  std::string old_outputs;
  if (!dir_exists) {
    if (std::rename(staging_.c_str(), dir_.c_str()) != 0)
      return Status::IoError(given_ + ": cannot rename into place: " + Errno());
  } else if (ExchangeFolders(staging_, dir_)) {
    old_outputs = staging_;
  } else if (errno == EINVAL || errno == ENOSYS) {
    // No atomic exchange here: DIR is missing between the two renames, never mixed.
    std::string old = parent_ + "/." + name_ + kOldInfix + "XXXXXX";
    if (::mkdtemp(old.data()) == nullptr || std::rename(dir_.c_str(), old.c_str()) != 0) {
      const std::string why = Errno();
      carry_back();
      return Status::IoError(given_ + ": cannot rename into place: " + why);
    }
    if (std::rename(staging_.c_str(), dir_.c_str()) != 0) {
      const std::string why = Errno();
      std::rename(old.c_str(), dir_.c_str());
      carry_back();
      return Status::IoError(given_ + ": cannot rename into place: " + why);
    }
    old_outputs = old;
  } else {
    const std::string why = Errno();
    carry_back();
    return Status::IoError(given_ + ": cannot rename into place: " + why);
  }
  committed_ = true;
  SyncFolder(parent_);
  std::error_code ignored;
  if (!old_outputs.empty()) fs::remove_all(old_outputs, ignored);
  return Status::Ok();
}

}  // namespace hslam::apps
