// SPDX-License-Identifier: BSD-3-Clause
// The body of DescriptorDots (descriptor_dots.h), included by
// descriptor_dots.cc and descriptor_dots_avx2.cc with AAT_DOTS_KERNEL set to
// the function's name. Nothing of Eigen crosses the function's boundary:
// plain pointers in, unaligned maps inside.
#include <Eigen/Core>

namespace aat::internal {

void AAT_DOTS_KERNEL(const float* a, int m, const float* b, int n, int dim,
                     float* dots) {
  using RowMajor =
      Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> am(a, m, dim);
  const Eigen::Map<const RowMajor> bm(b, n, dim);
  Eigen::Map<RowMajor> out(dots, m, n);
  out.noalias() = am * bm.transpose();
}

}  // namespace aat::internal
