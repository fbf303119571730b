#pragma once
// Contact-constrained kinematics of one segment (Bajo 2013, II.26-II.37).
//
// Assumption A2: after contact at arc length sigma, the portion [0, sigma] keeps the arc it
// had at contact (theta_c, delta_c) and the rest bends like a shorter segment of length
// L - sigma, with the commanded (theta, delta). The end-disk tangent angle theta stays the
// commanded one: the remaining bend is beta_rem = (theta_0 - theta) - sigma/L (theta_0 - theta_c).

#include "tendril/math/types.hpp"

namespace tendril::kinematics {

/// Contact frame X_BC at arc length sigma of the segment at contact (II.26-II.28).
Pose contact_frame(double L, double sigma, double theta_c, double delta_c);

/// Constrained end-disk pose X_BG (II.29-II.30) and its Jacobian in (theta, delta) with the
/// contact frame fixed (II.31-II.37). Reduces exactly to segment_pose_jacobian at sigma = 0.
void constrained_pose_jacobian(double L, double sigma, double theta_c, double delta_c,
                               double theta, double delta, Pose& X_BG, Mat62& J);

/// Bend angle of the unconstrained remainder, beta_rem (see above).
double remaining_bend(double L, double sigma, double theta_c, double theta);

}  // namespace tendril::kinematics
