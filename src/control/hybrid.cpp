#include "tendril/control/hybrid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"

namespace tendril::control {

using model::Robot;

namespace {

Vec3 unit(const Vec3& v, const char* what) {
  const double n = v.norm();
  if (!std::isfinite(n) || !(n > 1e-12)) {
    throw InputError(std::string(what) + ": must be a finite non-zero vector");
  }
  return v / n;
}

// Any unit vector orthogonal to n.
Vec3 any_tangent(const Vec3& n) {
  const Vec3 a = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return (a - a.dot(n) * n).normalized();
}

// Orthonormal complement of the span of N (6 x k): the left singular vectors of the zero
// singular values (the reciprocal twists of V.1 for the Euclidean pairing [v; w].[f; m]).
Basis6 complement(const Basis6& N) {
  if (N.cols() == 0) return Basis6::Identity(6, 6);
  Mat6 A = Mat6::Zero();
  A.leftCols(N.cols()) = N;
  Eigen::JacobiSVD<Mat6> svd(A, Eigen::ComputeFullU);
  const int k = static_cast<int>(N.cols());
  return svd.matrixU().rightCols(6 - k);
}

ContactDescription make(ContactType type, const Basis6& N, const Vec3& normal, const Vec3& tangent) {
  ContactDescription c;
  c.type = type;
  c.N = N;
  c.T = complement(N);
  c.normal = normal;
  c.tangent = tangent;
  return c;
}

}  // namespace

const char* contact_type_name(ContactType type) {
  switch (type) {
    case ContactType::kNone: return "none";
    case ContactType::kPoint: return "point";
    case ContactType::kLine: return "line";
    case ContactType::kPlane: return "plane";
    case ContactType::kCustom: return "custom";
  }
  return "?";
}

ContactDescription point_contact(const Vec3& normal) {
  const Vec3 n = unit(normal, "point contact normal");
  Basis6 N = Basis6::Zero(6, 1);
  N.col(0).head<3>() = n;
  return make(ContactType::kPoint, N, n, any_tangent(n));
}

ContactDescription line_contact(const Vec3& normal, const Vec3& line) {
  const Vec3 n = unit(normal, "line contact normal");
  Vec3 l = unit(line, "line contact direction");
  l -= l.dot(n) * n;
  if (!(l.norm() > 1e-6)) throw InputError("line contact direction: must not be parallel to the normal");
  l.normalize();
  Basis6 N = Basis6::Zero(6, 2);
  N.col(0).head<3>() = n;
  N.col(1).tail<3>() = n.cross(l);  // the moment that would lift one end of the line
  return make(ContactType::kLine, N, n, l);
}

ContactDescription plane_contact(const Vec3& normal) {
  const Vec3 n = unit(normal, "plane contact normal");
  const Vec3 t1 = any_tangent(n), t2 = n.cross(t1);
  Basis6 N = Basis6::Zero(6, 3);
  N.col(0).head<3>() = n;
  N.col(1).tail<3>() = t1;
  N.col(2).tail<3>() = t2;
  return make(ContactType::kPlane, N, n, t1);
}

ContactDescription custom_contact(const Eigen::Ref<const MatX>& N) {
  if (N.rows() != 6 || N.cols() > 6) {
    throw InputError("contact wrench basis N: must be 6 x n with n <= 6, got " +
                     std::to_string(N.rows()) + " x " + std::to_string(N.cols()));
  }
  if (!N.allFinite()) throw InputError("contact wrench basis N: must be finite");
  Basis6 B = N;
  if (B.cols() > 0) {
    Eigen::JacobiSVD<Basis6> svd(B);
    const auto& sv = svd.singularValues();
    if (!(sv[sv.size() - 1] > 1e-9 * std::max(1.0, sv[0]))) {
      throw InputError("contact wrench basis N: columns must be linearly independent");
    }
  }
  Vec3 normal = Vec3::UnitZ();
  if (B.cols() > 0 && B.col(0).head<3>().norm() > 1e-12) normal = B.col(0).head<3>().normalized();
  return make(ContactType::kCustom, B, normal, any_tangent(normal));
}

void projector(const Eigen::Ref<const Basis6>& B, Mat6& Omega, double tol) {
  Omega.setZero();
  if (B.cols() == 0) return;
  Mat6 A = Mat6::Zero();
  A.leftCols(B.cols()) = B;
  Eigen::JacobiSVD<Mat6> svd(A, Eigen::ComputeFullU);
  const Vec6& s = svd.singularValues();
  const double cut = tol * s[0];
  for (int i = 0; i < 6; ++i) {
    if (s[i] > cut && s[i] > 0.0) Omega.noalias() += svd.matrixU().col(i) * svd.matrixU().col(i).transpose();
  }
}

void contact_projections(const ContactDescription& contact, Mat6& Omega_f, Mat6& Omega_m) {
  projector(contact.N, Omega_f);      // V.3
  Omega_m = Mat6::Identity() - Omega_f;  // V.4 (T spans the complement of N)
}

statics::ContactPrior contact_prior(const ContactDescription& contact) {
  statics::ContactPrior p;
  if (contact.type != ContactType::kPoint) return p;
  p.active = true;
  p.n_n = contact.normal;
  p.n_t = contact.tangent;
  return p;
}

Vec6 shift_wrench(const Eigen::Ref<const Vec6>& w_a, const Vec3& p_a, const Vec3& p_b) {
  Vec6 w = w_a;
  w.tail<3>() += (p_a - p_b).cross(Vec3(w_a.head<3>()));
  return w;
}

Vec6 pose_twist(const Pose& X_des, const Pose& X, double k_v, double k_w,
                const Eigen::Ref<const Vec6>& t_ff) {
  Vec6 t = t_ff;
  t.head<3>() += k_v * (X_des.p - X.p);
  t.tail<3>() += k_w * math::orientation_error(X_des.R, X.R);
  return t;
}

// ---------------------------------------------------------------------------------------------

ConfigurationSplit::ConfigurationSplit(const Robot& robot, const Eigen::Ref<const MatX>& T) {
  const int n = robot.num_psi();
  if (T.rows() != n) {
    throw InputError("configuration split: T must have " + std::to_string(n) + " rows (Psi of '" +
                     robot.name() + "'), got " + std::to_string(T.rows()));
  }
  if (!T.allFinite()) throw InputError("configuration split: T must be finite");
  Omega_ = MatX::Zero(n, n);
  if (T.cols() > 0) {
    // VI.64 with the pseudo-inverse: T (T^T T)^+ T^T = U_r U_r^T.
    Eigen::JacobiSVD<MatX> svd(T, Eigen::ComputeThinU);
    const VecX& s = svd.singularValues();
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      if (s[i] > 1e-9 * s[0]) Omega_.noalias() += svd.matrixU().col(i) * svd.matrixU().col(i).transpose();
    }
  }
  Omega_bar_ = MatX::Identity(n, n) - Omega_;  // VI.65
}

ConfigurationSplit ConfigurationSplit::from_names(const Robot& robot,
                                                  const std::vector<std::string>& motion_coordinates) {
  MatX T = MatX::Zero(robot.num_psi(), static_cast<Eigen::Index>(motion_coordinates.size()));
  for (size_t c = 0; c < motion_coordinates.size(); ++c) {
    T(robot.psi_index(motion_coordinates[c]), static_cast<Eigen::Index>(c)) = 1.0;  // VI.66
  }
  return ConfigurationSplit(robot, T);
}

void ConfigurationSplit::merge(const Eigen::Ref<const VecX>& psi_dot_m,
                               const Eigen::Ref<const VecX>& psi_dot_c, Eigen::Ref<VecX> psi_dot) const {
  psi_dot.noalias() = Omega_ * psi_dot_m;
  psi_dot.noalias() += Omega_bar_ * psi_dot_c;
}

// ---------------------------------------------------------------------------------------------

bool HybridOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(kp_force >= 0.0) || !std::isfinite(kp_force)) return fail("kp_force: must be >= 0");
  if (!(ki_force >= 0.0) || !std::isfinite(ki_force)) return fail("ki_force: must be >= 0");
  if (!(integral_limit > 0.0)) return fail("integral_limit: must be positive");
  if (!(damping >= 0.0)) return fail("damping: must be >= 0");
  if (!(length_scale > 0.0)) return fail("length_scale: must be positive");
  if (!(orientation_weight >= 0.0)) return fail("orientation_weight: must be >= 0");
  if (!(rigid_stiffness > 0.0) || !std::isfinite(rigid_stiffness)) {
    return fail("rigid_stiffness: must be positive");
  }
  if (!(feed_forward_time_constant >= 0.0)) return fail("feed_forward_time_constant: must be >= 0");
  if (!(wrench_filter_time_constant >= 0.0)) return fail("wrench_filter_time_constant: must be >= 0");
  if (!compensation_options.is_valid(why)) return false;
  if (!limits.is_valid(why)) return false;
  return true;
}

HybridController::HybridController(const Robot& robot, HybridOptions options)
    : robot_(&robot), options_(std::move(options)), sws_(robot) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("hybrid controller options: " + why);
  const int n = robot.num_psi(), m = robot.num_q();
  state_.psi = robot.psi_home();
  state_.psi_dot = VecX::Zero(n);
  psi_dot_m_ = VecX::Zero(n);
  psi_dot_f_ = VecX::Zero(n);
  psi_next_ = VecX::Zero(n);
  q_des_ = VecX::Zero(m);
  gen_ = VecX::Zero(n);
  lambda_zero_ = VecX::Zero(m);
  lo_ = robot.psi_min();
  hi_ = robot.psi_max();
  K_ = MatX::Zero(n, n);
  J_w_ = MatX::Zero(6, n);
  // Sized by a first decomposition (of the identity), not by assigning LDLT<MatX>(n): that
  // copies the never-set ComputationInfo of an undecomposed LDLT (undefined behaviour).
  K_ldlt_.compute(MatX::Identity(n, n));
  rigid_.assign(static_cast<size_t>(n), true);
  for (const model::Stage& st : robot.stages()) {
    if (st.type != model::StageType::kSegment) continue;
    for (int i = 0; i < st.psi_count; ++i) rigid_[static_cast<size_t>(st.psi_offset + i)] = false;
  }
  contact_ = ContactDescription{};
}

void HybridController::reset(const Eigen::Ref<const VecX>& psi) {
  if (psi.size() != robot_->num_psi() || !psi.allFinite()) {
    throw InputError("hybrid controller: psi must have " + std::to_string(robot_->num_psi()) +
                     " finite values, got " + std::to_string(psi.size()));
  }
  state_.psi = psi;
  state_.psi_dot.setZero();
  state_.integral.setZero();
  state_.w_ff.setZero();
  state_.w_filtered.setZero();
  state_.engaged = false;
  state_.initialized = true;
  contact_ = ContactDescription{};
  Omega_f_.setZero();
  Omega_m_.setIdentity();
  w_des_.setZero();
  w_e_.setZero();
  psi_dot_m_.setZero();
  psi_dot_f_.setZero();
}

void HybridController::engage(const ContactDescription& contact) {
  contact_ = contact;
  contact_projections(contact_, Omega_f_, Omega_m_);
  state_.integral.setZero();  // bumpless: the PI output starts from its proportional part
  state_.engaged = true;
}

void HybridController::disengage() {
  state_.engaged = false;
  state_.integral.setZero();
  Omega_f_.setZero();
  Omega_m_.setIdentity();
  contact_.type = ContactType::kNone;
}

void HybridController::set_state(const State& s) {
  if (s.psi.size() != robot_->num_psi() || s.psi_dot.size() != robot_->num_psi()) {
    throw InputError("hybrid controller state: psi and psi_dot must have " +
                     std::to_string(robot_->num_psi()) + " values");
  }
  state_ = s;
  if (!state_.engaged) {
    Omega_f_.setZero();
    Omega_m_.setIdentity();
  }
}

void HybridController::branches(const Eigen::Ref<const Vec6>& t_des, double dt) {
  const Robot& robot = *robot_;
  // Kinematics, tau and K_psi at Psi_{t-1} under the wrench being applied (V.36-V.44).
  statics::configuration_stiffness(robot, sws_, state_.psi, state_.w_ff);
  const Mat6X& J = sws_.kin.J_task;

  // Motion branch (V.6): Psi_dot_m = J_w^+ W Omega_m t_des, damped least squares.
  Vec6 wrow;
  wrow << 1.0 / options_.length_scale, 1.0 / options_.length_scale, 1.0 / options_.length_scale,
      options_.orientation_weight, options_.orientation_weight, options_.orientation_weight;
  J_w_.noalias() = wrow.asDiagonal() * J;
  Vec6 t_m;
  t_m.noalias() = Omega_m_ * t_des;
  t_m = wrow.cwiseProduct(t_m);
  Mat6 A;
  A.noalias() = J_w_ * J_w_.transpose();
  A.diagonal().array() += options_.damping;
  for (int i = 0; i < 6; ++i) {
    if (wrow[i] == 0.0) A(i, i) = 1.0;  // unweighted rows carry nothing
  }
  Eigen::LDLT<Mat6> ldlt(A);
  const Vec6 y = ldlt.solve(t_m);
  psi_dot_m_.noalias() = J_w_.transpose() * y;

  // Force branch (V.7-V.8): PI on the projected wrench error; the environment-on-robot sign
  // makes V.8 Psi_dot_f = -K_psi^-1 J^T Omega_f w_des (docs/hybrid.md).
  if (state_.engaged) {
    w_e_.noalias() = Omega_f_ * (w_ref_cache_ - state_.w_filtered);
    state_.integral += dt * w_e_;
    state_.integral = state_.integral.cwiseMax(-options_.integral_limit).cwiseMin(options_.integral_limit);
    w_des_ = options_.kp_force * w_e_ + options_.ki_force * state_.integral;
    Vec6 wf;
    wf.noalias() = Omega_f_ * w_des_;
    gen_.noalias() = J.transpose() * wf;
    K_ = sws_.K_psi;
    for (Eigen::Index i = 0; i < K_.rows(); ++i) {
      if (rigid_[static_cast<size_t>(i)]) K_(i, i) += options_.rigid_stiffness;
    }
    K_ldlt_.compute(K_);
    psi_dot_f_ = K_ldlt_.solve(gen_);
    psi_dot_f_ = -psi_dot_f_;
  } else {
    w_e_.setZero();
    w_des_.setZero();
    psi_dot_f_.setZero();
  }
  state_.psi_dot = psi_dot_m_ + psi_dot_f_;  // V.9
}

void HybridController::command(const Eigen::Ref<const VecX>& lambda) {
  const Robot& robot = *robot_;
  if (options_.compensation) {
    // V.11-V.13: tau_des for the feed-forward wrench, epsilon = K_a^-1 (tau_des + lambda).
    statics::compensation(robot, sws_, state_.psi, state_.w_ff,
                          lambda.size() ? lambda : Eigen::Ref<const VecX>(lambda_zero_),
                          options_.compensation_options);
    q_des_ = kinematics::inverse_position(robot, sws_.kin, state_.psi);
    q_des_ += sws_.epsilon;
  } else {
    q_des_ = kinematics::inverse_position(robot, sws_.kin, state_.psi);
  }
}

const VecX& HybridController::joint_command(const Eigen::Ref<const VecX>& lambda) {
  command(lambda);
  return q_des_;
}

const VecX& HybridController::update(const Eigen::Ref<const Vec6>& t_des,
                                     const Eigen::Ref<const Vec6>& w_ref,
                                     const Eigen::Ref<const Vec6>& w_sensed, double dt,
                                     const Eigen::Ref<const VecX>& lambda) {
  if (!state_.initialized) reset(robot_->psi_home());
  if (!t_des.allFinite() || !w_ref.allFinite() || !w_sensed.allFinite() || !std::isfinite(dt) ||
      !(dt > 0.0) || (lambda.size() != 0 && !lambda.allFinite())) {
    rate_status_ = kRateRejected;
    return q_des_;
  }
  // Low-pass of the sensed wrench (exact discretisation of a first-order lag).
  const double tf = options_.wrench_filter_time_constant;
  const double af = tf > 0.0 ? 1.0 - std::exp(-dt / tf) : 1.0;
  state_.w_filtered += af * (w_sensed - state_.w_filtered);
  w_ref_cache_ = w_ref;

  branches(t_des, dt);

  // V.10, with the robot's straight crossing (theta reflected, delta + pi) as the motion
  // controllers: the plain integration would stall a segment at straight.
  rate_status_ = integrate_rates(*robot_, state_.psi, state_.psi_dot, sws_.kin.J_joint, dt, lo_, hi_,
                                 options_.limits, psi_next_);
  if (!(rate_status_ & kRateRejected)) state_.psi = psi_next_;

  // Feed-forward wrench of V.11 toward Omega_f w_ref (zero when disengaged).
  Vec6 target = Vec6::Zero();
  if (options_.feed_forward && state_.engaged) target.noalias() = Omega_f_ * w_ref;
  const double tc = options_.feed_forward_time_constant;
  const double ac = tc > 0.0 ? 1.0 - std::exp(-dt / tc) : 1.0;
  state_.w_ff += ac * (target - state_.w_ff);

  command(lambda);
  return q_des_;
}

// ---------------------------------------------------------------------------------------------

bool IntrinsicSensingOptions::is_valid(std::string* why) const {
  if (!estimate.is_valid(why)) return false;
  if (!(direction_threshold >= 0.0)) {
    if (why) *why = "direction_threshold: must be >= 0";
    return false;
  }
  if (!(direction_band >= 0.0) || !std::isfinite(direction_band)) {
    if (why) *why = "direction_band: must be a finite number >= 0";
    return false;
  }
  return true;
}

IntrinsicWrenchSensor::IntrinsicWrenchSensor(const Robot& robot, IntrinsicSensingOptions options,
                                             std::vector<const statics::UncertaintyTable*> tables)
    : robot_(&robot), options_(std::move(options)), tables_(std::move(tables)), sws_(robot) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("intrinsic wrench sensing options: " + why);
  const auto& segs = robot.segment_stages();
  if (!tables_.empty() && tables_.size() != segs.size()) {
    throw InputError("uncertainty tables: robot '" + robot.name() + "' has " +
                     std::to_string(segs.size()) + " segments, got " + std::to_string(tables_.size()) +
                     " tables");
  }
  for (size_t s = 0; s < tables_.size(); ++s) {
    const statics::UncertaintyTable* t = tables_[s];
    if (t == nullptr) continue;
    const model::Stage& st = robot.stage(segs[s]);
    if (t->num_values() != st.q_count) {
      throw InputError("uncertainty table of " + st.name + ": has " + std::to_string(t->num_values()) +
                       " values per node, the segment has " + std::to_string(st.q_count) + " actuators");
    }
  }
  direction_.assign(segs.size(), statics::MotionDirection::kBending);
  extreme_.assign(segs.size(), std::numeric_limits<double>::quiet_NaN());
  lambda_ = VecX::Zero(robot.num_q());
  tau_model_ = VecX::Zero(robot.num_q());
  tau_eff_ = VecX::Zero(robot.num_q());
  lambda_other_ = VecX::Zero(robot.num_q());
}

void IntrinsicWrenchSensor::set_capstan_friction(std::vector<statics::CapstanFriction> friction) {
  const size_t n = robot_->segment_stages().size();
  if (!friction.empty() && friction.size() != n) {
    throw InputError("capstan friction: robot '" + robot_->name() + "' has " + std::to_string(n) +
                     " segments, got " + std::to_string(friction.size()) + " friction models");
  }
  for (const statics::CapstanFriction& f : friction) {
    if (f.identified && !(std::isfinite(f.c0) && std::isfinite(f.c1))) {
      throw InputError("capstan friction: c0 and c1 must be finite");
    }
  }
  friction_ = std::move(friction);
  any_friction_ = false;
  for (size_t s = 0; s < friction_.size(); ++s) {
    any_friction_ = any_friction_ || (friction_[s].identified && s < tables_.size() && tables_[s] != nullptr);
  }
}

void IntrinsicWrenchSensor::set_force_calibration(const statics::UncertaintyTable* table) {
  if (table != nullptr && table->num_values() != 12) {
    throw InputError("force calibration table: needs 12 values per node (C row-major, c0), got " +
                     std::to_string(table->num_values()));
  }
  force_calibration_ = table;
}

void IntrinsicWrenchSensor::reset_directions(statics::MotionDirection d) {
  std::fill(direction_.begin(), direction_.end(), d);
  std::fill(extreme_.begin(), extreme_.end(), std::numeric_limits<double>::quiet_NaN());
}

const Vec6& IntrinsicWrenchSensor::update(const Eigen::Ref<const VecX>& psi,
                                          const Eigen::Ref<const VecX>& psi_dot,
                                          const Eigen::Ref<const VecX>& tau_sensed,
                                          const statics::ContactPrior& prior) {
  const Robot& robot = *robot_;
  lambda_.setZero();
  const auto& segs = robot.segment_stages();
  for (size_t s = 0; s < segs.size(); ++s) {
    const model::Stage& st = robot.stage(segs[s]);
    const double theta_dot = psi_dot[st.psi_offset];
    if (options_.direction_band > 0.0) {
      // Play operator: bending drives theta down, straightening up; the direction turns once
      // theta has come back by the band from the furthest point reached.
      const double th = psi[st.psi_offset];
      double& ex = extreme_[s];
      const bool bending = direction_[s] == statics::MotionDirection::kBending;
      if (std::isnan(ex) || (bending ? th < ex : th > ex)) ex = th;
      if (bending ? th > ex + options_.direction_band : th < ex - options_.direction_band) {
        direction_[s] = bending ? statics::MotionDirection::kStraightening : statics::MotionDirection::kBending;
        ex = th;
      }
    } else if (std::abs(theta_dot) > options_.direction_threshold) {
      direction_[s] = statics::motion_direction(theta_dot);
    }
    if (s < tables_.size() && tables_[s] != nullptr) {
      tables_[s]->lookup(direction_[s], psi[st.psi_offset], psi[st.psi_offset + 1],
                         lambda_.segment(st.q_offset, st.q_count));  // V.14
    }
  }
  if (any_friction_) {
    // Capstan friction on the load increment (docs/hybrid.md): the table's lambda_d is the
    // free-space deviation in direction d; what the load cells see beyond it went through the
    // line's friction, e^{s kappa}. s per line from the two tables: the direction whose sensed
    // force has the larger magnitude is the one in which the actuator drives the line.
    tau_model_ = statics::actuation_forces(robot, sws_, psi, Vec6::Zero());
    tau_eff_ = tau_sensed - lambda_;
    for (size_t s = 0; s < segs.size(); ++s) {
      if (s >= friction_.size() || !friction_[s].identified || s >= tables_.size() || tables_[s] == nullptr) continue;
      const model::Stage& st = robot.stage(segs[s]);
      const statics::MotionDirection other = direction_[s] == statics::MotionDirection::kBending
                                                 ? statics::MotionDirection::kStraightening
                                                 : statics::MotionDirection::kBending;
      tables_[s]->lookup(other, psi[st.psi_offset], psi[st.psi_offset + 1],
                         lambda_other_.segment(st.q_offset, st.q_count));
      const double kappa = friction_[s].exponent(psi[st.psi_offset]);
      for (int k = 0; k < st.q_count; ++k) {
        const Eigen::Index a = st.q_offset + k;
        const double here = tau_model_[a] + lambda_[a], there = tau_model_[a] + lambda_other_[a];
        if (!(here * there > 0.0)) continue;  // no consistent friction direction: additive
        const double sgn = std::abs(here) >= std::abs(there) ? 1.0 : -1.0;
        tau_eff_[a] = tau_model_[a] + std::exp(-sgn * kappa) * (tau_sensed[a] - here);
      }
    }
    w_ = statics::estimate_wrench(robot, sws_, psi, tau_eff_, lambda_none_, prior, options_.estimate).w;
  } else {
    w_ = statics::estimate_wrench(robot, sws_, psi, tau_sensed, lambda_, prior, options_.estimate).w;
  }
  if (force_calibration_ != nullptr && !segs.empty()) {
    const model::Stage& st = robot.stage(segs.back());
    Eigen::Map<VecX> out(cal_.data(), 12);
    force_calibration_->lookup(direction_.back(), psi[st.psi_offset], psi[st.psi_offset + 1], out);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> C(cal_.data());
    const Vec3 f = w_.head<3>();
    w_.head<3>().noalias() = C * f;
    w_.head<3>() += cal_.tail<3>();
  }
  return w_;
}

}  // namespace tendril::control
