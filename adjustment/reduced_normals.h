// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The reduced normal matrix of a bundle adjustment (object points eliminated
// by the Schur complement) and the entries of its inverse that the precision
// and blunder analysis needs.
//
// ReducedNormalMatrix accumulates S = N_cc - N_cp N_pp^-1 N_pc block-wise
// over "column blocks" (the parameter blocks of orientation and calibration):
// only the block pairs that occur are stored, so a block of thousands of
// images, where an image shares points with a few dozen neighbours, needs
// memory proportional to its neighbourhood, not to the square of its size.
//
// InverseSubset holds Q = S^-1 for the entries needed: either all of them
// (dense inverse, small problems) or the entries on the sparsity pattern of
// the Cholesky factor (Takahashi's recursion, Takahashi, Fagan and Chen
// 1973; Erisman and Tinney 1975), which contains every pair of parameters
// that share an observation or an object point: exactly the pairs the
// standard deviations, correlations, redundancy numbers and point
// covariances need. Asking for an entry outside the pattern is a broken
// invariant (THROW_CHECK).

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace aat {

class ReducedNormalMatrix {
 public:
  // `block_sizes[b]`: tangent size of column block b; scalar columns are
  // numbered block after block.
  explicit ReducedNormalMatrix(std::vector<int> block_sizes);

  int NumBlocks() const { return static_cast<int>(block_sizes_.size()); }
  int NumColumns() const { return num_columns_; }
  int BlockSize(int b) const { return block_sizes_[b]; }
  int BlockOffset(int b) const { return block_offsets_[b]; }

  // S(a, b) += m (size_a x size_b) and S(b, a) += m^T when a != b.
  void Add(int block_a, int block_b, const Eigen::MatrixXd& m);
  // Declares the pair (a, b) without adding to it (a structural entry:
  // its inverse entry is wanted even if S(a, b) is zero).
  void Touch(int block_a, int block_b);
  // Adds `other` (same block sizes) into this.
  void Merge(const ReducedNormalMatrix& other);

  // A matrix of the same block pattern holding the entries of `inverse`
  // (every pair of this pattern must be in the inverse's subset).
  ReducedNormalMatrix InverseOnPattern(
      const class InverseSubset& inverse) const;
  // The dense symmetric matrix over the given blocks (ascending, each pair
  // in the pattern), in their order; THROW_CHECK on a missing pair.
  Eigen::MatrixXd Gather(const std::vector<int>& blocks) const;

  // The symmetric matrix, both triangles; structural entries kept as zeros.
  Eigen::SparseMatrix<double> ToSparse() const;
  Eigen::MatrixXd ToDense() const;

 private:
  static uint64_t Key(int a, int b) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) |
           static_cast<uint32_t>(b);
  }
  double* Block(int a, int b);                  // a <= b, created on demand
  const double* FindBlock(int a, int b) const;  // a <= b; nullptr if absent

  std::vector<int> block_sizes_;
  std::vector<int> block_offsets_;
  int num_columns_ = 0;
  std::unordered_map<uint64_t, size_t> index_;  // (a <= b) -> values_ offset
  std::vector<double> values_;                  // row-major blocks
};

// Entries of the inverse of a symmetric positive definite matrix.
class InverseSubset {
 public:
  // All entries, from a dense inverse.
  static InverseSubset FromDense(Eigen::MatrixXd inverse);
  // Entries on the pattern of the Cholesky factor L L^T = P (D A D) P^T of
  // the scaled matrix, where L is lower triangular with sorted row indices
  // and the diagonal first in each column (Eigen's SimplicialLLT layout),
  // `perm[i]` is the row of row i in P (D A D) P^T and D = diag(scale)
  // (empty: identity). The entries are those of A^-1 = D (D A D)^-1 D.
  static InverseSubset FromCholeskyFactor(
      const Eigen::SparseMatrix<double>& lower_factor,
      const std::vector<int>& perm,
      const Eigen::VectorXd& scale);

  int Size() const { return size_; }
  bool IsDense() const { return dense_.size() > 0 || size_ == 0; }
  // Q(a, b); THROW_CHECK that it is in the subset.
  double operator()(int a, int b) const;
  // Q over rows [row, row + rows) and columns [col, col + cols).
  Eigen::MatrixXd Block(int row, int rows, int col, int cols) const;
  // Q b (Size() rows); THROW_CHECK that the subset is dense.
  Eigen::MatrixXd DenseTimes(const Eigen::MatrixXd& b) const;

 private:
  int size_ = 0;
  Eigen::MatrixXd dense_;
  // Sparse form: Z on the pattern of L (CSC, lower), the permutation and the
  // scale.
  std::vector<int> col_start_;
  std::vector<int> row_index_;
  std::vector<double> z_;
  std::vector<int> perm_;
  Eigen::VectorXd scale_;
};

// Takahashi's recursion: Z = (L L^T)^-1 on the pattern of L (lower, CSC,
// sorted rows, diagonal first in each column). Returns the values of Z in
// the order of L's values.
std::vector<double> SparseInverseOnPattern(
    const Eigen::SparseMatrix<double>& lower_factor);

}  // namespace aat
