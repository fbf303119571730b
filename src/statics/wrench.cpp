#include "tendril/statics/wrench.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "tendril/model/error.hpp"

namespace tendril::statics {

using model::Robot;

bool WrenchEstimateOptions::is_valid(std::string* why) const {
  if (!(length_scale >= 0.0) || !std::isfinite(length_scale)) {
    if (why != nullptr) *why = "length_scale: must be a finite number >= 0 (0: the segment lengths)";
    return false;
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    if (why != nullptr) *why = "rank_tolerance: must be in (0, 1)";
    return false;
  }
  return true;
}

namespace {

using SmallMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 6, 1>;

bool in_span_complement(const Mat6& basis, int first, int count, int axis) {
  // Axis e_axis has no component along columns [first, first + count) of an orthonormal basis.
  double s = 0.0;
  for (int c = first; c < first + count; ++c) s += basis(axis, c) * basis(axis, c);
  return s < 1e-12;
}

}  // namespace

const WrenchEstimate& estimate_wrench(const Robot& robot, StaticsWorkspace& sws,
                                      const Eigen::Ref<const VecX>& psi,
                                      const Eigen::Ref<const VecX>& tau_sensed,
                                      const Eigen::Ref<const VecX>& lambda, const ContactPrior& prior,
                                      const WrenchEstimateOptions& options) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  std::string why;
  if (!options.is_valid(&why)) throw InputError("wrench estimate options: " + why);
  if (tau_sensed.size() != robot.num_q()) {
    throw InputError("tau_sensed: expected " + std::to_string(robot.num_q()) +
                     " actuation forces, got " + std::to_string(tau_sensed.size()));
  }
  if (lambda.size() != 0 && lambda.size() != robot.num_q()) {
    throw InputError("lambda: expected " + std::to_string(robot.num_q()) +
                     " force deviations or none, got " + std::to_string(lambda.size()));
  }
  int s = 0;
  for (const SegmentEnergyModel& seg : sws.segments) s += seg.passive ? 0 : 2;
  if (s > kMaxSensedCoordinates) {
    throw InputError("wrench estimation: robot '" + robot.name() + "' has more than " +
                     std::to_string(kMaxSensedCoordinates / 2) + " segments");
  }
  WrenchEstimate& out = sws.wrench;
  double l_c = options.length_scale;
  if (l_c == 0.0) {
    for (const SegmentEnergyModel& seg : sws.segments) l_c += seg.length;
  }
  out.length_scale = l_c;

  energy_gradient_hessian(robot, sws, psi);
  kinematics::forward_kinematics(robot, sws.kin, psi);
  kinematics::task_jacobian(robot, sws.kin);
  kinematics::joint_jacobian(robot, sws.kin, psi);

  // Generalised force on the segment coordinates (V.15 first term, V.30):
  // f = grad U - J_joint^T (tau_sensed - lambda), seen through J~_task^T w = f.
  sws.scratch_m = tau_sensed;
  if (lambda.size() != 0) sws.scratch_m -= lambda;
  sws.A_sensed.resize(6, s);
  sws.f_sensed.resize(s);
  int col = 0;
  for (const SegmentEnergyModel& seg : sws.segments) {
    if (seg.passive) continue;  // reacted by the environment, not seen by load cells
    for (int c = 0; c < 2; ++c, ++col) {
      const int j = seg.theta_index + c;
      sws.f_sensed[col] = sws.grad_U[j] - sws.kin.J_joint.col(j).dot(sws.scratch_m);
      sws.A_sensed.block<3, 1>(0, col) = sws.kin.J_task.block<3, 1>(0, j);
      // Scaled coordinates w~ = [f; m / l_c]: J^T w = (T^-1 J)^T w~, T^-1 = diag(1, 1, 1, l_c...).
      sws.A_sensed.block<3, 1>(3, col) = l_c * sws.kin.J_task.block<3, 1>(3, j);
    }
  }

  // Sensed directions: left singular vectors u_i of J~ (6 x s) with s_i > tol s_max, and the
  // minimum-norm solution of J~^T w~ = f, sum u_i (v_i^T f) / s_i (V.15 first term).
  out.singular_values.setZero();
  Vec6 w_scaled = Vec6::Zero();
  int r = 0;
  if (s == 2) {
    // One segment: the 2 x 2 Gram matrix in closed form (u_i = J~ v_i / s_i), then the
    // complement of the sensed plane from a Householder QR.
    Eigen::SelfAdjointEigenSolver<Mat2> eig;
    eig.computeDirect(Mat2(sws.A_sensed.transpose() * sws.A_sensed));
    const Vec2 lam = eig.eigenvalues().cwiseMax(0.0);  // ascending
    out.singular_values[0] = std::sqrt(lam[1]);
    out.singular_values[1] = std::sqrt(lam[0]);
    for (int i = 1; i >= 0; --i) {
      if (!(lam[i] > 0.0) || !(lam[i] > options.rank_tolerance * options.rank_tolerance * lam[1])) continue;
      const double sigma = std::sqrt(lam[i]);
      const Vec2 v = eig.eigenvectors().col(i);
      out.directions.col(r) = sws.A_sensed * v / sigma;
      w_scaled += out.directions.col(r) * (v.dot(sws.f_sensed) / sigma);
      ++r;
    }
    if (r == 0) {
      out.directions.setIdentity();
    } else {
      Eigen::HouseholderQR<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, 2>> qr(
          out.directions.leftCols(r));
      const Mat6 Q = qr.householderQ();
      out.directions.rightCols(6 - r) = Q.rightCols(6 - r);
    }
  } else {
    sws.svd.compute(sws.A_sensed, Eigen::ComputeFullU | Eigen::ComputeThinV);
    const auto& sv = sws.svd.singularValues();
    const int kmax = static_cast<int>(sv.size());
    for (int i = 0; i < std::min(kmax, 6); ++i) out.singular_values[i] = sv[i];
    const double smax = kmax > 0 ? sv[0] : 0.0;
    while (r < kmax && r < 6 && sv[r] > options.rank_tolerance * smax && sv[r] > 0.0) ++r;
    out.directions = sws.svd.matrixU();
    for (int i = 0; i < r; ++i) {
      w_scaled += out.directions.col(i) * (sws.svd.matrixV().col(i).dot(sws.f_sensed) / sv[i]);
    }
  }
  out.sensed_rank = r;
  out.w_sensed = w_scaled;

  // A priori contact (V.16-V.20): minimise (w~ - w~_se)^T S (w~ - w~_se) over the unsensed
  // directions N: (N^T S N) z = N^T S (w~_se - w~_0), S = diag(m m^T, I) in scaled coordinates.
  const int k_free = 6 - r;
  out.unresolved.setZero();
  out.unresolved_count = 0;
  if (prior.active && k_free > 0) {
    const Vec3 m = prior.n_t.cross(prior.n_n);
    Vec6 w_se = Vec6::Zero();
    w_se.head<3>() = prior.c_t * prior.n_t + prior.c_n * prior.n_n;  // V.20
    const Vec6 d = w_se - w_scaled;
    const auto N = out.directions.rightCols(k_free);
    // S = diag(m m^T, I) (V.19): N^T S N = a a^T + N_m^T N_m with a = N_f^T m.
    const SmallVec a = N.topRows<3>().transpose() * m;
    const SmallMat M = a * a.transpose() + N.bottomRows<3>().transpose() * N.bottomRows<3>();
    const SmallVec rhs = a * m.dot(d.head<3>()) + N.bottomRows<3>().transpose() * d.tail<3>();
    Eigen::LDLT<SmallMat> ldlt(M);
    const double d_min = ldlt.vectorD().cwiseAbs().minCoeff();
    if (ldlt.info() == Eigen::Success && d_min > options.rank_tolerance) {
      const SmallVec z = ldlt.solve(rhs);
      w_scaled += N * z;
    } else {
      // Some directions are not constrained by the prior either: find and report them.
      Eigen::SelfAdjointEigenSolver<SmallMat> eig(M);
      const auto& mu = eig.eigenvalues();
      for (int i = 0; i < k_free; ++i) {
        const Vec6 dir = N * eig.eigenvectors().col(i);
        if (mu[i] > options.rank_tolerance) {
          w_scaled += dir * (eig.eigenvectors().col(i).dot(rhs) / mu[i]);
        } else {
          out.unresolved.col(out.unresolved_count++) = dir;
        }
      }
    }
  } else {
    for (int i = 0; i < k_free; ++i) out.unresolved.col(out.unresolved_count++) = out.directions.col(r + i);
  }
  out.w = w_scaled;
  out.w.tail<3>() *= l_c;  // back from scaled coordinates
  out.w_sensed.tail<3>() *= l_c;
  for (int a = 0; a < 6; ++a) {
    out.axis_sensed[static_cast<size_t>(a)] = in_span_complement(out.directions, r, k_free, a);
    out.axis_determined[static_cast<size_t>(a)] =
        in_span_complement(out.unresolved, 0, out.unresolved_count, a);
  }

  // Pure tip force (point contact, no moment): force directions the load cells see, by
  // pivoted Gram-Schmidt on the force rows of J~ (3 x s); the rest completes a right-handed basis.
  {
    Mat3 F = Mat3::Zero();
    int rf = 0;
    double first = 0.0;
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxSensedCoordinates> A =
        sws.A_sensed.topRows<3>();
    while (rf < 3) {
      int best = -1;
      double best_norm = 0.0;
      for (int c = 0; c < s; ++c) {
        const double nrm = A.col(c).norm();
        if (nrm > best_norm) {
          best_norm = nrm;
          best = c;
        }
      }
      if (rf == 0) first = best_norm;
      if (best < 0 || !(best_norm > options.rank_tolerance * first) || best_norm == 0.0) break;
      F.col(rf) = A.col(best) / best_norm;
      for (int c = 0; c < s; ++c) A.col(c) -= F.col(rf) * F.col(rf).dot(A.col(c));
      ++rf;
    }
    out.force_sensed_rank = rf;
    if (rf == 0) F.setIdentity();
    if (rf == 1) {
      const Vec3 seed = std::abs(F(0, 0)) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      F.col(1) = (seed - F.col(0) * F.col(0).dot(seed)).normalized();
    }
    if (rf <= 2) F.col(2) = F.col(0).cross(F.col(1));
    out.force_directions = F;
  }
  return out;
}

}  // namespace tendril::statics
