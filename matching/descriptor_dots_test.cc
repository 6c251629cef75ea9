// SPDX-License-Identifier: BSD-3-Clause
// DescriptorDots (descriptor_dots.h) against dot products summed in 64-bit
// integers: exact for SIFT-like descriptors, on both kernels, for sizes that
// are not multiples of any packet or block.
#include "matching/descriptor_dots.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

namespace aat {
namespace {

std::vector<float> RandomDescriptors(int n, int dim, std::mt19937* rng) {
  std::uniform_int_distribution<int> value(0, 255);
  std::vector<float> d(static_cast<size_t>(n) * dim);
  for (float& v : d) v = static_cast<float>(value(*rng));
  return d;
}

std::vector<float> IntegerDots(const std::vector<float>& a,
                               int m,
                               const std::vector<float>& b,
                               int n,
                               int dim) {
  std::vector<float> out(static_cast<size_t>(m) * n);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) {
      int64_t sum = 0;
      for (int k = 0; k < dim; ++k) {
        sum += static_cast<int64_t>(a[i * dim + k]) *
               static_cast<int64_t>(b[j * dim + k]);
      }
      out[static_cast<size_t>(i) * n + j] = static_cast<float>(sum);
    }
  }
  return out;
}

TEST(DescriptorDots, ExactOnBothKernels) {
  std::printf("[ kernel  ] AVX2 + FMA %s\n",
              DescriptorDotsUseAvx2() ? "in use" : "not available");
  std::mt19937 rng(7);
  for (const auto& [m, n] :
       {std::pair{1, 1}, std::pair{37, 513}, std::pair{130, 61}}) {
    const int dim = 128;
    const std::vector<float> a = RandomDescriptors(m, dim, &rng);
    const std::vector<float> b = RandomDescriptors(n, dim, &rng);
    const std::vector<float> expected = IntegerDots(a, m, b, n, dim);
    std::vector<float> dots(expected.size(), -1.0f);
    DescriptorDots(a.data(), m, b.data(), n, dim, dots.data());
    EXPECT_EQ(dots, expected) << m << " x " << n;
    std::fill(dots.begin(), dots.end(), -1.0f);
    internal::DescriptorDotsBaseline(
        a.data(), m, b.data(), n, dim, dots.data());
    EXPECT_EQ(dots, expected) << m << " x " << n;
    if (DescriptorDotsUseAvx2()) {
      std::fill(dots.begin(), dots.end(), -1.0f);
      internal::DescriptorDotsAvx2(a.data(), m, b.data(), n, dim, dots.data());
      EXPECT_EQ(dots, expected) << m << " x " << n;
    }
  }
}

// The largest SIFT dot product, 128 x 255^2, stays exact.
TEST(DescriptorDots, LargestSiftProduct) {
  const std::vector<float> a(128, 255.0f);
  float dot = 0.0f;
  DescriptorDots(a.data(), 1, a.data(), 1, 128, &dot);
  EXPECT_EQ(dot, 128.0f * 255.0f * 255.0f);
}

}  // namespace
}  // namespace aat
