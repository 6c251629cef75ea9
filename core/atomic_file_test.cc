// SPDX-License-Identifier: BSD-3-Clause
// WriteFileAtomically (core/atomic_file.cc): the file is replaced whole, no
// temporary is left behind, and every failure names the path and leaves
// what was under the final name untouched.
#include "core/atomic_file.h"

#include "tests/test_utils.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <sys/stat.h>

namespace aat {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

int NumEntries(const std::string& dir) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++n;
  }
  return n;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The message of the std::runtime_error `write` throws, "" when none.
template <typename Fn>
std::string ErrorOf(Fn write) {
  try {
    write();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(WriteFileAtomically, ReplacesAndLeavesNoTemporary) {
  testing::TempDir dir;
  const std::string path = dir / "out.txt";
  testing::WriteTextFile(path, "old");
  WriteFileAtomically(path, "new content\n");
  EXPECT_EQ(testing::ReadTextFile(path), "new content\n");
  EXPECT_EQ(NumEntries(dir.path()), 1);  // the temporary was renamed
  // A folder that does not exist: an error naming the path, nothing created.
  EXPECT_THAT(
      ErrorOf([&] { WriteFileAtomically(dir / "missing/out.txt", "x"); }),
      HasSubstr("cannot write " + (dir / "missing/out.txt") + ": "));
  EXPECT_FALSE(fs::exists(dir / "missing"));
}

TEST(WriteFileAtomically, BytesAsGivenAndEmptyFiles) {
  testing::TempDir dir;
  // Binary content (images of the simulator) with NUL and CR/LF bytes, and
  // more than one write() may take in one call.
  std::string bytes("a\0b\r\nc", 6);
  bytes += std::string(3 << 20, '\xff');
  WriteFileAtomically(dir / "image.bin", bytes);
  EXPECT_EQ(ReadBytes(dir / "image.bin"), bytes);
  WriteFileAtomically(dir / "empty.txt", "");
  EXPECT_TRUE(fs::is_regular_file(dir / "empty.txt"));
  EXPECT_EQ(fs::file_size(dir / "empty.txt"), 0u);
  EXPECT_EQ(NumEntries(dir.path()), 2);
}

TEST(WriteFileAtomically, PermissionsOfAnOrdinaryFile) {
  testing::TempDir dir;
  const mode_t mask = ::umask(0);
  ::umask(mask);
  WriteFileAtomically(dir / "out.txt", "x");
  // mkstemp creates 0600; a result file is 0666 minus the process's umask.
  EXPECT_EQ(static_cast<mode_t>(fs::status(dir / "out.txt").permissions() &
                                fs::perms::all),
            0666 & ~mask);
}

TEST(WriteFileAtomically, FailedRenameKeepsTheTargetAndNoTemporary) {
  testing::TempDir dir;
  // The final name is a non-empty folder: the rename fails after the
  // temporary was written; the folder stays, the temporary is removed.
  const std::string path = dir / "taken";
  testing::WriteTextFile(path + "/inside.txt", "kept");
  EXPECT_THAT(ErrorOf([&] { WriteFileAtomically(path, "new"); }),
              HasSubstr("cannot write " + path + ": "));
  EXPECT_EQ(testing::ReadTextFile(path + "/inside.txt"), "kept");
  EXPECT_EQ(NumEntries(dir.path()), 1);
}

TEST(WriteFileAtomically, RelativePathInTheWorkingFolder) {
  testing::TempDir dir;
  const fs::path old_cwd = fs::current_path();
  fs::current_path(dir.path());
  WriteFileAtomically("plain.txt", "relative\n");
  fs::current_path(old_cwd);
  EXPECT_EQ(testing::ReadTextFile(dir / "plain.txt"), "relative\n");
  EXPECT_EQ(NumEntries(dir.path()), 1);
}

}  // namespace
}  // namespace aat

namespace aat {
namespace {

// What a process killed inside WriteFileAtomically leaves (a temporary next
// to the final name) is removed, in the named subfolders too; other dot
// files and other subfolders stay untouched.
TEST(RemoveLeftoverTemporaries, RemovesOnlyTheWritersTemporaries) {
  testing::TempDir dir;
  fs::create_directories(dir / "sub/deeper");
  fs::create_directories(dir / "foreign");
  testing::WriteTextFile(dir / ".orientation.csv.tmp-a1B2c3", "half");
  testing::WriteTextFile(dir / "sub/deeper/.points3D.txt.tmp-ZZ9999", "half");
  testing::WriteTextFile(dir / "foreign/.their.txt.tmp-ZZ9999", "not ours");
  testing::WriteTextFile(dir / ".aat.lock", "");
  testing::WriteTextFile(dir / ".notes.tmp-short", "mine");
  testing::WriteTextFile(dir / "result.tmp-a1B2c3", "no dot: not ours");
  EXPECT_EQ(RemoveLeftoverTemporaries(dir.path(), {"sub", "absent"}), 2);
  EXPECT_FALSE(fs::exists(dir / ".orientation.csv.tmp-a1B2c3"));
  EXPECT_FALSE(fs::exists(dir / "sub/deeper/.points3D.txt.tmp-ZZ9999"));
  EXPECT_TRUE(fs::exists(dir / "foreign/.their.txt.tmp-ZZ9999"));
  EXPECT_TRUE(fs::exists(dir / ".aat.lock"));
  EXPECT_TRUE(fs::exists(dir / ".notes.tmp-short"));
  EXPECT_TRUE(fs::exists(dir / "result.tmp-a1B2c3"));
  EXPECT_EQ(RemoveLeftoverTemporaries(dir / "absent", {"sub"}), 0);
}

// flock(2) locks belong to the open file: a second lock of the folder fails
// while the first lives, in this process as in another, and succeeds after.
TEST(FolderLock, OneHolderAtATime) {
  testing::TempDir dir;
  const std::string folder = dir / "out";
  {
    const FolderLock first(folder);
    try {
      const FolderLock second(folder);
      ADD_FAILURE() << "a second lock of a locked folder";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(folder + " is in use by another aat"));
    }
  }
  EXPECT_NO_THROW(FolderLock again(folder));
}

}  // namespace
}  // namespace aat
