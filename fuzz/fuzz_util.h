// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What every fuzz target of fuzz/ shares (scripts/fuzz.sh builds and runs
// them): a scratch folder for the files a reader opens, and the line between
// a reader's documented error and a finding.
//
// The readers take paths, so each input is written to a file in one folder
// per process (made on first use, removed at exit) and read back from there.
//
// A reader that rejects bad input with an exception is correct when the
// message names the input's file (InputError's "file:line: field 'x': ..."
// and the std::invalid_argument / std::runtime_error of the readers that
// name the path). A finding, which RunReader turns into an abort that
// libFuzzer reports as a crash with the input kept:
//   - a THROW_CHECK failure ("Check failed: ..."): input reached an
//     invariant check instead of an error naming file, line and field;
//   - an exception whose message does not name the input file;
//   - std::bad_alloc, or an exception that is no std::exception;
// besides what ASan/UBSan, libFuzzer's -timeout and -rss_limit_mb report.

#include "core/geodesy.h"
#include "core/scene.h"
#include "tests/test_projects.h"

#include <cstddef>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace aat::fuzz {

// The process's scratch folder (no trailing '/').
const std::string& ScratchDir();

// Writes `size` bytes to ScratchDir()/name and returns that path.
std::string WriteScratchFile(const std::string& name,
                             const uint8_t* data,
                             size_t size);
std::string WriteScratchFile(const std::string& name, const std::string& text);

// Camera 1 and one image per name (tests/test_projects.h).
using ::aat::testing::OneCameraProject;

// The project CRS of SmallProject: UTM 32N (EPSG:32632).
const CrsTransformer* ProjectCrs();

// The project the readers of one file read into: camera 1 (c = 10 mm,
// 1000 x 800 px of 0.01 mm), images a.jpg and b.jpg (ids 1, 2) of it,
// ground point P1 (id 1), CRS ProjectCrs() with the mapping frame at
// 48 N 9 E, angles in degrees; as the unit tests' io/reader_test_utils.h.
// A copy of one made on the first call.
Project SmallProject();

// Runs `read`; returns normally when it returns or throws an error whose
// message contains `input_name` (the file name of the input, as the readers
// print it in their messages), aborts with the message otherwise (above).
template <typename Fn>
void RunReader(const std::string& input_name, Fn read);

// Implementation details below.
namespace internal {
[[noreturn]] void Finding(const std::string& kind, const std::string& what);
void CheckError(const std::string& input_name, const std::string& what);
}  // namespace internal

template <typename Fn>
void RunReader(const std::string& input_name, Fn read) {
  try {
    read();
  } catch (const std::bad_alloc& e) {
    internal::Finding("std::bad_alloc", e.what());
  } catch (const std::exception& e) {
    internal::CheckError(input_name, e.what());
  } catch (...) {
    internal::Finding("an exception that is no std::exception", "");
  }
}

}  // namespace aat::fuzz
