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
  if (shape_iterations < 0 || shape_iterations > 20) {
    if (why != nullptr) *why = "shape_iterations: must be in [0, 20]";
    return false;
  }
  if (shape_cells < 2 || shape_cells > kMaxShapeCells) {
    if (why != nullptr) *why = "shape_cells: must be in [2, " + std::to_string(kMaxShapeCells) + "]";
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

// --- Shape under a tip load (loaded_task_columns; docs/statics.md) -----------------------------

// Constant-curvature cell of length h with body-frame curvature u and unit tangent speed
// (v = e3): the SE(3) exponential of [e3; u] h.
Pose cell_transform(const Vec3& u, double h) {
  const Vec3 r = u * h;
  const double phi2 = r.squaredNorm();
  double A, B, C;  // sin(phi)/phi, (1 - cos phi)/phi^2, (phi - sin phi)/phi^3
  if (phi2 < 0.01) {
    // Series to phi^6 (the next terms are below 3e-13 for phi < 0.1).
    A = 1.0 - phi2 / 6.0 * (1.0 - phi2 / 20.0 * (1.0 - phi2 / 42.0));
    B = 0.5 - phi2 / 24.0 * (1.0 - phi2 / 30.0 * (1.0 - phi2 / 56.0));
    C = 1.0 / 6.0 - phi2 / 120.0 * (1.0 - phi2 / 42.0 * (1.0 - phi2 / 72.0));
  } else {
    const double phi = std::sqrt(phi2);
    A = std::sin(phi) / phi;
    B = (1.0 - std::cos(phi)) / phi2;
    C = (phi - std::sin(phi)) / (phi2 * phi);
  }
  Mat3 K;
  K << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  const Mat3 K2 = K * K;
  Pose X;
  X.R = Mat3::Identity() + A * K + B * K2;
  X.p = h * (Vec3::UnitZ() + B * K.col(2) + C * K2.col(2));
  return X;
}

// Curvature of every cell set to the arc's, and du_cc/dtheta, du_cc/ddelta of each segment
// (kinematics::segment_curvature: u = beta / L [sin delta, cos delta, 0], beta = pi/2 - theta).
void shape_init(StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi, int cells) {
  for (size_t k = 0; k < sws.segments.size(); ++k) {
    const SegmentEnergyModel& seg = sws.segments[k];
    LoadedSegmentShape& sh = sws.shape[k];
    const double L = seg.length, beta = model::kTheta0 - psi[seg.theta_index], delta = psi[seg.theta_index + 1];
    const double cd = std::cos(delta), sd = std::sin(delta);
    const Vec3 u(beta / L * sd, beta / L * cd, 0.0);
    for (int c = 0; c < cells; ++c) sh.u[static_cast<size_t>(c)] = u;
    sh.du_theta = Vec3(-sd / L, -cd / L, 0.0);
    sh.du_delta = Vec3(beta / L * cd, -beta / L * sd, 0.0);
  }
}

// Frames of the chain with the cells' curvatures (segments) and the kinematics' local
// transforms (every other stage).
void shape_frames(const Robot& robot, StaticsWorkspace& sws, int cells) {
  Pose X = robot.X_WB();
  size_t k = 0;
  for (int i = 0; i < robot.num_stages(); ++i) {
    if (robot.stage(i).type != model::StageType::kSegment) {
      X = X * sws.kin.X_local[static_cast<size_t>(i)];
      continue;
    }
    LoadedSegmentShape& sh = sws.shape[k];
    const double h = sws.segments[k].length / cells;
    sh.node[0] = X;
    for (int c = 0; c < cells; ++c) {
      const Pose half = cell_transform(sh.u[static_cast<size_t>(c)], 0.5 * h);
      sh.mid[static_cast<size_t>(c)] = X * half;
      X = sh.mid[static_cast<size_t>(c)] * half;
      sh.node[static_cast<size_t>(c) + 1] = X;
    }
    ++k;
  }
  sws.shape_tip = X;
}

// Section moments of the tip wrench on the current frames, body frame: the new curvatures.
void shape_update(StaticsWorkspace& sws, const Vec6& w, const Eigen::Ref<const VecX>& psi, int cells) {
  const Vec3 f = w.head<3>(), m = w.tail<3>(), p_tip = sws.shape_tip.p;
  for (size_t k = 0; k < sws.segments.size(); ++k) {
    const SegmentEnergyModel& seg = sws.segments[k];
    if (seg.passive) continue;  // held by its environment: its arc is measured, not loaded
    LoadedSegmentShape& sh = sws.shape[k];
    const double L = seg.length, beta = model::kTheta0 - psi[seg.theta_index], delta = psi[seg.theta_index + 1];
    const Vec3 u_cc(beta / L * std::sin(delta), beta / L * std::cos(delta), 0.0);
    Vec3 mean = Vec3::Zero();
    for (int c = 0; c < cells; ++c) {
      const Pose& Xm = sh.mid[static_cast<size_t>(c)];
      const Vec3 mb = Xm.R.transpose() * ((p_tip - Xm.p).cross(f) + m);
      sh.u[static_cast<size_t>(c)] = mb;  // the moment, until the mean is known
      mean += mb;
    }
    mean /= cells;
    for (int c = 0; c < cells; ++c) {
      Vec3& u = sh.u[static_cast<size_t>(c)];
      const Vec3 mb = u;
      u.x() = u_cc.x() + (mb.x() - mean.x()) / seg.EI_total;
      u.y() = u_cc.y() + (mb.y() - mean.y()) / seg.EI_total;
      u.z() = mb.z() / seg.GJ_total;
    }
  }
}

// Tip twist of a uniform body-frame curvature change du along segment k (Simpson per cell):
// [int (R du) x (p_tip - p) ds; int R du ds].
Vec6 shape_column(const StaticsWorkspace& sws, size_t k, const Vec3& du, int cells) {
  const LoadedSegmentShape& sh = sws.shape[k];
  const double h = sws.segments[k].length / cells;
  const Vec3& p_tip = sws.shape_tip.p;
  auto g = [&](const Pose& X, double weight, Vec6& acc) {
    const Vec3 a = X.R * du;
    acc.head<3>() += weight * a.cross(p_tip - X.p);
    acc.tail<3>() += weight * a;
  };
  Vec6 col = Vec6::Zero();
  for (int c = 0; c < cells; ++c) {
    g(sh.node[static_cast<size_t>(c)], h / 6.0, col);
    g(sh.mid[static_cast<size_t>(c)], 4.0 * h / 6.0, col);
    g(sh.node[static_cast<size_t>(c) + 1], h / 6.0, col);
  }
  return col;
}

void shape_columns(StaticsWorkspace& sws, int cells) {
  int col = 0;
  for (size_t k = 0; k < sws.segments.size(); ++k) {
    if (sws.segments[k].passive) continue;
    sws.A_loaded.col(col++) = shape_column(sws, k, sws.shape[k].du_theta, cells);
    sws.A_loaded.col(col++) = shape_column(sws, k, sws.shape[k].du_delta, cells);
  }
}

// V.15-V.20 on the sensed map sws.A_sensed (6 x s, scaled rows) and sws.f_sensed: the estimate
// and its observability report in sws.wrench.
void solve_sensed(StaticsWorkspace& sws, int s, const ContactPrior& prior, const WrenchEstimateOptions& options,
                  double l_c) {
  WrenchEstimate& out = sws.wrench;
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
}

int sensed_coordinates(const StaticsWorkspace& sws) {
  int s = 0;
  for (const SegmentEnergyModel& seg : sws.segments) s += seg.passive ? 0 : 2;
  return s;
}

}  // namespace

const SensedMap& loaded_task_columns(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi,
                                     const Vec6& w, int iterations, int cells) {
  check_workspace(robot, sws);
  kinematics::check_psi(robot, psi);
  if (cells < 2 || cells > kMaxShapeCells) {
    throw InputError("loaded task columns: cells must be in [2, " + std::to_string(kMaxShapeCells) + "]");
  }
  if (iterations < 0) throw InputError("loaded task columns: iterations must be >= 0");
  if (!w.allFinite()) throw InputError("loaded task columns: the wrench must be finite");
  const int s = sensed_coordinates(sws);
  if (s > kMaxSensedCoordinates) {
    throw InputError("loaded task columns: robot '" + robot.name() + "' has more than " +
                     std::to_string(kMaxSensedCoordinates / 2) + " segments");
  }
  kinematics::forward_kinematics(robot, sws.kin, psi);
  shape_init(sws, psi, cells);
  for (int it = 0; it < iterations; ++it) {
    shape_frames(robot, sws, cells);
    shape_update(sws, w, psi, cells);
  }
  shape_frames(robot, sws, cells);
  sws.A_loaded.resize(6, s);
  shape_columns(sws, cells);
  return sws.A_loaded;
}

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

  solve_sensed(sws, s, prior, options, l_c);
  if (options.shape_iterations > 0) {
    // The lever of the estimated wrench on the segments' loaded shape (loaded_task_columns),
    // re-estimated with it: one shape pass per iteration from the last estimate.
    const int cells = options.shape_cells;
    shape_init(sws, psi, cells);
    shape_frames(robot, sws, cells);
    for (int it = 0; it < options.shape_iterations; ++it) {
      shape_update(sws, out.w, psi, cells);
      shape_frames(robot, sws, cells);
      sws.A_loaded.resize(6, s);
      shape_columns(sws, cells);
      sws.A_sensed.topRows<3>() = sws.A_loaded.topRows<3>();
      sws.A_sensed.bottomRows<3>() = l_c * sws.A_loaded.bottomRows<3>();
      solve_sensed(sws, s, prior, options, l_c);
    }
  }
  return out;
}

}  // namespace tendril::statics
