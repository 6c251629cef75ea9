// SPDX-License-Identifier: BSD-3-Clause
#include "adjustment/adjustment_state.h"

#include "adjustment/cost_functors.h"
#include "core/logging.h"

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <iomanip>
#include <set>
#include <sstream>

namespace aat {
namespace internal {

std::string FormatDouble(double value, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << value;
  return s.str();
}

const ceres::Manifold& RotationManifoldOf(const ceres::Problem* problem,
                                          const double* block) {
  static const ceres::EigenQuaternionManifold kDefault;
  double* b = const_cast<double*>(block);
  if (problem != nullptr && problem->HasParameterBlock(b) &&
      problem->GetManifold(b) != nullptr) {
    return *problem->GetManifold(b);
  }
  return kDefault;
}

ExteriorOrientation OrientationAtRow(const ImageBlock& image,
                                     const Camera& camera,
                                     const Eigen::Vector2d& xy_mm) {
  ExteriorOrientation eo;
  eo.center_in_mapping = Eigen::Map<const Eigen::Vector3d>(image.center);
  eo.mapping_from_camera = RotationFromEigenQuaternion(image.rotation);
  if (camera.rolling_shutter_readout_s > 0.0) {
    const double tau = RollingShutterReprojectionCostFunctor::RowTime(
        xy_mm, camera.HeightMm(), camera.rolling_shutter_readout_s);
    const Eigen::Vector3d angle_axis =
        Eigen::Map<const Eigen::Vector3d>(image.rate) * tau;
    eo.center_in_mapping += image.velocity * tau;
    if (angle_axis.norm() > 0.0) {
      eo.mapping_from_camera =
          eo.mapping_from_camera *
          Eigen::AngleAxisd(angle_axis.norm(), angle_axis.normalized())
              .toRotationMatrix();
    }
  }
  return eo;
}

std::string AdjustmentState::ObservationImage(const Observation& obs) const {
  return obs.image >= 0 ? images[obs.image].image->name : std::string();
}

std::string AdjustmentState::ObservationPoint(const Observation& obs) const {
  if (obs.point < 0) return obs.label;
  const PointBlock& point = points[obs.point];
  if (point.kind == AdjustedPointKind::TIE) {
    return TiePointLabel(point.id);
  }
  return point.name;
}

void AdjustmentState::Degenerate(const std::string& message) {
  summary.degeneracies.push_back(message);
  summary.warnings.push_back(message);
  LOG(WARNING) << "adjustment: " << message;
}

bool AdjustmentState::IsEstimatedBlock(const double* block) const {
  return problem->HasParameterBlock(block) &&
         !problem->IsParameterBlockConstant(block);
}

}  // namespace internal
}  // namespace aat
