#include "tendril/kinematics/segment.hpp"

#include <cmath>

#include "tendril/model/robot.hpp"

namespace tendril::kinematics {

ArcCoefficients arc_coefficients(double b) {
  const double c = std::cos(b);
  return detail::arc_coefficients(b, std::sin(b), c, detail::versine(b, c));
}

using detail::arc_coefficients;
using detail::bend_rotation;
using detail::versine;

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
