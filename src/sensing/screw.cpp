#include "tendril/sensing/screw.hpp"

#include <cmath>

#include "tendril/kinematics/constrained.hpp"
#include "tendril/kinematics/segment.hpp"

namespace tendril::sensing {

ScrewAxis screw_axis(const Vec3& p, const Vec3& v, const Vec3& w, double min_speed) {
  ScrewAxis s;
  const double w2 = w.squaredNorm();
  s.speed = std::sqrt(w2);
  if (!(s.speed > min_speed)) return s;
  s.defined = true;
  s.axis = w / s.speed;  // IV.7
  // IV.10-IV.11: A^T b = Omega^T (Omega p - Lambda v) + w * 0, with Lambda v = v - w (w.v)/|w|^2.
  const Vec3 lambda_v = v - w * (w.dot(v) / w2);
  const Vec3 b_top = w.cross(p) - lambda_v;
  s.r = -w.cross(b_top) / w2;  // Omega^T = -Omega; A^T A = |w|^2 I (IV.9)
  const Vec3 u = v + p.cross(w);  // velocity of the body point at B's origin
  s.pitch = s.axis.dot(u) / s.speed;  // IV.8
  return s;
}

Vec3 isa_point_closed_form(const Vec3& p, const Vec3& v, const Vec3& w) {
  return w.cross(v + p.cross(w)) / w.squaredNorm();  // IV.6
}

void segment_model_twist(double L, double sigma, double theta_c, double delta_c, double theta,
                         double delta, double theta_dot, double delta_dot, Vec3& p, Vec3& v,
                         Vec3& w) {
  Pose X;
  Mat62 J;
  if (sigma > 0.0) {
    kinematics::constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta, delta, X, J);
  } else {
    kinematics::segment_pose_jacobian(L, theta, delta, X, J);
  }
  p = X.p;
  v.noalias() = J.topRows<3>().col(0) * theta_dot;
  v.noalias() += J.topRows<3>().col(1) * delta_dot;
  w.noalias() = J.bottomRows<3>().col(0) * theta_dot;
  w.noalias() += J.bottomRows<3>().col(1) * delta_dot;
}

}  // namespace tendril::sensing
