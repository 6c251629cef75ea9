// SPDX-License-Identifier: BSD-3-Clause
#include "core/atomic_file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace aat {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void ThrowWriteError(const std::string& path,
                                  const std::string& what) {
  throw std::runtime_error("cannot write " + path + ": " + what);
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
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0 || ::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string what = std::strerror(errno);
    ::unlink(temp.c_str());
    ThrowWriteError(path, what);
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    ::unlink(temp.c_str());
    ThrowWriteError(path, ec.message());
  }
}

}  // namespace aat
