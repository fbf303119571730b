#include "tendril/control/teleop.hpp"

#include <cmath>

#include "tendril/math/so3.hpp"

namespace tendril::control {

namespace {
bool is_rotation(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).norm() < 1e-9 && R.determinant() > 0.0;
}
bool set_why(std::string* why, const char* text) {
  if (why) *why = text;
  return false;
}
}  // namespace

bool MasterMappingOptions::is_valid(std::string* why) const {
  if (!(scale > 0.0) || !std::isfinite(scale)) return set_why(why, "scale: must be positive and finite");
  if (!is_rotation(R_0mb)) return set_why(why, "R_0mb: is not a rotation matrix");
  if (!is_rotation(R_t)) return set_why(why, "R_t: is not a rotation matrix");
  return true;
}

MasterMapping::MasterMapping(MasterMappingOptions options) : options_(std::move(options)) {}

const Pose& MasterMapping::update(const MasterSample& m, const Pose& X_0_slave) {
  if (!m.clutch) {
    state_.engaged = false;
    state_.X_0_desired = X_0_slave;
    return state_.X_0_desired;
  }
  if (!state_.engaged) {  // engage: re-register so the desired pose starts where the slave is
    state_.engaged = true;
    state_.X_mb_master_init = m.X_mb_stylus;
    state_.X_0_slave_init = X_0_slave;
  }
  const MasterMappingOptions& o = options_;
  const Pose& Xm0 = state_.X_mb_master_init;
  const Pose& Xs0 = state_.X_0_slave_init;
  Pose& X = state_.X_0_desired;
  X.p = Xs0.p + o.scale * (o.R_0mb * (m.X_mb_stylus.p - Xm0.p));  // III.13
  if (o.fixed_orientation) {
    X.R = Xs0.R;
  } else if (o.rotation_frame == RotationFrame::kTool) {
    const Mat3 dR_stylus = Xm0.R.transpose() * m.X_mb_stylus.R;
    X.R = Xs0.R * (o.R_t.transpose() * dR_stylus * o.R_t);  // III.14, tool frame
  } else {
    const Mat3 dR_mb = m.X_mb_stylus.R * Xm0.R.transpose();
    X.R = (o.R_0mb * dR_mb * o.R_0mb.transpose()) * Xs0.R;  // III.14, base frame
  }
  return X;
}

bool TwistProfileOptions::is_valid(std::string* why) const {
  if (!(v_max > 0.0 && v_min >= 0.0 && v_min <= v_max)) return set_why(why, "v_min/v_max: need 0 <= v_min <= v_max, v_max > 0");
  if (!(omega_max > 0.0 && omega_min >= 0.0 && omega_min <= omega_max)) {
    return set_why(why, "omega_min/omega_max: need 0 <= omega_min <= omega_max, omega_max > 0");
  }
  if (!(eps_p > 0.0) || !(eps_o > 0.0)) return set_why(why, "eps_p/eps_o: must be positive");
  if (!(lambda_p > 1.0) || !(lambda_o > 1.0)) return set_why(why, "lambda_p/lambda_o: must exceed 1");
  return true;
}

TrackingError tracking_error(const Pose& X_des, const Pose& X_curr, bool five_dof) {
  TrackingError e;
  e.p_e = X_des.p - X_curr.p;  // III.15
  if (five_dof) {
    // III.17: only the tool axis counts; the rotation is the one taking e3c onto e3d.
    const Vec3 a = X_curr.R.col(2), b = X_des.R.col(2);
    const Vec3 c = a.cross(b);
    const double s = c.norm();
    e.zeta = std::atan2(s, a.dot(b));
    if (s > 1e-15) {
      e.axis = c / s;
    } else if (e.zeta > 1.0) {  // antiparallel: any axis normal to a
      e.axis = X_curr.R.col(0);
    }
  } else {
    const Vec3 w = math::log_so3(X_des.R * X_curr.R.transpose());  // R_d = exp(w) R_c in {0}
    e.zeta = w.norm();
    if (e.zeta > 0.0) e.axis = w / e.zeta;  // III.20: sum of e_ic x e_id is 2 sin(zeta) axis
  }
  return e;
}

double profile_speed(double error, double eps, double lambda, double v_min, double v_max) {
  if (!(error > eps)) return 0.0;
  if (error > lambda * eps) return v_max;
  return (error - eps) * (v_max - v_min) / (eps * (lambda - 1.0)) + v_min;  // III.21, III.22
}

Vec6 desired_twist(const TrackingError& e, const TwistProfileOptions& o) {
  Vec6 t = Vec6::Zero();
  const double M = e.p_e.norm();
  const double V = profile_speed(M, o.eps_p, o.lambda_p, o.v_min, o.v_max);
  if (V > 0.0) t.head<3>() = (V / M) * e.p_e;  // III.18, III.19
  const double W = profile_speed(e.zeta, o.eps_o, o.lambda_o, o.omega_min, o.omega_max);
  if (W > 0.0) t.tail<3>() = W * e.axis;
  return t;
}

}  // namespace tendril::control
