// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The dot products of two sets of descriptors, the heart of the exhaustive
// search (matcher.cc): dots = a b^T, a m x dim, b n x dim, dots m x n, all
// row-major and contiguous.
//
// Eigen's GEMM does the work. Compiled for the baseline x86-64 (SSE2) it runs
// at half the speed of the same code compiled for AVX2 + FMA (7,600 x 7,600
// SIFT descriptors: 0.46 s against 0.23 s on one core of the development
// machine), and Debian builds for the baseline. So the kernel is compiled
// twice, the second time with -mavx2 -mfma in a translation unit of its own
// (descriptor_dots_avx2.cc) whose Eigen lives in a renamed namespace, so
// that none of its AVX instantiations can stand in for the baseline ones
// elsewhere (one definition rule). The CPU is asked at run time which one
// it can run. For integer-valued descriptors whose dot products stay below
// 2^24 (SIFT's, at most 128 x 255^2 < 2^23) every product and sum is exact
// in float, so both give the same bits.

namespace aat {

void DescriptorDots(
    const float* a, int m, const float* b, int n, int dim, float* dots);

// True when DescriptorDots runs the AVX2 + FMA kernel.
bool DescriptorDotsUseAvx2();

namespace internal {
void DescriptorDotsBaseline(
    const float* a, int m, const float* b, int n, int dim, float* dots);
// Only where the build has it (AAT_HAVE_AVX2_DOTS) and the CPU runs it.
void DescriptorDotsAvx2(
    const float* a, int m, const float* b, int n, int dim, float* dots);
}  // namespace internal

}  // namespace aat
