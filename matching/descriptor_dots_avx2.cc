// SPDX-License-Identifier: BSD-3-Clause
// DescriptorDots for AVX2 + FMA (descriptor_dots.h), compiled with -mavx2
// -mfma. This translation unit includes no other header of the project, and
// Eigen is renamed before it is included: its templates, instantiated here
// with AVX instructions, get names of their own.
#define Eigen aat_eigen_avx2
#define AAT_DOTS_KERNEL DescriptorDotsAvx2
#include "matching/descriptor_dots_kernel.inc"
