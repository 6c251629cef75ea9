// SPDX-License-Identifier: BSD-3-Clause
// Tie-point figures of COLMAP text models (orientation/model_comparison.h,
// TiePointStatistics), the same for aat's export (OUT/colmap) and COLMAP's
// own model, e.g. the reference of scripts/colmap_reference.sh:
//   aat_model_stats OUT/colmap REFERENCE/model_txt
#include "io/colmap_model.h"
#include "orientation/model_comparison.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL_DIR...\n", argv[0]);
    return 2;
  }
  try {
    for (int i = 1; i < argc; ++i) {
      const aat::TiePointStatistics s =
          aat::ComputeTiePointStatistics(aat::ReadColmapTextModel(argv[i]));
      std::printf("%s: %s\n", argv[i], s.BriefReport().c_str());
      for (size_t k = 1; k < s.points_by_visible.size(); ++k) {
        if (s.points_by_visible[k] == 0) continue;
        std::printf("  visible in %zu: %d points, mean track length %.2f\n",
                    k,
                    s.points_by_visible[k],
                    s.track_length_by_visible[k]);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aat_model_stats: %s\n", e.what());
    return 1;
  }
  return 0;
}
