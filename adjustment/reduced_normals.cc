// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/reduced_normals.h"

#include "core/logging.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aat {

ReducedNormalMatrix::ReducedNormalMatrix(std::vector<int> block_sizes)
    : block_sizes_(std::move(block_sizes)) {
  block_offsets_.reserve(block_sizes_.size());
  for (int size : block_sizes_) {
    THROW_CHECK_GT(size, 0);
    block_offsets_.push_back(num_columns_);
    num_columns_ += size;
  }
}

double* ReducedNormalMatrix::Block(int a, int b) {
  THROW_CHECK_LE(a, b);
  const auto [it, inserted] = index_.try_emplace(Key(a, b), values_.size());
  if (inserted)
    values_.resize(values_.size() + block_sizes_[a] * block_sizes_[b], 0.0);
  return values_.data() + it->second;
}

const double* ReducedNormalMatrix::FindBlock(int a, int b) const {
  const auto it = index_.find(Key(a, b));
  return it == index_.end() ? nullptr : values_.data() + it->second;
}

ReducedNormalMatrix ReducedNormalMatrix::InverseOnPattern(
    const InverseSubset& inverse) const {
  THROW_CHECK_EQ(inverse.Size(), num_columns_);
  ReducedNormalMatrix q(block_sizes_);
  q.index_ = index_;
  q.values_.resize(values_.size());
  for (const auto& [key, offset] : index_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    const int rows = block_sizes_[a], cols = block_sizes_[b];
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        q.values_[offset + i * cols + j] =
            inverse(block_offsets_[a] + i, block_offsets_[b] + j);
      }
    }
  }
  return q;
}

Eigen::MatrixXd ReducedNormalMatrix::Gather(
    const std::vector<int>& blocks) const {
  int n = 0;
  std::vector<int> local_offset;
  for (int b : blocks) {
    local_offset.push_back(n);
    n += block_sizes_[b];
  }
  Eigen::MatrixXd out(n, n);
  for (size_t i = 0; i < blocks.size(); ++i) {
    for (size_t j = i; j < blocks.size(); ++j) {
      const int a = blocks[i], b = blocks[j];
      THROW_CHECK_LT(a, b + 1);
      const double* block = FindBlock(a, b);
      THROW_CHECK_MSG(block != nullptr, "block pair outside the pattern");
      const int rows = block_sizes_[a], cols = block_sizes_[b];
      const Eigen::Map<
          const Eigen::
              Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
          m(block, rows, cols);
      out.block(local_offset[i], local_offset[j], rows, cols) = m;
      if (i != j)
        out.block(local_offset[j], local_offset[i], cols, rows) = m.transpose();
    }
  }
  return out;
}

void ReducedNormalMatrix::Add(int block_a,
                              int block_b,
                              const Eigen::MatrixXd& m) {
  THROW_CHECK(block_a >= 0 && block_a < NumBlocks());
  THROW_CHECK(block_b >= 0 && block_b < NumBlocks());
  const bool swap = block_a > block_b;
  const int a = swap ? block_b : block_a;
  const int b = swap ? block_a : block_b;
  const int rows = block_sizes_[a], cols = block_sizes_[b];
  Eigen::Map<
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      target(Block(a, b), rows, cols);
  if (swap) {
    THROW_CHECK(m.rows() == cols && m.cols() == rows);
    target += m.transpose();
  } else {
    THROW_CHECK(m.rows() == rows && m.cols() == cols);
    target += m;
    // A diagonal block receives both S(a, b) and S(b, a) from Add(a, a) in
    // one call: the caller passes the full symmetric block.
  }
}

void ReducedNormalMatrix::Touch(int block_a, int block_b) {
  Block(std::min(block_a, block_b), std::max(block_a, block_b));
}

void ReducedNormalMatrix::Merge(const ReducedNormalMatrix& other) {
  THROW_CHECK(other.block_sizes_ == block_sizes_);
  for (const auto& [key, offset] : other.index_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    double* target = Block(a, b);
    const int n = block_sizes_[a] * block_sizes_[b];
    for (int i = 0; i < n; ++i) target[i] += other.values_[offset + i];
  }
}

Eigen::SparseMatrix<double> ReducedNormalMatrix::ToSparse() const {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(2 * values_.size());
  for (const auto& [key, offset] : index_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    const int rows = block_sizes_[a], cols = block_sizes_[b];
    const int ra = block_offsets_[a], cb = block_offsets_[b];
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) {
        const double v = values_[offset + i * cols + j];
        triplets.emplace_back(ra + i, cb + j, v);
        if (a != b) triplets.emplace_back(cb + j, ra + i, v);
      }
    }
  }
  Eigen::SparseMatrix<double> s(num_columns_, num_columns_);
  s.setFromTriplets(triplets.begin(), triplets.end());
  return s;
}

Eigen::MatrixXd ReducedNormalMatrix::ToDense() const {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(num_columns_, num_columns_);
  for (const auto& [key, offset] : index_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    const int rows = block_sizes_[a], cols = block_sizes_[b];
    const Eigen::Map<
        const Eigen::
            Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        block(values_.data() + offset, rows, cols);
    s.block(block_offsets_[a], block_offsets_[b], rows, cols) = block;
    if (a != b)
      s.block(block_offsets_[b], block_offsets_[a], cols, rows) =
          block.transpose();
  }
  return s;
}

std::vector<double> SparseInverseOnPattern(
    const Eigen::SparseMatrix<double>& lower_factor) {
  const Eigen::SparseMatrix<double>& l = lower_factor;
  THROW_CHECK(l.isCompressed());
  const int n = static_cast<int>(l.cols());
  const int* outer = l.outerIndexPtr();
  const int* inner = l.innerIndexPtr();
  const double* value = l.valuePtr();
  for (int j = 0; j < n; ++j) {
    THROW_CHECK_MSG(outer[j] < outer[j + 1] && inner[outer[j]] == j,
                    "factor column without its diagonal first");
    for (int p = outer[j] + 1; p < outer[j + 1]; ++p) {
      THROW_CHECK_MSG(inner[p] > inner[p - 1], "factor rows not sorted");
    }
  }
  std::vector<double> z(l.nonZeros(), 0.0);
  std::vector<int> position(n, -1);  // row -> index in the current column
  std::vector<double> y;
  for (int j = n - 1; j >= 0; --j) {
    const int begin = outer[j] + 1, end = outer[j + 1];
    const int m = end - begin;
    const double d = value[outer[j]];
    THROW_CHECK_GT(d, 0.0);
    for (int a = 0; a < m; ++a) position[inner[begin + a]] = a;
    // y = Z(R, R) l_R over the pattern R of column j (below the diagonal).
    // For k in R, {i in R : i > k} lies in the pattern of column k.
    y.assign(m, 0.0);
    for (int a = 0; a < m; ++a) {
      const int k = inner[begin + a];
      const double lk = value[begin + a];
      y[a] += z[outer[k]] * lk;
      for (int p = outer[k] + 1; p < outer[k + 1]; ++p) {
        const int b = position[inner[p]];
        if (b < 0) continue;
        y[b] += z[p] * lk;
        y[a] += z[p] * value[begin + b];
      }
    }
    double diagonal = 1.0 / (d * d);
    for (int a = 0; a < m; ++a) {
      z[begin + a] = -y[a] / d;
      diagonal += value[begin + a] * y[a] / (d * d);
    }
    z[outer[j]] = diagonal;
    for (int a = 0; a < m; ++a) position[inner[begin + a]] = -1;
  }
  return z;
}

InverseSubset InverseSubset::FromDense(Eigen::MatrixXd inverse) {
  THROW_CHECK_EQ(inverse.rows(), inverse.cols());
  InverseSubset q;
  q.size_ = static_cast<int>(inverse.rows());
  q.dense_ = std::move(inverse);
  return q;
}

InverseSubset InverseSubset::FromCholeskyFactor(
    const Eigen::SparseMatrix<double>& lower_factor,
    const std::vector<int>& perm,
    const Eigen::VectorXd& scale) {
  const int n = static_cast<int>(lower_factor.cols());
  THROW_CHECK_EQ(static_cast<int>(perm.size()), n);
  THROW_CHECK(scale.size() == 0 || scale.size() == n);
  InverseSubset q;
  q.size_ = n;
  q.z_ = SparseInverseOnPattern(lower_factor);
  q.col_start_.assign(lower_factor.outerIndexPtr(),
                      lower_factor.outerIndexPtr() + n + 1);
  q.row_index_.assign(lower_factor.innerIndexPtr(),
                      lower_factor.innerIndexPtr() + lower_factor.nonZeros());
  q.perm_ = perm;
  q.scale_ = scale.size() == n ? scale : Eigen::VectorXd::Ones(n);
  return q;
}

double InverseSubset::operator()(int a, int b) const {
  THROW_CHECK(a >= 0 && a < size_ && b >= 0 && b < size_);
  if (dense_.size() > 0) return dense_(a, b);
  const int pa = perm_[a], pb = perm_[b];
  const int row = std::max(pa, pb), col = std::min(pa, pb);
  const auto first = row_index_.begin() + col_start_[col];
  const auto last = row_index_.begin() + col_start_[col + 1];
  const auto it = std::lower_bound(first, last, row);
  THROW_CHECK_MSG(it != last && *it == row,
                  "inverse entry outside the factor's pattern");
  return scale_[a] * scale_[b] * z_[it - row_index_.begin()];
}

Eigen::MatrixXd InverseSubset::Block(int row,
                                     int rows,
                                     int col,
                                     int cols) const {
  if (dense_.size() > 0) return dense_.block(row, col, rows, cols);
  Eigen::MatrixXd out(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) out(i, j) = (*this)(row + i, col + j);
  }
  return out;
}

Eigen::MatrixXd InverseSubset::DenseTimes(const Eigen::MatrixXd& b) const {
  THROW_CHECK(IsDense());
  THROW_CHECK_EQ(b.rows(), size_);
  if (size_ == 0) return Eigen::MatrixXd(0, b.cols());
  return dense_ * b;
}

}  // namespace aat
