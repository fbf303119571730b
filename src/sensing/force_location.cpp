#include "tendril/sensing/force_location.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/minimize.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"

namespace tendril::sensing {

bool ForceLocationOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(before_s >= 0.0) || !std::isfinite(before_s)) return fail("force_location.before_s: must be >= 0 [s]");
  if (!(after_s >= 0.0) || !std::isfinite(after_s)) return fail("force_location.after_s: must be >= 0 [s]");
  if (!(change_level >= 0.0) || !std::isfinite(change_level)) {
    return fail("force_location.change_level: must be >= 0 [N m] (0: read at after_s)");
  }
  if (!(average_s >= 0.0) || !std::isfinite(average_s)) return fail("force_location.average_s: must be >= 0 [s]");
  if (grid < 4 || grid > 1000) return fail("force_location.grid: must be in [4, 1000]");
  if (!(min_explained >= 0.0 && min_explained < 1.0)) return fail("force_location.min_explained: must be in [0, 1)");
  if (!(model_error >= 0.0) || !std::isfinite(model_error)) return fail("force_location.model_error: must be >= 0");
  if (!(max_std_fraction > 0.0) || !std::isfinite(max_std_fraction)) {
    return fail("force_location.max_std_fraction: must be > 0");
  }
  if (!(identify_ratio > 0.0 && identify_ratio <= 1.0)) {
    return fail("force_location.identify_ratio: must be in (0, 1]");
  }
  if (!(history_s > 0.0) || !std::isfinite(history_s)) return fail("force_location.history_s: must be > 0 [s]");
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return fail("force_location.rate_hz: must be > 0 [Hz]");
  return true;
}

ForceLocator::ForceLocator(const model::Robot& robot, const Options& options)
    : robot_(&robot), options_(options), ws_(robot), sws_(robot), eig_(robot.num_psi()) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError(why);
  const int n = robot.num_psi();
  for (int s : robot.segment_stages()) {
    const model::Stage& st = robot.stage(s);
    stage_.push_back(s);
    psi_offset_.push_back(st.psi_offset);
    // The stages up to this one move its points (chain order): their coordinates.
    int moving = 0;
    for (int j = 0; j <= s; ++j) moving += robot.stage(j).psi_count;
    moving_.push_back(moving);
  }
  const auto size = static_cast<size_t>(std::ceil(options_.history_s * options_.rate_hz)) + 1;
  ring_.resize(size);
  for (Sample& r : ring_) {
    r.psi = VecX::Zero(n);
    r.rho = VecX::Zero(n);
  }
  G_ = MatX::Zero(n, n);
  K_pinv_ = MatX::Zero(n, n);
  JKJ_ = MatX::Zero(n, n);
  Jc_ = MatX::Zero(3, n);
  A_.resize(n, 3);
  d_ = VecX::Zero(n);
  tmp_a_ = VecX::Zero(n);
  tmp_b_ = VecX::Zero(n);
  psi_ = VecX::Zero(n);
}

void ForceLocator::reset() {
  head_ = 0;
  count_ = 0;
}

void ForceLocator::update(double t, const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& rho) {
  if (psi.size() != psi_.size() || rho.size() != psi_.size()) {
    throw InputError("force location: psi and rho must have " + std::to_string(psi_.size()) + " entries");
  }
  if (!psi.allFinite() || !rho.allFinite()) return;  // a bad sample is not kept
  Sample& s = ring_[static_cast<size_t>(head_)];
  s.t = t;
  s.psi = psi;
  s.rho = rho;
  head_ = (head_ + 1) % static_cast<int>(ring_.size());
  count_ = std::min(count_ + 1, static_cast<int>(ring_.size()));
}

bool ForceLocator::observable(int k) const {
  return k >= 0 && k < static_cast<int>(moving_.size()) && moving_[static_cast<size_t>(k)] >= 4;
}

bool ForceLocator::mean_over(double t0, double t1, VecX& out, const VecX** psi_last) const {
  out.setZero();
  int used = 0;
  const int size = static_cast<int>(ring_.size());
  for (int i = 0; i < count_; ++i) {
    const Sample& s = ring_[static_cast<size_t>((head_ - 1 - i + 2 * size) % size)];
    if (s.t > t1 + 1e-9) continue;
    if (s.t < t0 - 1e-9) break;  // newest first: the rest are older
    if (used == 0 && psi_last != nullptr) *psi_last = &s.psi;
    out += s.rho;
    ++used;
  }
  if (used == 0) return false;
  out /= used;
  return true;
}

void ForceLocator::prepare(int k, const Eigen::Ref<const VecX>& psi) {
  const int n = static_cast<int>(psi.size());
  const int stage = stage_[static_cast<size_t>(k)];
  length_ = robot_->stage(stage).segment.length;
  // G = (J^T K_a J) K_psi^+ (1), K_psi symmetric (Hessians); its null directions (delta at a
  // straight segment) carry no force.
  const MatX& K = statics::configuration_stiffness(*robot_, sws_, psi, Vec6::Zero());
  eig_.compute(K);
  const VecX& lam = eig_.eigenvalues();
  const double cut = 1e-9 * std::max(1e-300, lam.cwiseAbs().maxCoeff());
  K_pinv_.setZero();
  for (int i = 0; i < n; ++i) {
    if (std::abs(lam[i]) <= cut) continue;
    K_pinv_.noalias() += (1.0 / lam[i]) * eig_.eigenvectors().col(i) * eig_.eigenvectors().col(i).transpose();
  }
  const MatX& J = kinematics::joint_jacobian(*robot_, ws_, psi);
  JKJ_.noalias() = J.transpose() * sws_.K_a.asDiagonal() * J;
  G_.noalias() = JKJ_ * K_pinv_;
  // The frames at psi: the segment's base frame, and the proximal stages' twists that fit()
  // moves to the point (kinematics::base_point_jacobian).
  kinematics::forward_kinematics(*robot_, ws_, psi);
  X_0B_ = kinematics::stage_base_frame(*robot_, ws_, stage);
  psi_ = psi;  // the configuration fit() reads
}

double ForceLocator::fit(int k, double sigma, Vec3& F) {
  const int own = psi_offset_[static_cast<size_t>(k)];
  const double L = length_;
  // The arc [0, sigma] is a segment of length sigma bent by (theta0 - theta) sigma / L
  // (segment_frame_at): its end-disk Jacobian, with d theta_sigma / d theta = sigma / L.
  const double theta_s = model::kTheta0 - (model::kTheta0 - psi_[own]) * (sigma / L);
  Pose X_BP;
  Mat62 J_arc;
  kinematics::segment_pose_jacobian(sigma, theta_s, psi_[own + 1], X_BP, J_arc);
  const Vec3 p = X_0B_.transform(X_BP.p);  // the point, in {0}
  kinematics::base_point_jacobian(*robot_, ws_, stage_[static_cast<size_t>(k)], p, Jc_);
  Jc_.col(own) = X_0B_.R * ((sigma / L) * J_arc.block<3, 1>(0, 0));
  Jc_.col(own + 1) = X_0B_.R * J_arc.block<3, 1>(0, 1);
  A_.noalias() = G_ * Jc_.transpose();
  const Mat3 N = A_.transpose() * A_;
  const Vec3 b = A_.transpose() * d_;
  const Eigen::LDLT<Mat3> ldlt(N);
  F = ldlt.solve(b);
  if (!F.allFinite()) F.setZero();
  tmp_a_.noalias() = A_ * F;
  tmp_a_ -= d_;
  return tmp_a_.squaredNorm();
}

bool ForceLocator::estimate(int k, double t_contact, ForceContactEstimate& out) {
  out = ForceContactEstimate{};
  out.segment = k;
  if (!observable(k) || count_ < 2) return false;
  const int size = static_cast<int>(ring_.size());
  const Sample& last = ring_[static_cast<size_t>((head_ - 1 + size) % size)];
  const Sample& oldest = ring_[static_cast<size_t>((head_ - count_ + size) % size)];
  const double t_ref = t_contact - options_.before_s;
  const double t_first = t_contact + options_.after_s;
  if (oldest.t > t_ref - options_.average_s + 1e-9 || last.t <= t_contact || last.t + 1e-9 < t_first) return false;
  if (!mean_over(t_ref - options_.average_s, t_ref, tmp_b_)) return false;
  // The reading: the first sample from t_first on whose change reaches change_level (oldest
  // first), else the latest; at t_first itself without a level (0 with after_s 0: the latest).
  double t_read = last.t;
  bool level = false;
  if (options_.change_level > 0.0 || options_.after_s > 0.0) {
    for (int i = count_ - 1; i >= 0; --i) {
      const Sample& s = ring_[static_cast<size_t>((head_ - 1 - i + 2 * size) % size)];
      if (s.t + 1e-9 < t_first) continue;
      t_read = s.t;
      if (options_.change_level <= 0.0) break;
      mean_over(s.t - options_.average_s, s.t, d_);
      if ((d_ - tmp_b_).norm() >= options_.change_level) {
        level = true;
        break;
      }
      t_read = last.t;
    }
  }
  if (!locate_at(k, t_ref, t_read, out)) out.valid = false;
  // The latest reading too: the one whose fit explains more of its change is kept. A late
  // reading carries more of a slowly loaded contact; (1) fails on it where the robot has
  // departed from the command, and its fit then explains less (docs/sensing.md).
  if (options_.compare_latest && level && t_read < last.t) {
    ForceContactEstimate late;
    late.segment = k;
    if (locate_at(k, t_ref, last.t, late) && (!out.valid || late.explained > out.explained)) out = late;
  }
  return out.valid;
}

bool ForceLocator::locate_at(int k, double t_ref, double t_read, ForceContactEstimate& out) {
  const VecX* psi_read = nullptr;
  if (!mean_over(t_read - options_.average_s, t_read, d_, &psi_read)) return false;
  d_ -= tmp_b_;  // the reference mean estimate() took
  out.t_before = t_ref;
  out.t_after = t_read;
  out.change = d_.norm();
  if (!(out.change > 0.0)) return false;
  prepare(k, *psi_read);
  const double L = length_;
  const int grid = options_.grid;
  Vec3 F;
  int j_best = 1;
  double r_best = std::numeric_limits<double>::infinity();
  for (int j = 1; j <= grid; ++j) {
    const double r = fit(k, L * j / grid, F);
    if (r < r_best) {
      r_best = r;
      j_best = j;
    }
  }
  // Golden section in the bracket of the best candidate.
  double lo = L * (j_best - 1) / grid, hi = L * std::min(grid, j_best + 1) / grid;
  double sigma = L * j_best / grid, s_min = sigma;
  const double r_min = math::golden_section_minimize([&](double s) { return fit(k, s, F); }, lo, hi, 30, s_min);
  if (r_min < r_best) {
    sigma = s_min;
    r_best = r_min;
  }
  // Gauss-Newton uncertainty: r^2 ~ r_min^2 + (1/2) c (sigma - sigma*)^2, c the curvature.
  const double hs = 0.5 * L / grid;
  const double s0 = std::clamp(sigma, hs, L - hs);
  const double c = (fit(k, s0 + hs, F) - 2.0 * fit(k, s0, F) + fit(k, s0 - hs, F)) / (hs * hs);
  const double dof = std::max(1, static_cast<int>(d_.size()) - 4);
  const double floor = options_.model_error * out.change;
  const double s2 = std::max(r_best / dof, floor * floor);
  out.sigma_std = c > 0.0 ? std::min(L, std::sqrt(2.0 * s2 / c)) : L;
  const double r_at = fit(k, sigma, F);
  out.sigma = sigma;
  out.force = F;
  out.explained = 1.0 - r_at / (out.change * out.change);
  out.valid = out.explained >= options_.min_explained && out.sigma_std <= options_.max_std_fraction * L;
  return out.valid;
}

VecX ForceLocator::predicted_change(int k, double sigma, const Vec3& F, const Eigen::Ref<const VecX>& psi) {
  if (k < 0 || k >= static_cast<int>(stage_.size())) throw InputError("force location: no segment " + std::to_string(k));
  prepare(k, psi);
  Vec3 unused;
  d_.setZero();
  fit(k, sigma, unused);
  return A_ * F;
}

}  // namespace tendril::sensing
