// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// Helpers shared by the tests: temporary folders, locating the source tree,
// the built `aat` executable and ../shared/data.

#include <string>

namespace aat::testing {

// A fresh, empty temporary folder, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const {
    return path_ + "/" + name;
  }

 private:
  std::string path_;
};

// Writes `text` to `path` (creating parent folders).
void WriteTextFile(const std::string& path, const std::string& text);
std::string ReadTextFile(const std::string& path);

// Source tree root (env AAT_SOURCE_DIR set by CTest).
std::string SourceDir();
// Path of the built `aat` executable (env AAT_EXE set by CTest).
std::string AatExecutable();
// ../shared/data next to the source tree, or "" when absent.
std::string SharedDataDir();

// Two texts with the same words around their numbers (a gtest failure
// naming `label` else) and the same numbers, in order, within `tolerance`
// relative to max(1, |value|) (a failure else). Returns the largest
// relative difference.
double ExpectSameNumbers(const std::string& a,
                         const std::string& b,
                         double tolerance,
                         const std::string& label);
// `text` with every number replaced by '#'.
std::string WithoutNumbers(const std::string& text);

// SQLite's own check of a database file (opened for writing, so that a
// killed transaction's journal is rolled back first, as the next run
// would): "ok" or what is wrong ("cannot open").
std::string SqliteIntegrityCheck(const std::string& path);

// Runs a shell command, returns its exit code; stdout+stderr go to *output.
int RunCommand(const std::string& command, std::string* output);

}  // namespace aat::testing
