#ifndef HSLAM_APPS_OUTPUT_TRANSACTION_H_
#define HSLAM_APPS_OUTPUT_TRANSACTION_H_

#include <memory>
#include <string>
#include <vector>

#include "core/status.h"

namespace hslam::apps {

// A command's output folder DIR, replaced as a whole: a reader only ever sees the complete
// earlier set of outputs or the complete new one, whatever happens meanwhile (a full disk,
// SIGKILL, another hslam run).
//
// Begin locks DIR against other hslam runs (flock on PARENT/.NAME.hslam-lock, which holds
// the owner's pid and is removed when the transaction ends), removes the staging folders
// that killed runs left beside DIR, and makes a fresh private one (PARENT/.NAME.hslam-stage-
// followed by six random characters). The command writes every output into staging_dir();
// Commit moves DIR's entries that are not the command's outputs (a log, notes) into it and
// swaps it into place with one rename (renameat2 RENAME_EXCHANGE); the earlier outputs are
// then removed. Without Commit, the destructor removes the staging folder and DIR stays as
// it was.
class OutputTransaction {
 public:
  // `outputs`: the names of every file or folder the command may write into DIR (the
  // entries of an earlier run of it that this run replaces, whether it writes them again
  // or not). Fails before any work, with InvalidInput naming DIR, when DIR is empty, is a
  // file, holds the current directory, is in use by another hslam run ("DIR is in use by
  // hslam (pid N)"), or cannot be created or written.
  static Status Begin(const std::string& dir, std::vector<std::string> outputs,
                      std::unique_ptr<OutputTransaction>* transaction);
  ~OutputTransaction();
  OutputTransaction(const OutputTransaction&) = delete;
  OutputTransaction& operator=(const OutputTransaction&) = delete;

  // Where the outputs are written until Commit.
  const std::string& staging_dir() const { return staging_; }
  // DIR as given.
  const std::string& dir() const { return given_; }

  // A failed write into the staging folder as the user sees it: its message names DIR,
  // not the staging folder ("run/map.pgm: write failed: No space left on device").
  Status AsWrittenToDir(const Status& status) const;

  // Makes the staged outputs DIR's. IoError with the errno text when a rename fails; DIR
  // then still holds the earlier outputs.
  Status Commit();

 private:
  OutputTransaction() = default;

  std::string given_;    // DIR as the user wrote it, for messages
  std::string dir_;      // DIR, absolute
  std::string parent_;   // DIR's parent folder
  std::string name_;     // DIR's last component
  std::string staging_;  // the private folder beside DIR
  std::string lock_path_;
  int lock_fd_ = -1;
  std::vector<std::string> outputs_;
  bool committed_ = false;
};

}  // namespace hslam::apps

#endif  // HSLAM_APPS_OUTPUT_TRANSACTION_H_
