// SPDX-License-Identifier: BSD-3-Clause
// Compares two COLMAP text models of the same images (e.g. aat's export
// DIR/colmap against scripts/colmap_reference.sh's model_txt) after a spatial
// similarity by the projection centres: centre RMS in the first model's
// units, rotation differences in gon, per image and in total.
//
//   aat_compare_with_colmap OURS_MODEL_DIR REFERENCE_MODEL_DIR
#include "io/colmap_model.h"
#include "orientation/model_comparison.h"

#include <iomanip>
#include <iostream>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: " << argv[0]
              << " OURS_MODEL_DIR REFERENCE_MODEL_DIR\n";
    return 2;
  }
  try {
    const auto ours = aat::PosesByName(aat::ReadColmapTextModel(argv[1]));
    const auto reference = aat::PosesByName(aat::ReadColmapTextModel(argv[2]));
    const aat::ModelComparison c = aat::CompareOrientations(ours, reference);
    std::cout << "ours " << ours.size() << " images, reference "
              << reference.size() << " images\n";
    std::cout << std::fixed;
    for (const aat::ImageComparison& image : c.images) {
      std::cout << "  " << image.name << "  centre " << std::setprecision(3)
                << image.centre_error_m << " m  rotation "
                << std::setprecision(4) << image.rotation_error_gon << " gon\n";
    }
    std::cout << c.BriefReport() << "\n";
    return c.Success() ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "aat_compare_with_colmap: " << e.what() << "\n";
    return 1;
  }
}
