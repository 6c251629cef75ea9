// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/reduced_normals.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <gtest/gtest.h>

#include <random>

namespace aat {
namespace {

// A block-sparse SPD matrix shaped like a reduced camera matrix: `n` image
// blocks of 6 on a strip-like neighbourhood (each image coupled to the next
// `band` images and to the image `stride` ahead, as in the next strip) plus
// `c` dense calibration columns coupled to everything.
ReducedNormalMatrix RandomReducedMatrix(
    int n, int band, int stride, int c, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<int> sizes(n, 6);
  sizes.push_back(c);
  ReducedNormalMatrix s(sizes);
  auto random_jacobian = [&](int rows, int cols) {
    Eigen::MatrixXd j(rows, cols);
    for (int i = 0; i < rows; ++i)
      for (int k = 0; k < cols; ++k) j(i, k) = normal(rng);
    return j;
  };
  auto add_observation = [&](const std::vector<int>& blocks) {
    int cols = 0;
    for (int b : blocks) cols += sizes[b];
    const Eigen::MatrixXd j = random_jacobian(cols + 2, cols);
    const Eigen::MatrixXd jtj = j.transpose() * j;
    int ra = 0;
    for (int a : blocks) {
      int rb = 0;
      for (int b : blocks) {
        if (a <= b) s.Add(a, b, jtj.block(ra, rb, sizes[a], sizes[b]));
        rb += sizes[b];
      }
      ra += sizes[a];
    }
  };
  for (int i = 0; i < n; ++i) {
    for (int k = 1; k <= band && i + k < n; ++k) add_observation({i, i + k, n});
    if (i + stride < n) add_observation({i, i + stride, n});
  }
  return s;
}

TEST(ReducedNormalMatrix, DenseAndSparseFormsAgreeAndAreSymmetric) {
  const ReducedNormalMatrix s = RandomReducedMatrix(12, 2, 5, 4, 1);
  const Eigen::MatrixXd dense = s.ToDense();
  const Eigen::MatrixXd from_sparse = Eigen::MatrixXd(s.ToSparse());
  EXPECT_EQ((dense - from_sparse).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((dense - dense.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

// Takahashi's recursion against the dense inverse (Eigen's LLT), with a
// fill-reducing permutation and a diagonal scaling as the adjuster uses it.
TEST(InverseSubset, TakahashiEntriesEqualTheDenseInverse) {
  const ReducedNormalMatrix s = RandomReducedMatrix(60, 3, 20, 9, 2);
  const Eigen::SparseMatrix<double> a = s.ToSparse();
  const Eigen::MatrixXd a_dense = Eigen::MatrixXd(a);
  const Eigen::MatrixXd inverse =
      a_dense.llt().solve(Eigen::MatrixXd::Identity(a.rows(), a.cols()));

  Eigen::VectorXd d = a_dense.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::SparseMatrix<double> scaled =
      d.asDiagonal() * a * d.asDiagonal();
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>,
                       Eigen::Lower,
                       Eigen::AMDOrdering<int>>
      llt(scaled);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::SparseMatrix<double> l = llt.matrixL().nestedExpression();
  std::vector<int> perm(llt.permutationP().indices().data(),
                        llt.permutationP().indices().data() + a.rows());
  const InverseSubset q = InverseSubset::FromCholeskyFactor(l, perm, d);
  EXPECT_FALSE(q.IsDense());

  // Every entry where A is structurally non-zero is in the subset (the
  // pattern of L contains A's); all of them equal the dense inverse.
  int checked = 0;
  for (int k = 0; k < a.outerSize(); ++k) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, k); it; ++it) {
      const double expected = inverse(it.row(), it.col());
      EXPECT_NEAR(q(static_cast<int>(it.row()), static_cast<int>(it.col())),
                  expected,
                  1e-10 * std::abs(inverse.diagonal().maxCoeff()));
      ++checked;
    }
  }
  EXPECT_EQ(checked, a.nonZeros());
  // The calibration block (last 9 columns), as Block().
  const int c0 = static_cast<int>(a.rows()) - 9;
  EXPECT_LT((q.Block(c0, 9, c0, 9) - inverse.block(c0, c0, 9, 9))
                .cwiseAbs()
                .maxCoeff(),
            1e-10 * inverse.diagonal().maxCoeff());
}

TEST(InverseSubset, EntryOutsideThePatternIsABrokenInvariant) {
  // Tridiagonal: L is bidiagonal, (0, 2) is outside its pattern.
  Eigen::SparseMatrix<double> a(3, 3);
  std::vector<Eigen::Triplet<double>> t = {{0, 0, 4},
                                           {1, 1, 4},
                                           {2, 2, 4},
                                           {0, 1, 1},
                                           {1, 0, 1},
                                           {1, 2, 1},
                                           {2, 1, 1}};
  a.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>,
                       Eigen::Lower,
                       Eigen::NaturalOrdering<int>>
      llt(a);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::SparseMatrix<double> l = llt.matrixL().nestedExpression();
  const InverseSubset q = InverseSubset::FromCholeskyFactor(l, {0, 1, 2}, {});
  const Eigen::Matrix3d inverse = Eigen::Matrix3d(Eigen::MatrixXd(a)).inverse();
  EXPECT_NEAR(q(1, 2), inverse(1, 2), 1e-14);
  EXPECT_NEAR(q(0, 0), inverse(0, 0), 1e-14);
  EXPECT_THROW(q(0, 2), std::exception);
}

}  // namespace
}  // namespace aat
