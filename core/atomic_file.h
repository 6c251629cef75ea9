// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The one atomic file writer of aat: every result file (orientation tables,
// calibration YAML, COLMAP models, workspace files, simulated projects) is
// written through it, so a killed or failing run never leaves a
// half-written file under the final name, and a resumed stage sees either
// the old file or the complete new one.

#include <string>
#include <string_view>
#include <vector>

namespace aat {

// Writes `content` to `path` via a temporary file in the same folder (so the
// final rename stays within one file system and is atomic, POSIX), with
// every write, the fsync and the close checked. The file gets the ordinary
// permissions of a new file (0666 minus the umask). On any failure the
// temporary is removed, an existing file under `path` is left as it was,
// and std::runtime_error "cannot write <path>: <reason>" is thrown.
void WriteFileAtomically(const std::string& path, std::string_view content);

// Removes the temporary files that a process killed inside
// WriteFileAtomically leaves (".NAME.tmp-XXXXXX") in `folder` itself and,
// recursively, in its `subfolders` (the ones the caller writes; no other
// subfolder is entered, so a result folder inside a large tree costs no
// walk of the tree and nobody else's files are touched); returns their
// number. Call it only while holding the folder's FolderLock, so that no
// live writer's temporary is taken.
int RemoveLeftoverTemporaries(const std::string& folder,
                              const std::vector<std::string>& subfolders);

// An exclusive lock of `folder` (created if needed) for one aat process:
// flock(2) on FOLDER/.aat.lock, released by the destructor or when the
// process ends, a kill included (no stale lock to clear by hand). A folder
// locked by another process: std::runtime_error naming it.
class FolderLock {
 public:
  explicit FolderLock(const std::string& folder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace aat
