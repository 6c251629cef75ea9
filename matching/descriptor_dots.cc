// SPDX-License-Identifier: BSD-3-Clause
#include "matching/descriptor_dots.h"

#define AAT_DOTS_KERNEL DescriptorDotsBaseline
#include "matching/descriptor_dots_kernel.inc"

namespace aat {

bool DescriptorDotsUseAvx2() {
#if defined(AAT_HAVE_AVX2_DOTS)
  static const bool use =
      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return use;
#else
  return false;
#endif
}

void DescriptorDots(
    const float* a, int m, const float* b, int n, int dim, float* dots) {
#if defined(AAT_HAVE_AVX2_DOTS)
  if (DescriptorDotsUseAvx2()) {
    internal::DescriptorDotsAvx2(a, m, b, n, dim, dots);
    return;
  }
#endif
  internal::DescriptorDotsBaseline(a, m, b, n, dim, dots);
}

}  // namespace aat
