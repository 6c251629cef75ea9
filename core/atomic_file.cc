// SPDX-License-Identifier: BSD-3-Clause
#include "core/atomic_file.h"

#include "core/fault_injection.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace aat {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void ThrowWriteError(const std::string& path,
                                  const std::string& what) {
  throw std::runtime_error("cannot write " + path + ": " + what);
}

// The process's umask, read once: from /proc/self/status (Linux 4.7+),
// which leaves it untouched, else by setting and restoring it (then only
// while no other thread creates files, on the first write).
mode_t ProcessUmask() {
  static const mode_t mask = [] {
    if (FILE* status = std::fopen("/proc/self/status", "r")) {
      char line[256];
      unsigned int value = 0;
      bool found = false;
      while (!found && std::fgets(line, sizeof(line), status)) {
        found = std::sscanf(line, "Umask: %o", &value) == 1;
      }
      std::fclose(status);
      if (found) return static_cast<mode_t>(value);
    }
    const mode_t m = ::umask(0);
    ::umask(m);
    return m;
  }();
  return mask;
}

}  // namespace

void WriteFileAtomically(const std::string& path, std::string_view content) {
  const fs::path target(path);
  const fs::path folder =
      target.has_parent_path() ? target.parent_path() : fs::path(".");
  // mkstemp gives a unique temporary name in the target's folder, so two
  // writers of the same file (two processes, two threads) never share one.
  std::string temp =
      (folder / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = mkstemp(temp.data());
  if (fd < 0) ThrowWriteError(path, std::strerror(errno));
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n =
        ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string what = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      ThrowWriteError(path, what);
    }
    written += static_cast<size_t>(n);
  }
  // Files of mkstemp are 0600; results are ordinary files (0666 - umask).
  if (::fchmod(fd, 0666 & ~ProcessUmask()) != 0 || ::fsync(fd) != 0 ||
      ::close(fd) != 0) {
    const std::string what = std::strerror(errno);
    ::unlink(temp.c_str());
    ThrowWriteError(path, what);
  }
  FaultPoint(path);
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    ::unlink(temp.c_str());
    ThrowWriteError(path, ec.message());
  }
}

namespace {

// ".NAME.tmp-XXXXXX" with six letters or digits (mkstemp's).
bool IsTemporaryName(const std::string& name) {
  const size_t tag = name.size() >= 13 ? name.size() - 11 : 0;
  if (tag < 2 || name[0] != '.' || name.compare(tag, 5, ".tmp-") != 0)
    return false;
  return std::all_of(name.end() - 6, name.end(), [](unsigned char c) {
    return std::isalnum(c) != 0;
  });
}

}  // namespace

int RemoveLeftoverTemporaries(const std::string& folder,
                              const std::vector<std::string>& subfolders) {
  std::vector<fs::path> found;
  std::error_code ec;
  const auto take = [&](const fs::directory_entry& entry) {
    if (entry.is_regular_file(ec) &&
        IsTemporaryName(entry.path().filename().string())) {
      found.push_back(entry.path());
    }
  };
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    take(*it);
  }
  for (const std::string& sub : subfolders) {
    ec.clear();
    for (fs::recursive_directory_iterator it(fs::path(folder) / sub, ec), end;
         !ec && it != end;
         it.increment(ec)) {
      take(*it);
    }
  }
  int removed = 0;
  for (const fs::path& path : found) removed += fs::remove(path, ec) ? 1 : 0;
  return removed;
}

FolderLock::FolderLock(const std::string& folder) {
  fs::create_directories(folder);
  const std::string path = (fs::path(folder) / ".aat.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    throw std::runtime_error("cannot lock " + folder + ": " + path + ": " +
                             std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) {
      throw std::runtime_error(
          folder + " is in use by another aat process (lock " + path +
          "); wait for it or choose another "
          "folder");
    }
    throw std::runtime_error("cannot lock " + folder + ": " +
                             std::strerror(error));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace aat
