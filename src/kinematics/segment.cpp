#include "tendril/kinematics/segment.hpp"

#include <cmath>

#include "tendril/model/robot.hpp"

namespace tendril::kinematics {

namespace {

// The coefficients from b and its sine, cosine and versine (1 - cos b, computed without
// cancellation by the caller), so callers that already hold them pay no extra trigonometry.
ArcCoefficients arc_coefficients(double b, double s, double c, double vers) {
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

// 1 - cos b: from cos b directly once the cancellation is harmless (relative error below
// 2e-13 for |b| > 0.05), else 2 sin^2(b/2).
double versine(double b, double c) {
  if (std::abs(b) > 0.05) return 1.0 - c;
  const double h = std::sin(0.5 * b);
  return 2.0 * h * h;
}

}  // namespace

ArcCoefficients arc_coefficients(double b) {
  const double c = std::cos(b);
  return arc_coefficients(b, std::sin(b), c, versine(b, c));
}

namespace {

// R = Rot(-delta, z) Rot(beta, y) Rot(delta, z) in closed form (II.3).
void bend_rotation(double cd, double sd, double sb, double cb, double vers, Mat3& R) {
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

}  // namespace

Pose segment_pose(double L, double theta, double delta) {
  const double beta = model::kTheta0 - theta;
  const double cd = std::cos(delta), sd = std::sin(delta);
  const double sb = std::sin(beta), cb = std::cos(beta), vers = versine(beta, cb);
  const ArcCoefficients a = arc_coefficients(beta, sb, cb, vers);
  Pose X;
  bend_rotation(cd, sd, sb, cb, vers, X.R);
  X.p = Vec3(L * a.f1 * cd, -L * a.f1 * sd, L * a.f0);
  return X;
}

void segment_pose_jacobian(double L, double theta, double delta, Pose& X, Mat62& J) {
  segment_pose_jacobian(L, theta, std::cos(delta), std::sin(delta), X, J);
}

void segment_pose_jacobian(double L, double theta, double cd, double sd, Pose& X, Mat62& J) {
  const double beta = model::kTheta0 - theta;
  const double sb = std::sin(beta), cb = std::cos(beta), vers = versine(beta, cb);
  const ArcCoefficients a = arc_coefficients(beta, sb, cb, vers);
  bend_rotation(cd, sd, sb, cb, vers, X.R);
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

Pose segment_frame_at(double L, double theta, double delta, double s) {
  // The portion [0, s] is itself an arc of length s bent by beta s / L.
  if (L <= 0.0) return Pose::identity();
  const double beta_s = (model::kTheta0 - theta) * (s / L);
  return segment_pose(s, model::kTheta0 - beta_s, delta);
}

Vec3 segment_curvature(double L, double theta, double delta) {
  const double kappa = (model::kTheta0 - theta) / L;
  return Vec3(kappa * std::sin(delta), kappa * std::cos(delta), 0.0);
}

double backbone_length_change(double r, double phi, double theta, double delta) {
  return r * std::cos(delta + phi) * (theta - model::kTheta0);
}

}  // namespace tendril::kinematics
