// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <limits>

namespace aat {

// Typed identifiers shared by every module (COLMAP util/types.h style).
using CameraId = uint32_t;  // One physical camera of the project.
using ImageId = uint32_t;   // One exposure (image); 1-based, dense.
using StripId = int32_t;    // Flight line (strip) of an exposure.
using PointId = uint64_t;   // Object point: tie point, GCP or ICP.

constexpr CameraId kInvalidCameraId = std::numeric_limits<CameraId>::max();
constexpr ImageId kInvalidImageId = std::numeric_limits<ImageId>::max();
constexpr StripId kInvalidStripId = -1;
constexpr PointId kInvalidPointId = std::numeric_limits<PointId>::max();

}  // namespace aat
