#pragma once
// Constant-curvature kinematics of one continuum segment (Bajo 2013, II.2-II.18).
//
// Conventions: theta is the tangent angle of the end disk in the bending plane
// (theta_0 = pi/2 straight), Theta = theta - theta_0 and beta = -Theta >= 0 the bend angle
// when theta <= pi/2. delta is the bending-plane angle; the segment bends toward
// Rot(-delta, z) x = [cos delta, -sin delta, 0] of its base frame (II.2). Every function
// here is finite and accurate at and near Theta = 0 (series expansions, never 0/0).

#include <cmath>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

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

/// The same with cos(delta) and sin(delta) given (callers that already hold them). Inline, so
/// that per-sample callers (contact location) drop what they do not read.
inline void segment_pose_jacobian(double L, double theta, double cos_delta, double sin_delta, Pose& X_BG,
                                  Mat62& J);

/// Frame of the centreline at arc length s in [0, L] (disk frames, no twist about the backbone).
Pose segment_frame_at(double L, double theta, double delta, double s);

/// Body-frame curvature u of the constant-curvature arc: R' = R [u]x, constant along s.
Vec3 segment_curvature(double L, double theta, double delta);

/// Length change of a secondary backbone at pitch radius r and angle phi crossing a segment
/// (II.4 with the sign of V.24): dl = r cos(delta + phi) (theta - theta_0). Positive = longer.
double backbone_length_change(double r, double phi, double theta, double delta);


namespace detail {

// 1 - cos b: from cos b directly once the cancellation is harmless (relative error below
// 2e-13 for |b| > 0.05), else 2 sin^2(b/2).
inline double versine(double b, double c) {
  if (std::abs(b) > 0.05) return 1.0 - c;
  const double h = std::sin(0.5 * b);
  return 2.0 * h * h;
}

// The coefficients from b and its sine, cosine and versine (1 - cos b, computed without
// cancellation by the caller), so callers that already hold them pay no extra trigonometry.
inline ArcCoefficients arc_coefficients(double b, double s, double c, double vers) {
  ArcCoefficients a;
  const double b2 = b * b;
  if (std::abs(b) < 0.05) {
    // Taylor series to O(b^10): truncation below 1e-17 relative for |b| < 0.05.
    a.f0 = 1.0 - b2 / 6.0 * (1.0 - b2 / 20.0 * (1.0 - b2 / 42.0 * (1.0 - b2 / 72.0)));
    a.f1 = b / 2.0 * (1.0 - b2 / 12.0 * (1.0 - b2 / 30.0 * (1.0 - b2 / 56.0 * (1.0 - b2 / 90.0))));
    a.df0 = -b / 3.0 * (1.0 - b2 / 10.0 * (1.0 - b2 / 28.0 * (1.0 - b2 / 54.0)));
    a.df1 = 0.5 * (1.0 - b2 / 4.0 * (1.0 - b2 / 18.0 * (1.0 - b2 / 40.0 * (1.0 - b2 / 70.0))));
  } else {
    a.f0 = s / b;
    a.f1 = vers / b;
    a.df0 = (b * c - s) / b2;
    a.df1 = (b * s - vers) / b2;
  }
  return a;
}

// R = Rot(-delta, z) Rot(beta, y) Rot(delta, z) in closed form (II.3).
inline void bend_rotation(double cd, double sd, double sb, double cb, double vers, Mat3& R) {
  R(0, 0) = 1.0 - vers * cd * cd;
  R(0, 1) = vers * cd * sd;
  R(0, 2) = cd * sb;
  R(1, 0) = vers * cd * sd;
  R(1, 1) = 1.0 - vers * sd * sd;
  R(1, 2) = -sd * sb;
  R(2, 0) = -sb * cd;
  R(2, 1) = sb * sd;
  R(2, 2) = cb;
}

}  // namespace detail

inline void segment_pose_jacobian(double L, double theta, double cd, double sd, Pose& X, Mat62& J) {
  const double beta = model::kTheta0 - theta;
  const double sb = std::sin(beta), cb = std::cos(beta), vers = detail::versine(beta, cb);
  const ArcCoefficients a = detail::arc_coefficients(beta, sb, cb, vers);
  detail::bend_rotation(cd, sd, sb, cb, vers, X.R);
  X.p = Vec3(L * a.f1 * cd, -L * a.f1 * sd, L * a.f0);
  // d/dtheta = -d/dbeta (II.11, first column).
  J(0, 0) = -L * a.df1 * cd;
  J(1, 0) = L * a.df1 * sd;
  J(2, 0) = -L * a.df0;
  // d/ddelta (II.11, second column).
  J(0, 1) = -L * a.f1 * sd;
  J(1, 1) = -L * a.f1 * cd;
  J(2, 1) = 0.0;
  // w = -theta_dot [sin d, cos d, 0] + delta_dot [cos d sin b, -sin d sin b, cos b - 1] (II.14).
  J(3, 0) = -sd;
  J(4, 0) = -cd;
  J(5, 0) = 0.0;
  J(3, 1) = cd * sb;
  J(4, 1) = -sd * sb;
  J(5, 1) = cb - 1.0;
}

}  // namespace tendril::kinematics
