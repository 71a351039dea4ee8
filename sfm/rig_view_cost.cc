#include "sfm/rig_view_cost.h"

#include <algorithm>

namespace ento3d {

void RigViewPose::Get(const double* geometry, Value* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool same =
      valid_ && std::equal(geometry_.begin(), geometry_.end(), geometry);
  if (!same) {
    using Jet = ceres::Jet<double, kNumRigGeometryParams>;
    std::array<Jet, kNumRigGeometryParams> g;
    for (int i = 0; i < kNumRigGeometryParams; ++i) g[i] = Jet(geometry[i], i);
    Eigen::Matrix<Jet, 3, 3> r;
    Eigen::Matrix<Jet, 3, 1> t;
    RigCamFromWorld<Jet>(g.data(), Jet(tilt_deg_), Jet(pan_deg_), Jet(slice_),
                         &r, &t);
    for (int row = 0; row < 12; ++row) {
      const Jet& e = row < 9 ? r(row / 3, row % 3) : t(row - 9);
      value_.pose[row] = e.a;
      for (int k = 0; k < kNumRigGeometryParams; ++k)
        value_.jacobian[row * kNumRigGeometryParams + k] = e.v[k];
    }
    std::copy(geometry, geometry + kNumRigGeometryParams, geometry_.begin());
    valid_ = true;
  }
  *out = value_;
}

}  // namespace ento3d
