#include "tendril/control/redundancy.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace tendril::control {

using model::Robot;
using model::Stage;
using model::StageType;

bool RedundancyOptions::is_valid(const Robot& robot, std::string* why) const {
  auto no = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (!(alpha >= 0.0) || !(xi >= 0.0)) return no("alpha, xi: must not be negative");
  if (!(eps_min > 0.0)) return no("eps_min: must be positive");
  if (!(pivot_threshold >= 0.0) || !(max_damping >= 0.0)) return no("pivot_threshold, max_damping: must not be negative");
  if (!(length_scale > 0.0)) return no("length_scale: must be positive");
  if (!weights.empty() && static_cast<int>(weights.size()) != robot.num_psi()) {
    return no("weights: need one per configuration coordinate (" + std::to_string(robot.num_psi()) + ")");
  }
  for (double w : weights) {
    if (!(w > 0.0) || !std::isfinite(w)) return no("weights: must be positive and finite");
  }
  auto rows_ok = [](const std::vector<int>& r) {
    return std::all_of(r.begin(), r.end(), [](int i) { return i >= 0 && i < 5; });
  };
  if (mode == TaskMode::kPrioritized) {
    if (primary_rows.empty() || !rows_ok(primary_rows) || !rows_ok(secondary_rows)) {
      return no("primary_rows/secondary_rows: rows of [vx vy vz wx wy], 0..4, primary not empty");
    }
  }
  return true;
}

FixtureCommand make_fixture_command(const Robot& robot, int k_max) {
  FixtureCommand f;
  f.V_bar = MatX::Zero(robot.num_psi(), std::max(k_max, 1));
  f.psi_dot_fix = VecX::Zero(robot.num_psi());
  return f;
}

double singularity_damping(const Robot& robot, const Eigen::Ref<const VecX>& psi,
                           const RedundancyOptions& o) {
  double eps = o.eps_min;
  for (int s : robot.segment_stages()) {
    const double theta = psi[robot.stage(s).psi_offset];
    // Distance to straight from either side; III.25 assumes theta <= theta_0.
    const double to_straight = std::abs(model::kTheta0 - theta);
    if (model::kTheta0 - to_straight > o.theta_star) {
      eps = std::max(eps, o.alpha * std::exp(-o.xi * to_straight));  // III.25
    }
  }
  return eps;
}

RedundancyResolver::RedundancyResolver(const Robot& robot, RedundancyOptions options)
    : robot_(&robot), options_(std::move(options)) {
  const int n = robot.num_psi();
  w_inv_ = VecX::Ones(n);
  w_static_inv_ = VecX::Ones(n);
  for (int i = 0; i < n && !options_.weights.empty(); ++i) w_static_inv_[i] = 1.0 / options_.weights[static_cast<size_t>(i)];
  psi_dot_ = VecX::Zero(n);
  last_psi_dot_ = VecX::Zero(n);
  tmp_n_ = VecX::Zero(n);
  tmp_n2_ = VecX::Zero(n);
  t_ = VecX::Zero(6);
  J_task_scaled_ = Mat6X::Zero(6, n);
  J_rows_ = Mat6X::Zero(6, n);
  J_rows2_ = Mat6X::Zero(6, n);
  Q_ = Mat6X::Zero(6, n);
  P_ = MatX::Identity(n, n);
  N_ = MatX::Identity(n, n);
  tmp_nn_ = MatX::Zero(n, n);
}

// out = W^-1 J_k^T (J_k W^-1 J_k^T + eps I)^-1 rhs with J_k the first k rows of J_rows_.
void RedundancyResolver::solve_rows(int k, const Eigen::Ref<const VecX>& rhs, VecX& out) {
  Mat6 A = Mat6::Identity();
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j <= i; ++j) {
      double a = 0.0;
      for (Eigen::Index c = 0; c < J_rows_.cols(); ++c) a += J_rows_(i, c) * w_inv_[c] * J_rows_(j, c);
      A(i, j) = A(j, i) = a;
    }
    A(i, i) += eps_;
  }
  // Damping for singularities other than straight segments (III.25 covers those).
  Eigen::LDLT<Mat6> ldlt(A);
  double pivot = 1e300;
  for (int i = 0; i < k; ++i) pivot = std::min(pivot, std::abs(ldlt.vectorD()[i]) - eps_);
  const double th = options_.pivot_threshold;
  if (pivot < th) {
    const double extra = options_.max_damping * (1.0 - std::max(pivot, 0.0) / th) * (1.0 - std::max(pivot, 0.0) / th);
    if (extra > eps_) {
      for (int i = 0; i < k; ++i) A(i, i) += extra - eps_;
      ldlt.compute(A);
    }
  }
  Vec6 b = Vec6::Zero();
  b.head(k) = rhs.head(k);
  const Vec6 y = ldlt.solve(b);
  out.noalias() = J_rows_.topRows(k).transpose() * y.head(k);
  out.array() *= w_inv_.array();
}

// N_ = I - J^+ J for the first k rows of J_rows_.
void RedundancyResolver::null_projector(int k) {
  Mat6 A = Mat6::Identity();
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j <= i; ++j) {
      double a = 0.0;
      for (Eigen::Index c = 0; c < J_rows_.cols(); ++c) a += J_rows_(i, c) * w_inv_[c] * J_rows_(j, c);
      A(i, j) = A(j, i) = a;
    }
    A(i, i) += eps_;
  }
  const Eigen::LDLT<Mat6> ldlt(A);
  Q_.setZero();
  Q_.topRows(k) = J_rows_.topRows(k);
  Q_ = ldlt.solve(Q_);  // rows beyond k stay zero (identity padding)
  tmp_nn_.noalias() = J_rows_.topRows(k).transpose() * Q_.topRows(k);
  N_.setIdentity();
  for (Eigen::Index r = 0; r < N_.rows(); ++r) N_.row(r) -= w_inv_[r] * tmp_nn_.row(r);
}

const VecX& RedundancyResolver::solve(const Eigen::Ref<const VecX>& psi, const Mat6X& J_task,
                                      const Mat3& R_0T, const Vec6& t_des,
                                      const FixtureCommand* fixture, const VecX* psi_dot_0) {
  const Robot& robot = *robot_;
  const int n = robot.num_psi();
  const RedundancyOptions& o = options_;
  eps_ = singularity_damping(robot, psi, o);

  // Weights: static ones and, for theta coordinates moving toward a limit, VI.19 generalised.
  w_inv_ = w_static_inv_;
  if (o.joint_limit_weights) {
    for (int s : robot.segment_stages()) {
      const Stage& st = robot.stage(s);
      const int j = st.psi_offset;
      const double lo = st.segment.theta_min, hi = st.segment.theta_max, th = psi[j];
      const double a = std::max(hi - th, 1e-9), b = std::max(th - lo, 1e-9);
      const double g = (hi - lo) * (hi - lo) * (2.0 * th - hi - lo) / (4.0 * a * a * b * b);
      if (g * last_psi_dot_[j] > 0.0) {
        w_inv_[j] /= std::min(1.0 + std::abs(g), o.max_weight);
      }
    }
  }

  // Task rows, translational rows scaled by 1/length_scale.
  Vec6 t = t_des;
  t.head<3>() /= o.length_scale;
  J_task_scaled_ = J_task;
  J_task_scaled_.topRows<3>() /= o.length_scale;
  int k = 6;
  if (o.mode != TaskMode::kFull) {
    // III.30-III.31: twist and Jacobian in the tool frame, roll row dropped.
    J_rows2_.topRows<3>().noalias() = R_0T.transpose() * J_task_scaled_.topRows<3>();
    J_rows2_.bottomRows<3>().noalias() = R_0T.transpose() * J_task_scaled_.bottomRows<3>();
    Vec6 tt;
    tt.head<3>() = R_0T.transpose() * t.head<3>();
    tt.tail<3>() = R_0T.transpose() * t.tail<3>();
    t = tt;
    J_task_scaled_ = J_rows2_;
    k = 5;
  }

  // Fixture: orthonormal basis of the forbidden directions, P = I - Q Q^T (III.38-III.39).
  P_.setIdentity();
  psi_dot_.setZero();
  if (fixture && fixture->active && fixture->k > 0) {
    Q_.setZero();  // reuse rows of Q_ as the basis (k <= 6)
    int rank = 0;
    for (int c = 0; c < fixture->k && rank < 6; ++c) {
      tmp_n_ = fixture->V_bar.col(c);
      for (int r = 0; r < rank; ++r) tmp_n_ -= Q_.row(r).dot(tmp_n_) * Q_.row(r).transpose();
      const double nrm = tmp_n_.norm();
      if (nrm > 1e-12) Q_.row(rank++) = tmp_n_.transpose() / nrm;
    }
    P_.noalias() -= Q_.topRows(rank).transpose() * Q_.topRows(rank);
    // Psi_dot_fix restricted to the forbidden span (k_d P_bar u, III.41).
    psi_dot_.noalias() = Q_.topRows(rank).transpose() * (Q_.topRows(rank) * fixture->psi_dot_fix);
    // The task loses what the fixture motion already does.
    Vec6 Jfix = J_task_scaled_ * psi_dot_;
    t -= Jfix;
    J_rows2_.noalias() = J_task_scaled_ * P_;
    J_task_scaled_ = J_rows2_;
  }

  if (o.mode == TaskMode::kPrioritized) {
    // III.37 with the typo (I - J_p^+ J_p^T) read as I - J_p^+ J_p.
    const int kp = static_cast<int>(o.primary_rows.size());
    const int ks = static_cast<int>(o.secondary_rows.size());
    Vec6 tp = Vec6::Zero(), ts = Vec6::Zero();
    for (int i = 0; i < kp; ++i) {
      J_rows_.row(i) = J_task_scaled_.row(o.primary_rows[static_cast<size_t>(i)]);
      tp[i] = t[o.primary_rows[static_cast<size_t>(i)]];
    }
    solve_rows(kp, tp, tmp_n_);  // J_p^+ S_p t
    null_projector(kp);          // N_p
    for (int i = 0; i < ks; ++i) {
      J_rows_.row(i) = J_task_scaled_.row(o.secondary_rows[static_cast<size_t>(i)]);
      ts[i] = t[o.secondary_rows[static_cast<size_t>(i)]];
    }
    if (ks > 0) {
      solve_rows(ks, ts, tmp_n2_);  // J_s^+ S_s t
      tmp_n_.noalias() += N_ * tmp_n2_;
    }
    // Null space of both tasks for the secondary rates: rebuild with all task rows.
    for (int i = 0; i < kp; ++i) J_rows_.row(i) = J_task_scaled_.row(o.primary_rows[static_cast<size_t>(i)]);
    for (int i = 0; i < ks; ++i) J_rows_.row(kp + i) = J_task_scaled_.row(o.secondary_rows[static_cast<size_t>(i)]);
    k = std::min(kp + ks, 6);
  } else {
    J_rows_.topRows(k) = J_task_scaled_.topRows(k);
    solve_rows(k, t.head(k), tmp_n_);  // III.23 / III.27 / III.28
  }
  if (psi_dot_0) {
    null_projector(k);  // III.26
    tmp_n_.noalias() += N_ * (*psi_dot_0);
  }
  psi_dot_.noalias() += P_ * tmp_n_;
  (void)n;
  last_psi_dot_ = psi_dot_;
  return psi_dot_;
}

}  // namespace tendril::control
