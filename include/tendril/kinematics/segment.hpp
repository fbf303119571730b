#pragma once
// Constant-curvature kinematics of one continuum segment (Bajo 2013, II.2-II.18).
//
// Conventions: theta is the tangent angle of the end disk in the bending plane
// (theta_0 = pi/2 straight), Theta = theta - theta_0 and beta = -Theta >= 0 the bend angle
// when theta <= pi/2. delta is the bending-plane angle; the segment bends toward
// Rot(-delta, z) x = [cos delta, -sin delta, 0] of its base frame (II.2). Every function
// here is finite and accurate at and near Theta = 0 (series expansions, never 0/0).

#include "tendril/math/types.hpp"

namespace tendril::kinematics {

/// sin(b)/b, (1-cos b)/b and their derivatives in b, accurate for all b.
struct ArcCoefficients {
  double f0 = 1.0;   ///< sin(b)/b
  double f1 = 0.0;   ///< (1 - cos b)/b
  double df0 = 0.0;  ///< d f0 / db
  double df1 = 0.5;  ///< d f1 / db
};
ArcCoefficients arc_coefficients(double b);

/// End-disk pose X_BG of a segment of length L [m] in its base-disk frame B (II.2, II.3).
Pose segment_pose(double L, double theta, double delta);

/// End-disk pose and task Jacobian J (6 x 2, columns d/dtheta, d/ddelta; rows [v; w] of the
/// end disk relative to the base disk, in B; II.10-II.16 with II.14 read as cos(delta) cos(theta)).
void segment_pose_jacobian(double L, double theta, double delta, Pose& X_BG, Mat62& J);

/// The same with cos(delta) and sin(delta) given (callers that already hold them).
void segment_pose_jacobian(double L, double theta, double cos_delta, double sin_delta, Pose& X_BG,
                           Mat62& J);

/// Frame of the centreline at arc length s in [0, L] (disk frames, no twist about the backbone).
Pose segment_frame_at(double L, double theta, double delta, double s);

/// Body-frame curvature u of the constant-curvature arc: R' = R [u]x, constant along s.
Vec3 segment_curvature(double L, double theta, double delta);

/// Length change of a secondary backbone at pitch radius r and angle phi crossing a segment
/// (II.4 with the sign of V.24): dl = r cos(delta + phi) (theta - theta_0). Positive = longer.
double backbone_length_change(double r, double phi, double theta, double delta);

}  // namespace tendril::kinematics
