// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: ReadImageMetadata (io/exif_reader.h) on the bytes of an image
// (Exiv2 finds the format from the bytes), and on its result what
// LoadProject's image folder reader derives from it: AttitudeFromMetadata,
// CameraFromMetadata, ExifPixelsPerImagePixel, ImageSizeNote.
#include "fuzz/fuzz_util.h"
#include "io/exif_reader.h"

#include <cstddef>
#include <cstdint>
#include <string>

using namespace aat;        // NOLINT: a fuzz target of the readers of aat
using namespace aat::fuzz;  // NOLINT

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = WriteScratchFile("image.jpg", data, size);
  RunReader("image.jpg", [&] {
    const ImageMetadata metadata = ReadImageMetadata(path);
    AttitudeFromMetadata(metadata);
    CameraFromMetadata(metadata);
    ExifPixelsPerImagePixel(metadata);
    ImageSizeNote(metadata);
    CalibrationSourceOf(metadata);
  });
  return 0;
}
