// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadColmapTextModel (io/colmap_model.h) on a COLMAP text
// model, and PosesByName on what it returns. The input is the three files
// one after the other, each ended by a line "---": cameras.txt, images.txt,
// points3D.txt (a file missing at the end of the input is written empty).
#include "fuzz/fuzz_util.h"
#include "io/colmap_model.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string separator = "\n---\n";
  size_t begin = 0;
  for (const char* name : {"cameras.txt", "images.txt", "points3D.txt"}) {
    size_t end = input.find(separator, begin);
    if (end == std::string::npos) end = input.size();
    const size_t text_begin = std::min(begin, input.size());
    WriteScratchFile(std::string("model/") + name,
                     input.substr(text_begin, end - text_begin + 1));
    begin = end + separator.size();
  }
  RunReader("model/", [&] {
    const ColmapTextModel model = ReadColmapTextModel(ScratchDir() + "/model");
    PosesByName(model);
  });
  return 0;
}
