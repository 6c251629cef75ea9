// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/normal_analysis.h"

#include "adjustment/adjustment_state.h"
#include "adjustment/initial_values.h"
#include "adjustment/reduced_normals.h"
#include "adjustment/reprojection_cost_function.h"
#include "core/logging.h"
#include "core/parallel.h"
#include "core/timer.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace aat {
namespace internal {
namespace {

// Whether an analysis keeps what several-per-round data snooping needs: the
// candidates' rows (NormalAnalysis::candidate_rows) and the sparse factor.
bool KeepsSnoopingRows(const BundleAdjustmentOptions& options) {
  return options.data_snooping && options.snoop_several_per_round;
}

// Names the parameters of a null-space direction: calibration parameters by
// name (largest first), orientation parameters of images counted by kind
// ("24 images' X0").
std::string DescribeNullVector(const Eigen::VectorXd& v,
                               const std::vector<std::string>& names) {
  const double max_abs = v.cwiseAbs().maxCoeff();
  std::vector<int> calibration;
  std::map<std::string, int> eo_kinds;
  for (int k = 0; k < v.size(); ++k) {
    if (std::abs(v[k]) < 0.1 * max_abs) continue;
    const std::string& name = names[k];
    const size_t dot = name.rfind('.');
    const bool is_eo = dot != std::string::npos && name.rfind("strip", 0) != 0;
    if (is_eo) {
      ++eo_kinds[name.substr(dot + 1)];
    } else {
      calibration.push_back(k);
    }
  }
  std::sort(calibration.begin(), calibration.end(), [&v](int a, int b) {
    return std::abs(v[a]) > std::abs(v[b]);
  });
  std::vector<std::string> parts;
  for (size_t k = 0; k < calibration.size() && k < 6; ++k) {
    parts.push_back(names[calibration[k]]);
  }
  if (calibration.size() > 6) {
    parts.push_back(std::to_string(calibration.size() - 6) + " more");
  }
  for (const auto& [kind, count] : eo_kinds) {
    parts.push_back(std::to_string(count) + " images' " + kind);
  }
  std::ostringstream msg;
  msg << "rank deficient: ";
  for (size_t k = 0; k < parts.size(); ++k)
    msg << (k > 0 ? " vs " : "") << parts[k];
  msg << " not separable";
  return msg.str();
}

// The whitened Jacobian of a set of observations: point part (rows x 3)
// and the part of the column blocks they touch (rows x k, local order).
struct Local {
  std::vector<int> blocks;    // column block indices, ascending
  std::vector<int> offsets;   // local column offsets
  std::vector<int> columns;   // global scalar columns
  std::vector<int> obs_rows;  // first row of each observation
  Eigen::MatrixXd jp, jc;
};

// One residual term: its cost function and parameter blocks.
struct Term {
  const ceres::CostFunction* cost = nullptr;
  std::vector<double*> blocks;
};

// AnalyseNormals step by step; the members carry what one step hands to the
// next.
class NormalAnalyser {
 public:
  NormalAnalyser(AdjustmentState* state,
                 NormalAnalysis* analysis,
                 bool want_point_covariance)
      : state_(state),
        analysis_(analysis),
        want_point_covariance_(want_point_covariance),
        num_threads_(std::max(
            1,
            state->options.num_threads > 0
                ? state->options.num_threads
                : static_cast<int>(std::thread::hardware_concurrency()))) {}

  bool Run();

 private:
  // Column blocks: every estimated non-point parameter block, images first;
  // false when there is none.
  bool CollectColumns();
  // Observations grouped by the estimated object point they see (image
  // coordinates, GCP coordinates); the others (GNSS, IMU, priors, images of
  // fixed points) on their own.
  void GroupObservations();
  // Manifold Jacobians (ambient x tangent, row-major) of the column blocks
  // at the current values.
  void ComputePlusJacobians();
  // `point_xyz`: the block whose Jacobian goes to jp (nullptr: none).
  // Thread-safe: evaluates the cost functions directly.
  void EvaluateTerms(const std::vector<Term>& terms,
                     const double* point_xyz,
                     Local* local) const;
  // The observations `obs_indices` of point `point` (-1: none).
  void Evaluate(const std::vector<int>& obs_indices,
                int point,
                Local* local) const;
  // fn(thread, task) for every point (tasks below point_list_.size()) and
  // every other observation; task i runs on thread i % num_threads_, so
  // that the per-thread sums, and the results, are the same in every run.
  void RunParallel(const std::function<void(int, int)>& fn) const;
  // Pass 1: S = sum over points of (N_cc - N_cp N_pp^-1 N_pc) plus the
  // other observations' J^T J, accumulated per thread.
  void ReduceNormals(ReducedNormalMatrix* reduced);
  // Check points: their rays' Jacobians (never part of S), and the pairs of
  // blocks they see declared, so that the inverse has the entries their
  // prediction needs.
  void AddCheckPointJacobians(ReducedNormalMatrix* s);
  // Unit-diagonal scaling, then Cholesky: sparse (AMD ordering, inverse on
  // the factor's pattern) for large blocks, dense for small ones; a failed
  // or ill-conditioned factorisation goes to the eigen-decomposition, which
  // names the rank-deficient directions. Sets analysis_->q.
  bool Invert(const ReducedNormalMatrix& reduced);
  // Pass 2: redundancy numbers r_i = 1 - j_i N^-1 j_i^T; with the points
  // eliminated, j N^-1 j^T = j_p N_pp^-1 j_p^T + g Q_cc g^T where
  // g = j_c - j_p B and B = N_pp^-1 N_pc. Point covariances (unscaled):
  // N_pp^-1 + B Q_cc B^T. `q_blocks`: Q on the block pattern of S (every
  // local gather is a pair of blocks that share an observation or a point).
  void ComputeRedundancy(const ReducedNormalMatrix& q_blocks);
  // Check point predictions (unscaled): (A^T A)^-1 + G Q G^T with
  // G = (A^T A)^-1 A^T B.
  void PredictCheckPoints(const ReducedNormalMatrix& q_blocks);

  AdjustmentState* state_;
  NormalAnalysis* analysis_;
  const bool want_point_covariance_;
  const int num_threads_;
  Clock::time_point timer_ = Clock::now();
  int nc_ = 0;  // non-point columns
  int num_image_column_blocks_ = 0;
  std::vector<int> block_sizes_;
  std::unordered_map<const double*, int> point_of_block_;
  std::vector<std::vector<int>> obs_of_point_;
  std::vector<int> point_list_;
  std::vector<int> other_obs_;
  int num_tasks_ = 0;
  std::unordered_map<const double*, Eigen::MatrixXd> plus_jacobian_;
  std::vector<Eigen::Matrix3d> npp_inv_;  // by point
  int undetermined_points_ = 0;
  std::vector<Local> check_locals_;  // by check point
};

bool NormalAnalyser::Run() {
  if (!CollectColumns()) return false;
  GroupObservations();
  ComputePlusJacobians();
  timer_ = Clock::now();
  ReducedNormalMatrix s(block_sizes_);
  ReduceNormals(&s);
  AddCheckPointJacobians(&s);
  if (!Invert(s)) return false;
  const ReducedNormalMatrix q_blocks = s.InverseOnPattern(analysis_->q);
  s = ReducedNormalMatrix(block_sizes_);
  ComputeRedundancy(q_blocks);
  PredictCheckPoints(q_blocks);
  VLOG(1) << "normal analysis: redundancy and points done at "
          << SecondsSince(timer_) << " s";
  analysis_->ok = true;
  return true;
}

bool NormalAnalyser::CollectColumns() {
  std::vector<std::pair<double*, std::vector<std::string>>> others;
  auto names3 = [](const std::string& prefix, const char* const* axes) {
    return std::vector<std::string>{
        prefix + axes[0], prefix + axes[1], prefix + axes[2]};
  };
  for (ImageBlock& image : state_->images) {
    const std::string& n = image.image->name;
    others.push_back({image.center, {n + ".X0", n + ".Y0", n + ".Z0"}});
    others.push_back({image.rotation, names3(n + ".rotation_", kXyz)});
  }
  const size_t num_image_entries = others.size();
  for (ImageBlock& image : state_->images) {
    others.push_back(
        {image.rate, names3(image.image->name + ".shutter_rate_", kXyz)});
  }
  others.push_back({state_->mounting, names3("boresight_", kRpy)});
  others.push_back({state_->gnss_shift, names3("gnss_shift_", kXyz)});
  others.push_back({state_->lever_arm, names3("lever_arm_", kXyz)});
  others.push_back({state_->time_offset, {"time_offset"}});
  for (CameraBlock& camera : state_->cameras) {
    std::vector<std::string> names;
    for (int i = 0; i < kNumCameraParams; ++i) {
      if (std::binary_search(camera.constant_indices.begin(),
                             camera.constant_indices.end(),
                             i)) {
        continue;
      }
      std::string name = CameraParamName(i);
      if (i <= kParamY0) name = "d" + name;
      names.push_back(name + camera.suffix);
    }
    others.push_back({camera.params, names});
  }
  for (StripBlock& strip : state_->strips) {
    const std::string s = "strip" + std::to_string(strip.id) + ".";
    others.push_back({strip.gnss_shift, names3(s + "gnss_shift_", kXyz)});
    others.push_back({strip.gnss_drift, names3(s + "gnss_drift_", kXyz)});
    others.push_back(
        {strip.attitude_shift, names3(s + "attitude_shift_", kRpy)});
    others.push_back(
        {strip.attitude_drift, names3(s + "attitude_drift_", kRpy)});
  }
  analysis_->columns.clear();
  analysis_->column_names.clear();
  for (size_t e = 0; e < others.size(); ++e) {
    auto& [block, names] = others[e];
    if (!state_->IsEstimatedBlock(block)) continue;
    ColumnBlock column;
    column.block = block;
    column.offset = nc_;
    column.size = state_->problem->ParameterBlockTangentSize(block);
    THROW_CHECK_EQ(column.size, static_cast<int>(names.size()));
    analysis_->column_of_block[block] =
        static_cast<int>(analysis_->columns.size());
    analysis_->columns.push_back(column);
    block_sizes_.push_back(column.size);
    for (const std::string& name : names)
      analysis_->column_names.push_back(name);
    nc_ += column.size;
    if (e < num_image_entries) ++num_image_column_blocks_;
  }
  for (size_t p = 0; p < state_->points.size(); ++p) {
    if (state_->points[p].active &&
        state_->IsEstimatedBlock(state_->points[p].xyz))
      point_of_block_[state_->points[p].xyz] = static_cast<int>(p);
  }
  analysis_->num_point_columns = 3 * static_cast<int>(point_of_block_.size());
  analysis_->num_other_columns = nc_;
  return nc_ > 0;
}

void NormalAnalyser::GroupObservations() {
  obs_of_point_.assign(state_->points.size(), {});
  for (size_t k = 0; k < state_->observations.size(); ++k) {
    const ceres::ResidualBlockId rb =
        state_->observations[k].pass.residual_block;
    if (rb == nullptr) continue;
    std::vector<double*> blocks;
    state_->problem->GetParameterBlocksForResidualBlock(rb, &blocks);
    int point = -1;
    for (double* block : blocks) {
      const auto it = point_of_block_.find(block);
      if (it != point_of_block_.end()) point = it->second;
    }
    if (point < 0) {
      other_obs_.push_back(static_cast<int>(k));
    } else {
      if (obs_of_point_[point].empty()) point_list_.push_back(point);
      obs_of_point_[point].push_back(static_cast<int>(k));
    }
  }
  num_tasks_ = static_cast<int>(point_list_.size() + other_obs_.size());
}

void NormalAnalyser::ComputePlusJacobians() {
  for (const ColumnBlock& column : analysis_->columns) {
    const ceres::Manifold* manifold =
        state_->problem->GetManifold(column.block);
    if (manifold == nullptr) continue;
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> j(
        manifold->AmbientSize(), manifold->TangentSize());
    THROW_CHECK(manifold->PlusJacobian(column.block, j.data()));
    plus_jacobian_[column.block] = j;
  }
  for (const auto& [block, p] : point_of_block_) {
    THROW_CHECK_MSG(
        state_->problem->GetManifold(const_cast<double*>(block)) == nullptr,
        "object points have no manifold");
  }
}

void NormalAnalyser::EvaluateTerms(const std::vector<Term>& terms,
                                   const double* point_xyz,
                                   Local* local) const {
  local->blocks.clear();
  int rows = 0;
  for (const Term& term : terms) {
    for (double* block : term.blocks) {
      const auto it = analysis_->column_of_block.find(block);
      if (it != analysis_->column_of_block.end())
        local->blocks.push_back(it->second);
    }
    rows += term.cost->num_residuals();
  }
  std::sort(local->blocks.begin(), local->blocks.end());
  local->blocks.erase(std::unique(local->blocks.begin(), local->blocks.end()),
                      local->blocks.end());
  local->offsets.clear();
  local->columns.clear();
  int k = 0;
  for (int b : local->blocks) {
    local->offsets.push_back(k);
    const ColumnBlock& column = analysis_->columns[b];
    for (int i = 0; i < column.size; ++i)
      local->columns.push_back(column.offset + i);
    k += column.size;
  }
  local->jp = Eigen::MatrixXd::Zero(rows, point_xyz != nullptr ? 3 : 0);
  local->jc = Eigen::MatrixXd::Zero(rows, k);
  local->obs_rows.clear();
  using RowMajor =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int row = 0;
  for (const Term& term : terms) {
    const ceres::CostFunction* cost = term.cost;
    const int m = cost->num_residuals();
    const std::vector<double*>& blocks = term.blocks;
    std::vector<RowMajor> ambient(blocks.size());
    std::vector<double*> jacobians(blocks.size(), nullptr);
    for (size_t b = 0; b < blocks.size(); ++b) {
      const bool wanted = analysis_->column_of_block.count(blocks[b]) > 0 ||
                          (point_xyz != nullptr && blocks[b] == point_xyz);
      if (!wanted) continue;
      ambient[b].resize(m, cost->parameter_block_sizes()[b]);
      jacobians[b] = ambient[b].data();
    }
    Eigen::VectorXd residuals(m);
    THROW_CHECK(
        cost->Evaluate(blocks.data(), residuals.data(), jacobians.data()));
    for (size_t b = 0; b < blocks.size(); ++b) {
      if (jacobians[b] == nullptr) continue;
      if (point_xyz != nullptr && blocks[b] == point_xyz) {
        local->jp.middleRows(row, m) = ambient[b];
        continue;
      }
      const int index = analysis_->column_of_block.at(blocks[b]);
      const int position = static_cast<int>(
          std::lower_bound(local->blocks.begin(), local->blocks.end(), index) -
          local->blocks.begin());
      const int size = analysis_->columns[index].size;
      const auto pj = plus_jacobian_.find(blocks[b]);
      if (pj == plus_jacobian_.end()) {
        local->jc.block(row, local->offsets[position], m, size) = ambient[b];
      } else {
        local->jc.block(row, local->offsets[position], m, size) =
            ambient[b] * pj->second;
      }
    }
    local->obs_rows.push_back(row);
    row += m;
  }
}

void NormalAnalyser::Evaluate(const std::vector<int>& obs_indices,
                              int point,
                              Local* local) const {
  std::vector<Term> terms(obs_indices.size());
  for (size_t o = 0; o < obs_indices.size(); ++o) {
    const ceres::ResidualBlockId rb =
        state_->observations[obs_indices[o]].pass.residual_block;
    terms[o].cost = state_->problem->GetCostFunctionForResidualBlock(rb);
    state_->problem->GetParameterBlocksForResidualBlock(rb, &terms[o].blocks);
  }
  EvaluateTerms(terms, point >= 0 ? state_->points[point].xyz : nullptr, local);
}

void NormalAnalyser::RunParallel(
    const std::function<void(int, int)>& fn) const {
  ParallelForStatic(num_tasks_, num_threads_, [&fn](int thread, int64_t task) {
    fn(thread, static_cast<int>(task));
  });
}

void NormalAnalyser::ReduceNormals(ReducedNormalMatrix* reduced) {
  npp_inv_.assign(state_->points.size(), Eigen::Matrix3d::Zero());
  std::vector<int> undetermined(num_threads_, 0);
  std::vector<ReducedNormalMatrix> partial(num_threads_,
                                           ReducedNormalMatrix(block_sizes_));
  auto scatter = [&](const Local& local,
                     const Eigen::MatrixXd& s_local,
                     ReducedNormalMatrix* s) {
    for (size_t a = 0; a < local.blocks.size(); ++a) {
      const int sa = analysis_->columns[local.blocks[a]].size;
      for (size_t b = a; b < local.blocks.size(); ++b) {
        const int sb = analysis_->columns[local.blocks[b]].size;
        s->Add(local.blocks[a],
               local.blocks[b],
               s_local.block(local.offsets[a], local.offsets[b], sa, sb));
      }
    }
  };
  RunParallel([&](int thread, int task) {
    Local local;
    if (task < static_cast<int>(point_list_.size())) {
      const int p = point_list_[task];
      Evaluate(obs_of_point_[p], p, &local);
      const Eigen::Matrix3d npp = local.jp.transpose() * local.jp;
      const Eigen::MatrixXd npc = local.jp.transpose() * local.jc;
      Eigen::FullPivLU<Eigen::Matrix3d> lu(npp);
      Eigen::MatrixXd s_local = local.jc.transpose() * local.jc;
      if (lu.isInvertible()) {
        npp_inv_[p] = lu.inverse();
        s_local -= npc.transpose() * npp_inv_[p] * npc;
      } else {
        ++undetermined[thread];
      }
      scatter(local, s_local, &partial[thread]);
    } else {
      const int k = other_obs_[task - point_list_.size()];
      Evaluate({k}, -1, &local);
      scatter(local, local.jc.transpose() * local.jc, &partial[thread]);
    }
  });
  ReducedNormalMatrix& s = partial[0];
  for (int t = 1; t < num_threads_; ++t) s.Merge(partial[t]);
  partial.erase(partial.begin() + 1, partial.end());
  undetermined_points_ = 0;
  for (int u : undetermined) undetermined_points_ += u;
  // The calibration parameters form a dense block of the inverse (their
  // correlation matrix is reported).
  for (int a = num_image_column_blocks_; a < s.NumBlocks(); ++a) {
    for (int b = a; b < s.NumBlocks(); ++b) s.Touch(a, b);
  }
  *reduced = std::move(s);
}

void NormalAnalyser::AddCheckPointJacobians(ReducedNormalMatrix* s) {
  IntersectCheckPoints(state_);
  check_locals_.assign(state_->check_points.size(), Local());
  for (size_t c = 0; c < state_->check_points.size(); ++c) {
    CheckPointBlock& check = state_->check_points[c];
    if (!check.intersected) continue;
    std::vector<std::unique_ptr<ceres::CostFunction>> costs;
    std::vector<Term> terms;
    for (const CheckRay& ray : check.rays) {
      ImageBlock& image = state_->images[ray.image];
      costs.push_back(
          std::make_unique<ReprojectionCostFunction>(ray.xy_mm, ray.sigma_mm));
      terms.push_back({costs.back().get(),
                       {state_->cameras[image.camera].params,
                        image.center,
                        image.rotation,
                        check.xyz.data()}});
    }
    EvaluateTerms(terms, check.xyz.data(), &check_locals_[c]);
    const std::vector<int>& blocks = check_locals_[c].blocks;
    for (size_t a = 0; a < blocks.size(); ++a) {
      for (size_t b = a; b < blocks.size(); ++b) s->Touch(blocks[a], blocks[b]);
    }
  }
  if (undetermined_points_ > 0) {
    state_->Degenerate(std::to_string(undetermined_points_) +
                       " object points are not determined (rank "
                       "deficient)");
  }
  VLOG(1) << "normal analysis: reduced matrix (" << nc_ << " columns) at "
          << SecondsSince(timer_) << " s";
}

bool NormalAnalyser::Invert(const ReducedNormalMatrix& reduced) {
  Eigen::SparseMatrix<double> s_sparse = reduced.ToSparse();
  const Eigen::VectorXd diagonal = s_sparse.diagonal();
  Eigen::VectorXd d(nc_);
  const double max_diag = diagonal.maxCoeff();
  analysis_->unobserved.clear();
  for (int i = 0; i < nc_; ++i) {
    if (!(diagonal[i] > 1e-14 * max_diag)) {
      analysis_->unobserved.push_back(analysis_->column_names[i]);
      d[i] = 1.0;
    } else {
      d[i] = 1.0 / std::sqrt(diagonal[i]);
    }
  }
  for (const std::string& name : analysis_->unobserved) {
    state_->Degenerate(name + " is not determined by the observations");
  }
  s_sparse = d.asDiagonal() * s_sparse * d.asDiagonal();
  analysis_->rank_messages.clear();
  analysis_->factor.reset();
  bool solved = false;
  if (nc_ > state_->options.max_dense_inverse_parameters &&
      analysis_->unobserved.empty()) {
    auto factor =
        std::make_shared<Eigen::SimplicialLLT<Eigen::SparseMatrix<double>,
                                              Eigen::Lower,
                                              Eigen::AMDOrdering<int>>>(
            s_sparse);
    const auto& llt = *factor;
    if (llt.info() == Eigen::Success) {
      const Eigen::SparseMatrix<double> l = llt.matrixL().nestedExpression();
      // Pivots of the unit-diagonal matrix: their spread bounds the
      // condition number from below.
      double min_pivot = std::numeric_limits<double>::infinity();
      double max_pivot = 0.0;
      for (int j = 0; j < nc_; ++j) {
        const double pivot = l.valuePtr()[l.outerIndexPtr()[j]];
        min_pivot = std::min(min_pivot, pivot * pivot);
        max_pivot = std::max(max_pivot, pivot * pivot);
      }
      if (min_pivot > state_->options.rank_tolerance * max_pivot) {
        const auto& indices = llt.permutationP().indices();
        const std::vector<int> perm(indices.data(), indices.data() + nc_);
        VLOG(1) << "normal analysis: sparse factor " << l.nonZeros()
                << " non-zeros at " << SecondsSince(timer_) << " s";
        analysis_->q = InverseSubset::FromCholeskyFactor(l, perm, d);
        // Kept for the hat-matrix entries of several-per-round snooping
        // only (about 20 MB at 1,000 images).
        if (KeepsSnoopingRows(state_->options)) {
          analysis_->factor = factor;
          analysis_->factor_scale = d;
        }
        solved = true;
      }
    }
    if (!solved && nc_ > state_->options.max_covariance_parameters) {
      state_->Degenerate(
          "rank deficient: the reduced normal "
          "matrix (" +
          std::to_string(nc_) +
          " parameters) is singular; too large to "
          "name the "
          "directions (max_covariance_parameters)");
      return false;
    }
  }
  if (!solved) {
    const Eigen::MatrixXd sn = Eigen::MatrixXd(s_sparse);
    s_sparse.resize(0, 0);
    Eigen::MatrixXd qn;
    Eigen::LLT<Eigen::MatrixXd> llt(sn);
    bool full_rank =
        llt.info() == Eigen::Success && analysis_->unobserved.empty();
    // LLT::rcond is an estimate of the reciprocal condition number.
    if (full_rank && !(llt.rcond() > state_->options.rank_tolerance))
      full_rank = false;
    if (full_rank) {
      qn = llt.solve(Eigen::MatrixXd::Identity(nc_, nc_));
    } else {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(sn);
      const Eigen::VectorXd& lambda = eigen.eigenvalues();
      const double lambda_max = lambda.maxCoeff();
      Eigen::VectorXd inv_lambda = Eigen::VectorXd::Zero(nc_);
      int deficiency = 0;
      for (int i = 0; i < nc_; ++i) {
        if (lambda[i] > state_->options.rank_tolerance * lambda_max) {
          inv_lambda[i] = 1.0 / lambda[i];
          continue;
        }
        ++deficiency;
        if (deficiency > 5) continue;
        analysis_->rank_messages.push_back(DescribeNullVector(
            eigen.eigenvectors().col(i), analysis_->column_names));
      }
      if (deficiency > 5) {
        analysis_->rank_messages.push_back(
            "rank deficient by " + std::to_string(deficiency) + " in total");
      }
      for (const std::string& message : analysis_->rank_messages)
        state_->Degenerate(message);
      qn = eigen.eigenvectors() * inv_lambda.asDiagonal() *
           eigen.eigenvectors().transpose();
    }
    analysis_->q =
        InverseSubset::FromDense(d.asDiagonal() * qn * d.asDiagonal());
  }
  s_sparse.resize(0, 0);
  VLOG(1) << "normal analysis: inverse done at " << SecondsSince(timer_)
          << " s";
  return true;
}

void NormalAnalyser::ComputeRedundancy(const ReducedNormalMatrix& q_blocks) {
  state_->point_covariances.assign(state_->points.size(),
                                   Eigen::Matrix3d::Zero());
  state_->point_covariance_valid.assign(state_->points.size(), 0);
  const BundleAdjustmentOptions& options = state_->options;
  const bool keep_candidates = KeepsSnoopingRows(options);
  analysis_->candidate_rows.clear();
  std::mutex candidates_mutex;
  RunParallel([&](int, int task) {
    Local local;
    const bool is_point = task < static_cast<int>(point_list_.size());
    const int p = is_point ? point_list_[task] : -1;
    const std::vector<int> single =
        is_point ? std::vector<int>()
                 : std::vector<int>{other_obs_[task - point_list_.size()]};
    const std::vector<int>& obs_indices = is_point ? obs_of_point_[p] : single;
    Evaluate(obs_indices, p, &local);
    const Eigen::MatrixXd q_sub = q_blocks.Gather(local.blocks);
    Eigen::MatrixXd g = local.jc;
    Eigen::VectorXd jqj = Eigen::VectorXd::Zero(g.rows());
    Eigen::MatrixXd b;
    if (is_point) {
      b = npp_inv_[p] * (local.jp.transpose() * local.jc);
      g -= local.jp * b;
      jqj += (local.jp * npp_inv_[p]).cwiseProduct(local.jp).rowwise().sum();
    }
    jqj += (g * q_sub).cwiseProduct(g).rowwise().sum();
    for (size_t o = 0; o < obs_indices.size(); ++o) {
      Observation& obs = state_->observations[obs_indices[o]];
      obs.pass.has_redundancy = true;
      const int end = o + 1 < obs_indices.size() ? local.obs_rows[o + 1]
                                                 : static_cast<int>(jqj.size());
      for (int i = 0; i < 3 && local.obs_rows[o] + i < end; ++i) {
        obs.pass.redundancy[i] =
            std::clamp(1.0 - jqj[local.obs_rows[o] + i], 0.0, 1.0);
        const double r = obs.pass.redundancy[i];
        obs.pass.normalized[i] = r >= state_->options.min_redundancy_number
                                     ? obs.pass.whitened[i] / std::sqrt(r)
                                     : 0.0;
      }
      const int rows = end - local.obs_rows[o];
      if (!keep_candidates || obs.group == ObservationGroup::TIE_IMAGE ||
          obs.group == ObservationGroup::PRIOR ||
          !(obs.pass.normalized.head(std::min(rows, 3)).cwiseAbs().maxCoeff() >
            options.snooping_threshold)) {
        continue;
      }
      ObservationRows candidate;
      candidate.columns = local.columns;
      candidate.g = g.middleRows(local.obs_rows[o], rows);
      if (is_point) {
        candidate.point = p;
        candidate.jp = local.jp.middleRows(local.obs_rows[o], rows);
        candidate.jp_npp_inv = candidate.jp * npp_inv_[p];
      }
      const std::lock_guard<std::mutex> lock(candidates_mutex);
      analysis_->candidate_rows[obs_indices[o]] = std::move(candidate);
    }
    if (is_point && (want_point_covariance_ ||
                     state_->points[p].kind == AdjustedPointKind::CONTROL)) {
      state_->point_covariances[p] = npp_inv_[p] + b * q_sub * b.transpose();
      state_->point_covariance_valid[p] = 1;
    }
  });
}

void NormalAnalyser::PredictCheckPoints(const ReducedNormalMatrix& q_blocks) {
  for (size_t c = 0; c < state_->check_points.size(); ++c) {
    CheckPointBlock& check = state_->check_points[c];
    if (!check.intersected) continue;
    const Local& local = check_locals_[c];
    Eigen::FullPivLU<Eigen::Matrix3d> lu(local.jp.transpose() * local.jp);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix3d npp_inv_check = lu.inverse();
    check.covariance = npp_inv_check;
    if (!local.blocks.empty()) {
      const Eigen::MatrixXd g =
          npp_inv_check * (local.jp.transpose() * local.jc);
      check.covariance += g * q_blocks.Gather(local.blocks) * g.transpose();
    }
    check.covariance_valid = true;
  }
  VLOG(1) << "normal analysis: redundancy and "
             "points done at "
          << SecondsSince(timer_) << " s";
}

}  // namespace

Eigen::MatrixXd SolveReduced(const NormalAnalysis& analysis,
                             const Eigen::MatrixXd& b) {
  if (analysis.factor == nullptr) return analysis.q.DenseTimes(b);
  const Eigen::VectorXd& d = analysis.factor_scale;
  const Eigen::MatrixXd scaled = d.asDiagonal() * b;
  const Eigen::MatrixXd x = analysis.factor->solve(scaled);
  return d.asDiagonal() * x;
}

bool AnalyseNormals(AdjustmentState* state,
                    NormalAnalysis* analysis,
                    bool want_point_covariance) {
  return NormalAnalyser(state, analysis, want_point_covariance).Run();
}

}  // namespace internal
}  // namespace aat
