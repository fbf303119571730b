#include "tendril/kinematics/from_pose.hpp"

#include <cmath>

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::kinematics {

SegmentConfiguration configuration_from_rotation(const Mat3& R, double straight_tolerance) {
  SegmentConfiguration c;
  const double s = std::hypot(R(0, 2), R(1, 2));
  const double beta = std::atan2(s, R(2, 2));
  c.theta = model::kTheta0 - beta;  // III.10
  c.delta_defined = beta > straight_tolerance;
  c.delta = c.delta_defined ? -std::atan2(R(1, 2), R(0, 2)) : 0.0;  // VI.52
  const Mat3 twist = segment_pose(1.0, c.theta, c.delta).R.transpose() * R;
  c.gamma = std::atan2(twist(1, 0), twist(0, 0));
  return c;
}

SegmentConfiguration configuration_from_poses(const Pose& X_MB, const Pose& X_MG,
                                              double straight_tolerance) {
  const Mat3 R_BG = X_MB.R.transpose() * X_MG.R;
  return configuration_from_rotation(R_BG, straight_tolerance);
}

}  // namespace tendril::kinematics
