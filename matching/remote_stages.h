// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The extract and match stages' items on the workers of a distributed run
// (core/distributed.h; matching/workspace.cc hands them out): what travels
// to a worker and back, and the workers' handlers. An extraction item
// carries the image's path (on the shared file system) and the options, and
// returns the features or the reason it failed; a match item carries the
// pair, the prior epipolar geometry, the options and each image's camera and
// features unless that worker already holds them (MatchInputs mirrors each
// worker's cache), and returns the PairMatchResult. A worker computes
// exactly what rank 0 would: the same seeds per image (FLANN) and per pair
// (OpenCV's RNG).

#include "core/distributed.h"
#include "matching/features.h"
#include "matching/matcher.h"

#include <list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace aat {

inline constexpr char kExtractTask[] = "extract";
inline constexpr char kMatchTask[] = "match";

// The handlers of kExtractTask and kMatchTask added to `registry`.
void AddWorkspaceTasks(TaskRegistry* registry);

// Prepares one image for matching as the match stage does everywhere:
// FLANN seeded with the image id (one image at a time, as FLANN draws from
// std::rand).
std::shared_ptr<const MatchableImage> PrepareSeeded(
    ImageId id,
    const Camera& camera,
    FeatureSet features,
    const MatchingOptions& options);

// The RNG seed of a pair's robust estimation (OpenCV's cv::theRNG()).
uint64_t PairSeed(ImageId id1, ImageId id2);

// Extraction items.
std::string EncodeExtractInput(const std::string& image_path,
                               const FeatureExtractionOptions& options);
// The features, or the error message (std::nullopt features).
struct ExtractOutput {
  std::optional<FeatureSet> features;
  std::string error;
};
ExtractOutput DecodeExtractOutput(const std::string& output);

// Match items: rank 0's record of what each worker holds, in the order of
// the items sent to it (the worker's handler keeps the same record: the last
// kImagesKept images it received, least recently used dropped).
class MatchInputs {
 public:
  static constexpr size_t kImagesKept = 48;
  explicit MatchInputs(int num_workers) : held_(num_workers) {}
  // The input of pair (id1, id2) for `worker`; `features(id)` is asked for
  // the images the worker does not hold (nullopt: the image has none; the
  // item then is not sent and `*missing` set).
  std::optional<std::string> Encode(
      int worker,
      ImageId id1,
      ImageId id2,
      const Camera& camera1,
      const Camera& camera2,
      const EpipolarPrior* prior,
      const MatchingOptions& options,
      const std::function<std::optional<FeatureSet>(ImageId)>& features,
      bool* missing);

 private:
  std::vector<std::list<ImageId>> held_;  // most recent first
};

PairMatchResult DecodeMatchOutput(const std::string& output);

// Round trips of the values (for the tests).
std::string EncodeFeatureSet(const FeatureSet& features);
FeatureSet DecodeFeatureSet(const std::string& bytes);
std::string EncodePairMatchResult(const PairMatchResult& result);
std::string EncodeCamera(const Camera& camera);
Camera DecodeCamera(const std::string& bytes);

}  // namespace aat
