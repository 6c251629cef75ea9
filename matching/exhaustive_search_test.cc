// SPDX-License-Identifier: BSD-3-Clause
// The exhaustive search (exhaustive_search.h) on descriptors made up for the
// purpose: its k-best lists against distances summed in 64-bit integers and
// sorted, and the selection (maximum distance, ratio test with its lower
// bound, the filter, the mutual check) on cases small enough to work out by
// hand.
#include "matching/exhaustive_search.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace aat {
namespace {

// An image with only what the exhaustive search reads: the descriptors as
// floats (128 per row) and their squared norms.
MatchableImage WithDescriptors(const std::vector<std::vector<int>>& rows) {
  MatchableImage image;
  image.descriptors_float.resize(static_cast<int>(rows.size()), 128);
  image.descriptors_float.setZero();
  for (size_t r = 0; r < rows.size(); ++r) {
    int64_t norm = 0;
    for (size_t c = 0; c < rows[r].size(); ++c) {
      image.descriptors_float(static_cast<int>(r), static_cast<int>(c)) =
          static_cast<float>(rows[r][c]);
      norm += static_cast<int64_t>(rows[r][c]) * rows[r][c];
    }
    image.squared_norms.push_back(static_cast<float>(norm));
  }
  return image;
}

std::vector<std::vector<int>> RandomRows(int n, std::mt19937* rng) {
  // Few distinct values: many equal distances, so the order of ties shows.
  std::uniform_int_distribution<int> value(0, 3);
  std::vector<std::vector<int>> rows(n, std::vector<int>(128));
  for (auto& row : rows) {
    for (int& v : row) v = value(*rng);
  }
  return rows;
}

int64_t SquaredDistance(const std::vector<int>& a, const std::vector<int>& b) {
  int64_t sum = 0;
  for (size_t c = 0; c < a.size(); ++c) {
    sum += static_cast<int64_t>(a[c] - b[c]) * (a[c] - b[c]);
  }
  return sum;
}

// The k nearest of `distances`, ascending, the lower index first on ties;
// -1 beyond the list.
std::vector<int> Nearest(const std::vector<int64_t>& distances, int k) {
  std::vector<int> order(distances.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return distances[a] < distances[b];
  });
  order.resize(k, -1);
  return order;
}

// Whether the k-entry lists `index`/`distance` (one per query, row-major)
// hold the k nearest of `candidates` to each of `queries`.
void ExpectNearestLists(const std::vector<std::vector<int>>& queries,
                        const std::vector<std::vector<int>>& candidates,
                        int k,
                        const std::vector<int>& index,
                        const std::vector<float>& distance) {
  ASSERT_EQ(index.size(), queries.size() * k);
  ASSERT_EQ(distance.size(), queries.size() * k);
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<int64_t> d;
    for (const std::vector<int>& c : candidates) {
      d.push_back(SquaredDistance(queries[q], c));
    }
    const std::vector<int> nearest = Nearest(d, k);
    for (int r = 0; r < k; ++r) {
      const size_t at = q * k + r;
      ASSERT_EQ(index[at], nearest[r]) << "list " << q << " rank " << r;
      EXPECT_EQ(distance[at],
                nearest[r] < 0 ? std::numeric_limits<float>::infinity()
                               : static_cast<float>(d[nearest[r]]));
    }
  }
}

// 600 rows (more than one block of the distance matrix) against 40 columns,
// k = 3, and k = 45 (more than the 40 columns: the row lists end in -1).
TEST(ExhaustiveSearch, KNearestPerRowAndColumnAsSortedIntegerDistances) {
  std::mt19937 rng(7);
  const std::vector<std::vector<int>> rows_a = RandomRows(600, &rng);
  const std::vector<std::vector<int>> rows_b = RandomRows(40, &rng);
  const MatchableImage a = WithDescriptors(rows_a);
  const MatchableImage b = WithDescriptors(rows_b);
  for (const int k : {3, 45}) {
    SCOPED_TRACE(k);
    const ExhaustiveCandidates c = ExhaustiveSearch(a, b, k);
    ASSERT_EQ(c.k, k);
    ExpectNearestLists(rows_a, rows_b, k, c.row_index, c.row_distance);
    ExpectNearestLists(rows_b, rows_a, k, c.col_index, c.col_distance);
  }
}

TEST(ExhaustiveSearch, EmptyImageGivesEmptyLists) {
  std::mt19937 rng(1);
  const MatchableImage a = WithDescriptors(RandomRows(5, &rng));
  const MatchableImage none = WithDescriptors({});
  const ExhaustiveCandidates c = ExhaustiveSearch(a, none, 2);
  EXPECT_EQ(c.row_index, std::vector<int>(10, -1));
  EXPECT_TRUE(c.col_index.empty());
}

TEST(SelectCandidate, MaximumDistanceRatioTestAndItsLowerBound) {
  const auto all = [](int) { return true; };
  const float max_d2 = 1000.0f;
  const float ratio2 = 0.64f;  // ratio 0.8
  bool ratio_rejected = true;
  {
    // 100 < 0.64 * 200: the best.
    const int index[3] = {4, 7, 9};
    const float dist[3] = {100.0f, 200.0f, 400.0f};
    EXPECT_EQ(
        SelectCandidate(index, dist, 3, max_d2, ratio2, all, &ratio_rejected),
        4);
    EXPECT_FALSE(ratio_rejected);
  }
  {
    // 100 >= 0.64 * 150: ambiguous; without 7 the second is 400: accepted.
    const int index[3] = {4, 7, 9};
    const float dist[3] = {100.0f, 150.0f, 400.0f};
    EXPECT_EQ(
        SelectCandidate(index, dist, 3, max_d2, ratio2, all, &ratio_rejected),
        -1);
    EXPECT_TRUE(ratio_rejected);
    EXPECT_EQ(SelectCandidate(
                  index,
                  dist,
                  3,
                  max_d2,
                  ratio2,
                  [](int j) { return j != 7; },
                  &ratio_rejected),
              4);
    EXPECT_FALSE(ratio_rejected);
    // Only 4 allowed, the list full: the k-th distance 400 bounds the
    // second from below (100 < 256: accepted); with the k-th 150 the bound
    // rejects.
    const auto only4 = [](int j) { return j == 4; };
    EXPECT_EQ(
        SelectCandidate(index, dist, 3, max_d2, ratio2, only4, &ratio_rejected),
        4);
    const float close[3] = {100.0f, 120.0f, 150.0f};
    EXPECT_EQ(SelectCandidate(
                  index, close, 3, max_d2, ratio2, only4, &ratio_rejected),
              -1);
    EXPECT_TRUE(ratio_rejected);
  }
  {
    // A single candidate in all the other image: no second, no ratio test.
    const int index[3] = {5, -1, -1};
    const float inf = std::numeric_limits<float>::infinity();
    const float dist[3] = {900.0f, inf, inf};
    EXPECT_EQ(
        SelectCandidate(index, dist, 3, max_d2, ratio2, all, &ratio_rejected),
        5);
    // Beyond the maximum distance: none, and not for the ratio.
    const float far[3] = {1001.0f, inf, inf};
    EXPECT_EQ(
        SelectCandidate(index, far, 3, max_d2, ratio2, all, &ratio_rejected),
        -1);
    EXPECT_FALSE(ratio_rejected);
    // None allowed.
    EXPECT_EQ(SelectCandidate(
                  index,
                  dist,
                  3,
                  max_d2,
                  ratio2,
                  [](int) { return false; },
                  &ratio_rejected),
              -1);
    EXPECT_FALSE(ratio_rejected);
  }
}

// Image 1: a0 = 10 e0, a1 = 11 e0; image 2: b0 = 12 e0, b1 = 100 e1.
// Squared distances: a0-b0 4, a1-b0 1, a0-b1 10100, a1-b1 10121. Both rows
// choose b0 (4 < 0.64 * 10100, 1 < 0.64 * 10121); column b0 chooses a1
// (1 < 0.64 * 4), so a0-b0 fails the mutual check and a1-b0 is the one
// match.
TEST(SelectMutual, MutualCheckAndFilter) {
  std::vector<int> a0(128, 0), a1(128, 0), b0(128, 0), b1(128, 0);
  a0[0] = 10;
  a1[0] = 11;
  b0[0] = 12;
  b1[1] = 100;
  const ExhaustiveCandidates c =
      ExhaustiveSearch(WithDescriptors({a0, a1}), WithDescriptors({b0, b1}), 2);
  MatchingOptions options;  // ratio 0.8, angle 0.7 rad: max_d2 123,300
  PairMatchStats stats;
  const auto all = [](int, int) { return true; };
  EXPECT_EQ(SelectMutual(c, options, all, &stats),
            (std::vector<FeatureMatch>{{1, 0}}));
  EXPECT_EQ(stats.num_mutual_rejected, 1);
  EXPECT_EQ(stats.num_putative, 1);
  EXPECT_EQ(stats.num_no_candidate, 0);
  EXPECT_EQ(stats.num_ratio_rejected, 0);

  options.mutual_check = false;
  EXPECT_EQ(SelectMutual(c, options, all, &stats),
            (std::vector<FeatureMatch>{{0, 0}, {1, 0}}));
  EXPECT_EQ(stats.num_mutual_rejected, 0);
  EXPECT_EQ(stats.num_putative, 2);

  // Without a1-b0, a1's best allowed is b1 (10121), alone in the allowed
  // part of its full list: the bound is the k-th distance 10121 itself,
  // 10121 >= 0.64 * 10121, ratio rejected. a0 keeps b0 (no mutual check).
  const auto no_a1_b0 = [](int i, int j) { return !(i == 1 && j == 0); };
  EXPECT_EQ(SelectMutual(c, options, no_a1_b0, &stats),
            (std::vector<FeatureMatch>{{0, 0}}));
  EXPECT_EQ(stats.num_ratio_rejected, 1);
  EXPECT_EQ(stats.num_putative, 1);

  // A maximum angle of 0.001 rad (max_d2 0.26): nothing is near enough.
  options.max_descriptor_angle_rad = 0.001;
  EXPECT_TRUE(SelectMutual(c, options, all, &stats).empty());
  EXPECT_EQ(stats.num_no_candidate, 2);
}

}  // namespace
}  // namespace aat
