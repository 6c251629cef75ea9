// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The one atomic file writer of aat: every result file (orientation tables,
// calibration YAML, COLMAP models, workspace files, simulated projects) is
// written through it, so a killed or failing run never leaves a
// half-written file under the final name, and a resumed stage sees either
// the old file or the complete new one.

#include <string>
#include <string_view>

namespace aat {

// Writes `content` to `path` via a temporary file in the same folder (so the
// final rename stays within one file system and is atomic, POSIX), with
// every write, the fsync and the close checked. The file gets the ordinary
// permissions of a new file (0666 minus the umask). On any failure the
// temporary is removed, an existing file under `path` is left as it was,
// and std::runtime_error "cannot write <path>: <reason>" is thrown.
void WriteFileAtomically(const std::string& path, std::string_view content);

}  // namespace aat
