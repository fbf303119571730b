#include "tendril/kinematics/constrained.hpp"

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::kinematics {

Pose contact_frame(double L, double sigma, double theta_c, double delta_c) {
  return segment_frame_at(L, theta_c, delta_c, sigma);
}

double remaining_bend(double L, double sigma, double theta_c, double theta) {
  const double beta_sigma = (model::kTheta0 - theta_c) * (sigma / L);  // II.28
  return (model::kTheta0 - theta) - beta_sigma;
}

void constrained_pose_jacobian(double L, double sigma, double theta_c, double delta_c,
                               double theta, double delta, Pose& X, Mat62& J) {
  if (sigma <= 0.0) {
    segment_pose_jacobian(L, theta, delta, X, J);
    return;
  }
  const Pose X_BC = contact_frame(L, sigma, theta_c, delta_c);
  const double beta_rem = remaining_bend(L, sigma, theta_c, theta);
  Pose X_CG;
  Mat62 J_C;
  // The remainder is a segment of length L - sigma at tangent angle theta_0 - beta_rem;
  // d beta_rem / d theta = -1 as for a free segment, so its Jacobian columns carry over.
  segment_pose_jacobian(L - sigma, model::kTheta0 - beta_rem, delta, X_CG, J_C);
  X = X_BC * X_CG;
  // II.32, II.37: rotate the remainder's twist into B; v is the end-disk origin's velocity.
  J.topRows<3>().noalias() = X_BC.R * J_C.topRows<3>();
  J.bottomRows<3>().noalias() = X_BC.R * J_C.bottomRows<3>();
}

}  // namespace tendril::kinematics
