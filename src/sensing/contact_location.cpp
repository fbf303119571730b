#include "tendril/sensing/contact_location.hpp"

#include <algorithm>
#include <cmath>

#include "tendril/kinematics/constrained.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/screw.hpp"

namespace tendril::sensing {

bool ContactLocationOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (intervals < 0 || intervals >= kMaxContactDisks) {
    return fail("contact.intervals: must be in [0, " + std::to_string(kMaxContactDisks - 1) +
                "] (0: the segment's disks)");
  }
  if (!(window_s > 0.0) || !std::isfinite(window_s)) {
    return fail("contact.window_s: must be positive");
  }
  if (skip_samples < 0) return fail("contact.skip_samples: must be >= 0");
  if (min_samples < 3) return fail("contact.min_samples: must be at least 3");
  if (correlated_samples < 1) return fail("contact.correlated_samples: must be at least 1");
  return true;
}

namespace {

// The constrained model of one guessed sigma (II.26-II.37) with the contact frame and the
// fixed part's bend computed once for the whole window.
struct GuessedContact {
  GuessedContact(double L, double sigma, double theta_c, double delta_c)
      : L_rem(L - sigma), beta_sigma((model::kTheta0 - theta_c) * (sigma / L)), free(sigma <= 0.0) {
    if (!free) X_BC = kinematics::contact_frame(L, sigma, theta_c, delta_c);
  }
  // ISA point (IV.9) predicted for the commanded motion of sample s.
  Vec3 isa(const ContactSample& s) const {
    Pose X;
    Mat62 J;
    Vec3 p, v, w;
    if (free) {
      kinematics::segment_pose_jacobian(L_rem, s.theta, s.delta, X, J);
      p = X.p;
      v.noalias() = J.topRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      w.noalias() = J.bottomRows<3>() * Vec2(s.theta_dot, s.delta_dot);
    } else {
      // The remainder bends by beta_rem = (theta_0 - theta) - beta_sigma (constrained.hpp).
      const double beta_rem = (model::kTheta0 - s.theta) - beta_sigma;
      kinematics::segment_pose_jacobian(L_rem, model::kTheta0 - beta_rem, s.delta, X, J);
      p.noalias() = X_BC.R * X.p;
      p += X_BC.p;
      const Vec3 v_C = J.topRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      const Vec3 w_C = J.bottomRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      v.noalias() = X_BC.R * v_C;
      w.noalias() = X_BC.R * w_C;
    }
    return screw_axis(p, v, w).r;  // r = 0 when the command is at rest
  }
  double L_rem, beta_sigma;
  bool free;
  Pose X_BC;
};

struct Cost {
  double mean_mu = 0.0;   // mean |r - r_bar|
  double mean_mu2 = 0.0;  // mean |r - r_bar|^2
};

Cost cost_at(double L, double sigma, double theta_c, double delta_c,
             std::span<const ContactSample> window) {
  Cost c;
  const GuessedContact model(L, sigma, theta_c, delta_c);
  for (const ContactSample& s : window) {
    const double e2 = (model.isa(s) - s.r_sensed).squaredNorm();
    c.mean_mu += std::sqrt(e2);
    c.mean_mu2 += e2;
  }
  const double n = static_cast<double>(window.size());
  c.mean_mu /= n;
  c.mean_mu2 /= n;
  return c;
}

// J(sigma - h), J(sigma), J(sigma + h) and sum_t |dr/dsigma|^2 in one pass.
struct Local {
  double j_minus = 0.0, j0 = 0.0, j_plus = 0.0, mean_mu = 0.0, grad2 = 0.0;
};

Local local_at(double L, double sigma, double h, double theta_c, double delta_c,
               std::span<const ContactSample> window) {
  Local o;
  const GuessedContact m_minus(L, sigma - h, theta_c, delta_c), m_0(L, sigma, theta_c, delta_c),
      m_plus(L, sigma + h, theta_c, delta_c);
  for (const ContactSample& s : window) {
    const Vec3 r_m = m_minus.isa(s);
    const Vec3 r_0 = m_0.isa(s);
    const Vec3 r_p = m_plus.isa(s);
    o.j_minus += (r_m - s.r_sensed).squaredNorm();
    const double e2 = (r_0 - s.r_sensed).squaredNorm();
    o.j0 += e2;
    o.mean_mu += std::sqrt(e2);
    o.j_plus += (r_p - s.r_sensed).squaredNorm();
    o.grad2 += ((r_p - r_m) / (2.0 * h)).squaredNorm();
  }
  const double n = static_cast<double>(window.size());
  o.j_minus /= n;
  o.j0 /= n;
  o.j_plus /= n;
  o.mean_mu /= n;
  return o;
}

}  // namespace

void estimate_contact_location(double L, int intervals, double theta_c, double delta_c,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out) {
  out = ContactEstimate{};
  const int N = std::clamp(intervals, 1, kMaxContactDisks - 1);
  out.num_disks = N + 1;
  out.samples = static_cast<int>(window.size());
  if (out.samples < options.min_samples || !(L > 0.0)) return;

  // Algorithm 5: mean SMD per guessed disk.
  std::array<double, kMaxContactDisks> mean_mu2{};
  int best = 0, best2 = 0;
  for (int j = 0; j <= N; ++j) {
    const Cost c = cost_at(L, L * j / N, theta_c, delta_c, window);
    out.mean_smd[static_cast<size_t>(j)] = c.mean_mu;
    mean_mu2[static_cast<size_t>(j)] = c.mean_mu2;
    if (c.mean_mu < out.mean_smd[static_cast<size_t>(best)]) best = j;
    if (c.mean_mu2 < mean_mu2[static_cast<size_t>(best2)]) best2 = j;
  }
  out.valid = true;
  out.disk = best;
  out.sigma_disk = L * best / N;
  out.sigma = out.sigma_disk;
  out.mean_smd_min = out.mean_smd[static_cast<size_t>(best)];
  const double spacing = L / N;
  if (!options.refine) return;

  // Parabola through the discrete minimum of J and its neighbours (one-sided at the ends).
  const int k = std::clamp(best2, 1, N - 1);
  const double ja = mean_mu2[static_cast<size_t>(k - 1)], jb = mean_mu2[static_cast<size_t>(k)],
               jc = mean_mu2[static_cast<size_t>(k + 1)];
  const double curv = ja - 2.0 * jb + jc;
  double sigma = L * best2 / N;
  if (curv > 0.0) sigma = L * k / N + 0.5 * spacing * (ja - jc) / curv;
  const double lo = std::max(0.0, L * (best2 - 1) / N), hi = std::min(L, L * (best2 + 1) / N);
  sigma = std::clamp(sigma, lo, hi);

  // One Newton step on J with central differences, kept inside the bracket; then the
  // residual and the Gauss-Newton curvature at the result.
  const double h = 0.02 * spacing;
  double s_eval = std::clamp(sigma, h, L - h);
  Local loc = local_at(L, s_eval, h, theta_c, delta_c, window);
  const double d1 = (loc.j_plus - loc.j_minus) / (2.0 * h);
  const double d2 = (loc.j_plus - 2.0 * loc.j0 + loc.j_minus) / (h * h);
  if (d2 > 0.0) {
    sigma = std::clamp(s_eval - d1 / d2, lo, hi);
    s_eval = std::clamp(sigma, h, L - h);
    loc = local_at(L, s_eval, h, theta_c, delta_c, window);
  }
  out.sigma = sigma;
  out.mean_smd_min = loc.mean_mu;
  const double n = static_cast<double>(window.size());
  const double s2 = n * loc.j0 / std::max(3.0 * n - 1.0, 1.0);
  const double inflation = std::min(static_cast<double>(options.correlated_samples), n);
  if (loc.grad2 > 0.0) {
    out.sigma_std = std::sqrt(s2 * inflation / loc.grad2);
  } else {
    out.sigma_std = L;
  }
  out.sigma_std = std::min(out.sigma_std, L);
}

}  // namespace tendril::sensing
