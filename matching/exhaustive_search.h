// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The exhaustive descriptor search of matcher.h (step 2 without guidance,
// and the fallback of step 5): every descriptor of image 1 against every
// descriptor of image 2 by one matrix product of the descriptor matrices
// (descriptor_dots.h), the k nearest per row (keypoint of image 1) and per
// column (keypoint of image 2), then the selection of a match by the
// maximum descriptor angle, Lowe's ratio test and the mutual check.
//
// The squared L2 distance is |a|^2 + |b|^2 - 2 a.b; the uint8 RootSIFT
// descriptors make every product and sum an integer below 2^24, so the
// float distances are exact and do not depend on the order of summation.
// Used by matcher.cc only; a header of its own so that the search can be
// tested apart from the images.

#include "matching/database.h"
#include "matching/feature_types.h"
#include "matching/matcher.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace aat {

// The k nearest candidates of every row (keypoint of image 1) and every
// column (keypoint of image 2) of the exhaustive distance matrix, ascending
// by squared distance (ties: the lower index first); index -1 and distance
// infinity where fewer than k.
struct ExhaustiveCandidates {
  int k = 0;
  std::vector<int> row_index, col_index;  // row-major, k per keypoint
  std::vector<float> row_distance, col_distance;
};

// Every distance between the descriptors of `a` and `b`
// (MatchableImage::descriptors_float and squared_norms), the k (>= 1) best
// per row and per column.
ExhaustiveCandidates ExhaustiveSearch(const MatchableImage& a,
                                      const MatchableImage& b,
                                      int k);

// Best candidate of one keypoint among its k nearest (`index`, `dist`, as a
// row or column of ExhaustiveCandidates) that pass `allowed(index)` (-1:
// none, or it fails the maximum squared distance `max_d2` or the ratio test
// d1 < ratio2 d2, then *ratio_rejected). The second distance d2 is the
// second allowed candidate's, else (when the list is full) the k-th
// distance, a lower bound of it; a single candidate in all the other image
// cannot be rejected by the ratio.
template <typename Allowed>
int SelectCandidate(const int* index,
                    const float* dist,
                    int k,
                    float max_d2,
                    float ratio2,
                    Allowed&& allowed,
                    bool* ratio_rejected) {
  *ratio_rejected = false;
  int first = -1;
  float d1 = 0.0f, d2 = std::numeric_limits<float>::infinity();
  bool have_second = false;
  for (int r = 0; r < k && index[r] >= 0; ++r) {
    if (!allowed(index[r])) continue;
    if (first < 0) {
      first = index[r];
      d1 = dist[r];
    } else {
      d2 = dist[r];
      have_second = true;
      break;
    }
  }
  if (first < 0 || d1 > max_d2) return -1;
  if (!have_second && index[k - 1] >= 0) d2 = dist[k - 1];
  if (std::isfinite(d2) && !(d1 < ratio2 * d2)) {
    *ratio_rejected = true;
    return -1;
  }
  return first;
}

// Mutual matches of the candidates: the selected candidate of row i is j
// and (with options.mutual_check) that of column j is i, both by
// SelectCandidate with options.max_ratio and max_descriptor_angle_rad (for
// descriptors of norm 512, ConvertSiftDescriptors). `allowed(i, j)` filters
// candidate pairs. Sets the stats' filter counts and num_putative.
template <typename Allowed>
std::vector<FeatureMatch> SelectMutual(const ExhaustiveCandidates& c,
                                       const MatchingOptions& options,
                                       Allowed&& allowed,
                                       PairMatchStats* stats) {
  const int k = c.k;
  const int na = static_cast<int>(c.row_index.size()) / std::max(1, k);
  const float ratio2 =
      static_cast<float>(options.max_ratio * options.max_ratio);
  const float max_d2 = static_cast<float>(
      2.0 * 512.0 * 512.0 * (1.0 - std::cos(options.max_descriptor_angle_rad)));
  stats->num_no_candidate = stats->num_ratio_rejected = 0;
  stats->num_mutual_rejected = 0;
  // SelectCandidate on list `at` of a row's or a column's lists.
  auto select = [&](const std::vector<int>& index,
                    const std::vector<float>& dist,
                    int at,
                    auto&& allowed_one,
                    bool* ratio_rejected) {
    return SelectCandidate(&index[static_cast<size_t>(at) * k],
                           &dist[static_cast<size_t>(at) * k],
                           k,
                           max_d2,
                           ratio2,
                           allowed_one,
                           ratio_rejected);
  };
  std::vector<FeatureMatch> matches;
  for (int i = 0; i < na; ++i) {
    bool ratio_rejected = false;
    const int j = select(
        c.row_index,
        c.row_distance,
        i,
        [&](int jj) { return allowed(i, jj); },
        &ratio_rejected);
    if (j < 0) {
      ++(ratio_rejected ? stats->num_ratio_rejected : stats->num_no_candidate);
      continue;
    }
    if (options.mutual_check) {
      const int back = select(
          c.col_index,
          c.col_distance,
          j,
          [&](int ii) { return allowed(ii, j); },
          &ratio_rejected);
      if (back != i) {
        ++stats->num_mutual_rejected;
        continue;
      }
    }
    matches.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(j)});
  }
  stats->num_putative = static_cast<int>(matches.size());
  return matches;
}

}  // namespace aat
