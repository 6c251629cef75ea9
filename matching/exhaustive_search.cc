// SPDX-License-Identifier: BSD-3-Clause
#include "matching/exhaustive_search.h"

#include "core/logging.h"
#include "matching/descriptor_dots.h"

#include <Eigen/Core>

#include <algorithm>

namespace aat {
namespace {

// Inserts (d, i) into the sorted list of k entries at `dist`/`index` when
// it beats the last one (ties keep the earlier index).
inline void InsertCandidate(float d, int i, int k, float* dist, int* index) {
  if (!(d < dist[k - 1])) return;
  int r = k - 1;
  while (r > 0 && d < dist[r - 1]) {
    dist[r] = dist[r - 1];
    index[r] = index[r - 1];
    --r;
  }
  dist[r] = d;
  index[r] = i;
}

// Rows of image 1 per block of the distance matrix: 512 x 8000 floats (16
// MB) stay near the cache and keep the GEMM efficient.
constexpr int kExhaustiveBlockRows = 512;

}  // namespace

ExhaustiveCandidates ExhaustiveSearch(const MatchableImage& a,
                                      const MatchableImage& b,
                                      int k) {
  const int na = static_cast<int>(a.descriptors_float.rows());
  const int nb = static_cast<int>(b.descriptors_float.rows());
  ExhaustiveCandidates c;
  c.k = k;
  const float inf = std::numeric_limits<float>::infinity();
  c.row_index.assign(static_cast<size_t>(na) * k, -1);
  c.row_distance.assign(static_cast<size_t>(na) * k, inf);
  c.col_index.assign(static_cast<size_t>(nb) * k, -1);
  c.col_distance.assign(static_cast<size_t>(nb) * k, inf);
  if (na == 0 || nb == 0) return c;
  THROW_CHECK_EQ(a.descriptors_float.cols(), b.descriptors_float.cols());
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dots(
      std::min(kExhaustiveBlockRows, na), nb);
  const float* norms_b = b.squared_norms.data();
  for (int r0 = 0; r0 < na; r0 += kExhaustiveBlockRows) {
    const int m = std::min(kExhaustiveBlockRows, na - r0);
    DescriptorDots(a.descriptors_float.row(r0).data(),
                   m,
                   b.descriptors_float.data(),
                   nb,
                   static_cast<int>(a.descriptors_float.cols()),
                   dots.data());
    for (int r = 0; r < m; ++r) {
      const int i = r0 + r;
      const float* dot = dots.row(r).data();
      const float norm_a = a.squared_norms[i];
      float* row_d = &c.row_distance[static_cast<size_t>(i) * k];
      int* row_j = &c.row_index[static_cast<size_t>(i) * k];
      for (int j = 0; j < nb; ++j) {
        // Exact: integers below 2^24 (see the header).
        const float d = norm_a + norms_b[j] - 2.0f * dot[j];
        InsertCandidate(d, j, k, row_d, row_j);
        float* col_d = &c.col_distance[static_cast<size_t>(j) * k];
        if (d < col_d[k - 1]) {
          InsertCandidate(
              d, i, k, col_d, &c.col_index[static_cast<size_t>(j) * k]);
        }
      }
    }
  }
  return c;
}

}  // namespace aat
