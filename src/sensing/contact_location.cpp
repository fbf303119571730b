#include "tendril/sensing/contact_location.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "tendril/kinematics/constrained.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/screw.hpp"

namespace tendril::sensing {

const char* contact_frame_name(ContactFrame f) {
  switch (f) {
    case ContactFrame::kWorld: return "world";
    case ContactFrame::kBase: return "base";
    case ContactFrame::kNormal: return "normal";
    case ContactFrame::kElastic: return "elastic";
    case ContactFrame::kAuto: return "auto";
  }
  return "?";
}

bool contact_frame_from_name(std::string_view name, ContactFrame& out) {
  for (ContactFrame f : {ContactFrame::kAuto, ContactFrame::kBase, ContactFrame::kWorld, ContactFrame::kNormal,
                         ContactFrame::kElastic}) {
    if (name == contact_frame_name(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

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
  if (refine_steps < 0 || refine_steps > 20) return fail("contact.refine_steps: must be in [0, 20]");
  if (!(onset_search_s >= 0.0) || !std::isfinite(onset_search_s)) {
    return fail("contact.onset_search_s: must be >= 0 (0: the assumed contact instant only)");
  }
  if (!(onset_step_s > 0.0) || !std::isfinite(onset_step_s)) return fail("contact.onset_step_s: must be positive");
  if (!(onset_search_after_s >= 0.0) || !std::isfinite(onset_search_after_s)) {
    return fail("contact.onset_search_after_s: must be >= 0 (0: no instant after the assumed one)");
  }
  if (std::lround(onset_search_s / onset_step_s) + std::lround(onset_search_after_s / onset_step_s) >
      kMaxContactOnsets - 1) {
    return fail("contact.onset_search_s, onset_search_after_s: at most " + std::to_string(kMaxContactOnsets - 1) +
                " candidate instants besides the assumed one (onset_step_s apart)");
  }
  if (onset_stride < 1) return fail("contact.onset_stride: must be at least 1");
  return true;
}

BasePoseHistory::BasePoseHistory(const PoseRateOptions& filter) : filter_(filter) {}

void BasePoseHistory::update(const Pose& X_MB, long index) {
  const PoseRate& r = filter_.update(X_MB, {});
  if (index < 0) return;
  Entry& e = ring_[static_cast<size_t>(index % kSmdHistory)];
  e.index = -1;
  if (!r.valid) return;
  const PoseRateState& st = filter_.state();
  e.R = math::exp_so3(st.s0_phi / static_cast<double>(st.count)) * st.R_ref;
  e.p = r.p;
  e.v = r.v;
  e.w = r.w;
  e.index = index;
}

void BasePoseHistory::reset() {
  filter_.reset();
  ring_.fill(Entry{});
}

bool BasePoseHistory::fill(long index, ContactSample& s) const {
  if (index < 0) return false;
  const Entry& e = ring_[static_cast<size_t>(index % kSmdHistory)];
  if (e.index != index) return false;
  s.R_MB = e.R;
  s.p_MB = e.p;
  s.v_MB = e.v;
  s.w_MB = e.w;
  return true;
}

namespace {

// The contact model of one guessed sigma with what does not change over the window computed
// once: A2 (kBase, II.26-II.37): the contact frame and the fixed part's bend; kWorld: the
// contact point in M.
struct GuessedContact {
  GuessedContact(double L, double sigma, const ContactSample& c, ContactFrame frame)
      : sigma(sigma), L_tot(L), L_rem(L - sigma), beta_sigma((model::kTheta0 - c.theta) * (sigma / L)),
        free(sigma <= 0.0), world(frame != ContactFrame::kBase), elastic(frame == ContactFrame::kElastic) {
    if (free) return;
    X_BC = kinematics::contact_frame(L, sigma, c.theta, c.delta);
    P_M.noalias() = c.R_MB * X_BC.p;
    P_M += c.p_MB;
    if (frame != ContactFrame::kNormal) return;
    // The push direction n: the body point's velocity at contact (measured base twist and the
    // command; the point at sigma bends by theta_sigma = theta_0 - sigma/L (theta_0 - theta),
    // II.28, so d theta_sigma / d theta = sigma / L) without its component along the tangent.
    Pose X_s;
    Mat62 J_s;
    kinematics::segment_pose_jacobian(sigma, model::kTheta0 - beta_sigma, c.delta, X_s, J_s);
    const Vec3 v_B = J_s.col(0).head<3>() * (c.theta_dot * sigma / L) + J_s.col(1).head<3>() * c.delta_dot;
    const Vec3 arm = c.R_MB * X_BC.p;
    const Vec3 V = c.v_MB + c.w_MB.cross(arm) + c.R_MB * v_B;
    const Vec3 t = c.R_MB * X_BC.R.col(2);
    const Vec3 V_perp = V - t * t.dot(V);
    if (V_perp.norm() > 1e-9) {
      n_M = V_perp.normalized();
      slides = true;
    }
  }
  // cd, sd: cos and sin of the sample's commanded delta (the same for every guess).
  Vec3 isa(const ContactSample& s, double cd, double sd) const {
    Vec3 p, v, w;
    twist(s, cd, sd, p, v, w);
    // screw_axis(p, v, w).r (IV.9-IV.11) inline, without the axis and pitch: r = 0 when the
    // command is at rest (|w| <= 1e-9).
    const double w2 = w.squaredNorm();
    if (!(w2 > 1e-18)) return Vec3::Zero();
    const Vec3 lambda_v = v - w * (w.dot(v) / w2);
    const Vec3 b_top = w.cross(p) - lambda_v;
    return -w.cross(b_top) / w2;
  }
  // End-disk origin p, its velocity v and angular velocity w relative to B, in B.
  // R_BG: the end disk's orientation too, when set (tests).
  void twist(const ContactSample& s, double cd, double sd, Vec3& p, Vec3& v, Vec3& w,
             Mat3* R_BG = nullptr) const {
    Pose X;
    Mat62 J;
    if (free) {
      kinematics::segment_pose_jacobian(L_rem, s.theta, cd, sd, X, J);
      if (R_BG != nullptr) *R_BG = X.R;
      p = X.p;
      v.noalias() = J.topRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      w.noalias() = J.bottomRows<3>() * Vec2(s.theta_dot, s.delta_dot);
    } else if (!world) {
      // The remainder bends by beta_rem = (theta_0 - theta) - beta_sigma (constrained.hpp).
      const double beta_rem = (model::kTheta0 - s.theta) - beta_sigma;
      kinematics::segment_pose_jacobian(L_rem, model::kTheta0 - beta_rem, cd, sd, X, J);
      p.noalias() = X_BC.R * X.p;
      p += X_BC.p;
      if (R_BG != nullptr) *R_BG = X_BC.R * X.R;
      const Vec3 v_C = J.topRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      const Vec3 w_C = J.bottomRows<3>() * Vec2(s.theta_dot, s.delta_dot);
      v.noalias() = X_BC.R * v_C;
      w.noalias() = X_BC.R * w_C;
    } else {
      world_twist(s, cd, sd, p, v, w, R_BG);
    }
  }
  // The proximal arc through q = R_MB^T (P - p_MB) (kWorld, kNormal, kElastic) in polar form:
  // delta_p = atan2(-q_y, q_x), beta_p = 2 atan2(rho, q_z), and their rates.
  struct Proximal {
    Vec3 q = Vec3::Zero(), q_dot = Vec3::Zero();
    double c_p = 1.0, s_p = 0.0, beta_p = 0.0, beta_p_dot = 0.0, delta_p_dot = 0.0;
  };
  static Proximal proximal(const Vec3& P, const Vec3& P_dot, const ContactSample& s) {
    Proximal a;
    const Vec3 d = P - s.p_MB;
    a.q = s.R_MB.transpose() * d;
    a.q_dot = s.R_MB.transpose() * (P_dot - s.w_MB.cross(d) - s.v_MB);
    const Vec3& q = a.q;
    const Vec3& q_dot = a.q_dot;
    const double rho2 = q.x() * q.x() + q.y() * q.y();
    const double rho = std::sqrt(rho2);
    double rho_dot = 0.0;
    if (rho > 1e-12) {
      a.c_p = q.x() / rho;
      a.s_p = -q.y() / rho;
      a.delta_p_dot = (q.y() * q_dot.x() - q.x() * q_dot.y()) / rho2;
      rho_dot = (q.x() * q_dot.x() + q.y() * q_dot.y()) / rho;
    }
    a.beta_p = 2.0 * std::atan2(rho, q.z());
    a.beta_p_dot = 2.0 * (q.z() * rho_dot - rho * q_dot.z()) / (rho2 + q.z() * q.z());
    return a;
  }
  // A window whose samples all carry the same base pose and twist as `s` (bit for bit: a base at
  // rest, the estimator's test in estimate_contact_location): with the point held in M
  // (kWorld, kElastic; not kNormal, whose point moves with the command) q and the proximal arc
  // do not depend on the sample, so they are computed once per guess here, with the same
  // arithmetic as per sample (the results are identical).
  void fix_base(const ContactSample& s) {
    if (free || !world || slides) return;
    fixed = proximal(P_M, Vec3::Zero(), s);
    base_fixed = true;
    if (elastic) return;
    Mat62 J_C;
    kinematics::segment_pose_jacobian(sigma, model::kTheta0 - fixed.beta_p, fixed.c_p, fixed.s_p, fixed_X_C, J_C);
    const Vec2 rate_p(-fixed.beta_p_dot, fixed.delta_p_dot);
    fixed_v_C = J_C.topRows<3>() * rate_p;
    fixed_w_C = J_C.bottomRows<3>() * rate_p;
  }
  // kWorld (contact_location.hpp): the proximal arc through q = R_MB^T (P - p_MB), the
  // remainder from the bend vectors, the two twists composed.
  void world_twist(const ContactSample& s, double c, double sn, Vec3& p, Vec3& v, Vec3& w,
                   Mat3* R_BG) const {
    // The contact point in M and its velocity: fixed (kWorld), or (kNormal) carried with the
    // base as under A2, P_A2 = X_MB p_arc, except along the push direction n.
    Proximal local;
    if (!base_fixed) {
      Vec3 P = P_M, P_dot = Vec3::Zero();
      if (slides) {
        // The free model's body point at sigma with the measured base: it bends by
        // theta_sigma = theta_0 - sigma/L (theta_0 - theta) (II.28), d theta_sigma/d theta = sigma/L.
        Pose X_f;
        Mat62 J_f;
        const double frac = sigma / L_tot;
        kinematics::segment_pose_jacobian(sigma, model::kTheta0 - frac * (model::kTheta0 - s.theta), c, sn, X_f, J_f);
        const Vec3 arm = s.R_MB * X_f.p;
        const Vec3 P_f = s.p_MB + arm;
        const Vec3 v_f = J_f.col(0).head<3>() * (s.theta_dot * frac) + J_f.col(1).head<3>() * s.delta_dot;
        const Vec3 P_f_dot = s.v_MB + s.w_MB.cross(arm) + s.R_MB * v_f;
        P = P_f - n_M * n_M.dot(P_f - P_M);
        P_dot = P_f_dot - n_M * n_M.dot(P_f_dot);
      }
      local = proximal(P, P_dot, s);
    }
    const Proximal& a = base_fixed ? fixed : local;
    const double c_p = a.c_p, s_p = a.s_p, beta_p = a.beta_p, beta_p_dot = a.beta_p_dot,
                 delta_p_dot = a.delta_p_dot;
    if (elastic) {
      elastic_twist(s, c, sn, a.q, a.q_dot, Vec2(beta_p * c_p, beta_p * s_p),
                    beta_p_dot * Vec2(c_p, s_p) + beta_p * delta_p_dot * Vec2(-s_p, c_p), p, v, w, R_BG);
      return;
    }
    Pose X_C;
    Vec3 v_C, w_C;
    if (base_fixed) {
      X_C = fixed_X_C;
      v_C = fixed_v_C;
      w_C = fixed_w_C;
    } else {
      Mat62 J_C;
      kinematics::segment_pose_jacobian(sigma, model::kTheta0 - beta_p, c_p, s_p, X_C, J_C);
      const Vec2 rate_p(-beta_p_dot, delta_p_dot);
      v_C = J_C.topRows<3>() * rate_p;
      w_C = J_C.bottomRows<3>() * rate_p;
    }
    if (L_rem <= 0.0) {
      if (R_BG != nullptr) *R_BG = X_C.R;
      p = X_C.p;
      v = v_C;
      w = w_C;
      return;
    }
    // Remainder: u_r = u - u_p with u = beta (cos delta, sin delta), beta = theta_0 - theta.
    const double beta = model::kTheta0 - s.theta;
    const Vec2 u(beta * c, beta * sn);
    const Vec2 u_dot = -s.theta_dot * Vec2(c, sn) + beta * s.delta_dot * Vec2(-sn, c);
    const Vec2 u_p(beta_p * c_p, beta_p * s_p);
    const Vec2 u_p_dot = beta_p_dot * Vec2(c_p, s_p) + beta_p * delta_p_dot * Vec2(-s_p, c_p);
    const Vec2 u_r = u - u_p, u_r_dot = u_dot - u_p_dot;
    Pose X_R;
    Mat62 J_R;
    Vec2 rate_r;
    arc(L_rem, u_r, u_r_dot, c, sn, X_R, J_R, rate_r);
    const Vec3 p_CG = X_C.R * X_R.p;  // in B
    if (R_BG != nullptr) *R_BG = X_C.R * X_R.R;
    p = X_C.p + p_CG;
    w = w_C + X_C.R * (J_R.bottomRows<3>() * rate_r);
    v = v_C + w_C.cross(p_CG) + X_C.R * (J_R.topRows<3>() * rate_r);
  }
  // kElastic (contact_location.hpp): the point at sigma is q (held), the remainder's bend
  // vector u_r = (L - sigma) / (L - 3 sigma / 4) (u - 3/4 u_a) with u_a the bend of the chord
  // arc through q, the proximal part's u - u_r; the frame at sigma: origin q, the orientation of
  // an arc of bend u - u_r.
  void elastic_twist(const ContactSample& s, double c, double sn, const Vec3& q, const Vec3& q_dot,
                     const Vec2& u_a, const Vec2& u_a_dot, Vec3& p, Vec3& v, Vec3& w, Mat3* R_BG) const {
    const double beta = model::kTheta0 - s.theta;
    const Vec2 u(beta * c, beta * sn);
    const Vec2 u_dot = -s.theta_dot * Vec2(c, sn) + beta * s.delta_dot * Vec2(-sn, c);
    const double k_r = L_rem / (L_tot - 0.75 * sigma);
    const Vec2 u_r = k_r * (u - 0.75 * u_a), u_r_dot = k_r * (u_dot - 0.75 * u_a_dot);
    const Vec2 u_p = u - u_r, u_p_dot = u_dot - u_r_dot;
    // The frame at sigma: only its orientation comes from the arc u_p (its origin is q).
    Mat3 R_C;
    const Vec3 w_C = arc_rotation(u_p, u_p_dot, c, sn, R_C);
    if (L_rem <= 0.0) {
      if (R_BG != nullptr) *R_BG = R_C;
      p = q;
      v = q_dot;
      w = w_C;
      return;
    }
    Pose X_R;
    Mat62 J_R;
    Vec2 rate_r;
    arc(L_rem, u_r, u_r_dot, c, sn, X_R, J_R, rate_r);
    const Vec3 p_CG = R_C * X_R.p;  // in B
    if (R_BG != nullptr) *R_BG = R_C * X_R.R;
    p = q + p_CG;
    w = w_C + R_C * (J_R.bottomRows<3>() * rate_r);
    v = q_dot + w_C.cross(p_CG) + R_C * (J_R.topRows<3>() * rate_r);
  }
  // The orientation R of an arc with bend vector u (any length: the rotation does not depend on
  // it) and its angular velocity for the rate u_dot: II.3 and the rows of II.14 of
  // kinematics::segment_pose_jacobian, without the position (the frame at sigma takes q).
  static Vec3 arc_rotation(const Vec2& u, const Vec2& u_dot, double c0, double s0, Mat3& R) {
    const Bend bend = polar(u, u_dot, c0, s0);
    const double b = bend.b, cd = bend.c, sd = bend.s, b_dot = bend.b_dot, d_dot = bend.d_dot;
    const double sb = std::sin(b), cb = std::cos(b);
    double vers = 1.0 - cb;  // 1 - cos b without cancellation near 0
    if (std::abs(b) <= 0.05) {
      const double h = std::sin(0.5 * b);
      vers = 2.0 * h * h;
    }
    R << 1.0 - vers * cd * cd, vers * cd * sd, cd * sb,  //
        vers * cd * sd, 1.0 - vers * sd * sd, -sd * sb,  //
        -sb * cd, sb * sd, cb;
    // w = -theta_dot [sin d, cos d, 0] + delta_dot [cos d sin b, -sin d sin b, cos b - 1], theta_dot = -b_dot.
    return b_dot * Vec3(sd, cd, 0.0) + d_dot * Vec3(cd * sb, -sd * sb, cb - 1.0);
  }
  // The arc of length l and bend vector u = beta (cos delta, sin delta) with its rate u_dot:
  // pose, Jacobian in (theta, delta) and rate = (theta_dot, delta_dot) of the arc. A straight
  // arc keeps the plane (c0, s0).
  static void arc(double l, const Vec2& u, const Vec2& u_dot, double c0, double s0, Pose& X, Mat62& J,
                  Vec2& rate) {
    const Bend bend = polar(u, u_dot, c0, s0);
    kinematics::segment_pose_jacobian(l, model::kTheta0 - bend.b, bend.c, bend.s, X, J);
    rate = Vec2(-bend.b_dot, bend.d_dot);
  }
  // A bend vector u = b (cos d, sin d) and its rate in polar form; a straight one keeps the
  // plane (c0, s0) and no plane rate.
  struct Bend {
    double b, c, s, b_dot, d_dot;
  };
  static Bend polar(const Vec2& u, const Vec2& u_dot, double c0, double s0) {
    Bend out{u.norm(), c0, s0, 0.0, 0.0};
    if (out.b > 1e-12) {
      out.c = u.x() / out.b;
      out.s = u.y() / out.b;
      out.d_dot = (out.c * u_dot.y() - out.s * u_dot.x()) / out.b;
    }
    out.b_dot = out.c * u_dot.x() + out.s * u_dot.y();
    return out;
  }
  double sigma, L_tot, L_rem, beta_sigma;
  bool free, world, elastic, slides = false;
  bool base_fixed = false;  // fix_base: the proximal arc below holds for every sample
  Proximal fixed;
  Pose fixed_X_C;           // kWorld with base_fixed: the proximal arc's pose and twist
  Vec3 fixed_v_C = Vec3::Zero(), fixed_w_C = Vec3::Zero();
  Pose X_BC;
  Vec3 P_M = Vec3::Zero(), n_M = Vec3::Zero();
};

struct Cost {
  double mean_mu = 0.0;   // mean |r - r_bar|
  double mean_mu2 = 0.0;  // mean |r - r_bar|^2
};

// cos and sin of every window sample's delta, computed once for all guesses (windows longer
// than the cache compute them per guess), and whether every sample carries the first one's
// base pose and twist (GuessedContact::fix_base).
constexpr size_t kTrigCache = kSmdHistory;
struct Trig {
  std::array<double, kTrigCache> c{}, s{};
  bool cached = false;
  bool same_base = false;
};

// The same base pose and twist, bit for bit.
bool same_base(const ContactSample& a, const ContactSample& b) {
  return std::memcmp(a.R_MB.data(), b.R_MB.data(), 9 * sizeof(double)) == 0 &&
         std::memcmp(a.p_MB.data(), b.p_MB.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.v_MB.data(), b.v_MB.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.w_MB.data(), b.w_MB.data(), 3 * sizeof(double)) == 0;
}

void fill_trig(std::span<const ContactSample> window, Trig& trig) {
  trig.same_base = !window.empty();
  for (size_t i = 1; i < window.size() && trig.same_base; ++i) trig.same_base = same_base(window[i], window[0]);
  if (window.size() > kTrigCache) return;
  for (size_t i = 0; i < window.size(); ++i) {
    trig.c[i] = std::cos(window[i].delta);
    trig.s[i] = std::sin(window[i].delta);
  }
  trig.cached = true;
}

// The sums of |r - r_bar| and |r - r_bar|^2 over the window samples [0, next) of one guess.
struct PartialCost {
  double sum_mu = 0.0, sum_mu2 = 0.0;
  size_t next = 0;
};

GuessedContact guessed_contact(double L, double sigma, const ContactSample& at, ContactFrame frame,
                               std::span<const ContactSample> window, const Trig& trig) {
  GuessedContact model(L, sigma, at, frame);
  if (trig.same_base) model.fix_base(window[0]);
  return model;
}

// Adds the samples from p.next on, in order; stops early (false) once sum_mu exceeds `limit`
// (its mean then exceeds limit / n whatever the remaining samples add: they are not negative).
// Resuming from where it stopped gives the sums of one uninterrupted pass, bit for bit.
bool accumulate(const GuessedContact& model, std::span<const ContactSample> window, const Trig& trig,
                PartialCost& p, double limit = std::numeric_limits<double>::infinity()) {
  for (size_t i = p.next; i < window.size(); ++i) {
    const ContactSample& s = window[i];
    const double cd = trig.cached ? trig.c[i] : std::cos(s.delta);
    const double sd = trig.cached ? trig.s[i] : std::sin(s.delta);
    const double e2 = (model.isa(s, cd, sd) - s.r_sensed).squaredNorm();
    p.sum_mu += std::sqrt(e2);
    p.sum_mu2 += e2;
    if (p.sum_mu > limit) {
      p.next = i + 1;
      return false;
    }
  }
  p.next = window.size();
  return true;
}

Cost mean_cost(const PartialCost& p, std::span<const ContactSample> window) {
  const double n = static_cast<double>(window.size());
  return Cost{p.sum_mu / n, p.sum_mu2 / n};
}

// The sum limit below which a guess's mean SMD can still be under `mean` (or equal to it):
// n mean with a margin over the rounding of the product.
double sum_limit(double mean, std::span<const ContactSample> window) {
  return static_cast<double>(window.size()) * mean * (1.0 + 1e-12);
}

Cost cost_at(double L, double sigma, const ContactSample& at, ContactFrame frame,
             std::span<const ContactSample> window, const Trig& trig) {
  PartialCost p;
  accumulate(guessed_contact(L, sigma, at, frame, window, trig), window, trig, p);
  return mean_cost(p, window);
}

}  // namespace

Vec3 contact_model_isa(double L, double sigma, const ContactSample& at_contact,
                       const ContactSample& s, ContactFrame frame, Pose* X_BG, Vec3* v, Vec3* w) {
  const GuessedContact model(L, sigma, at_contact, frame);
  Vec3 p_, v_, w_;
  Mat3 R_;
  model.twist(s, std::cos(s.delta), std::sin(s.delta), p_, v_, w_, &R_);
  if (X_BG != nullptr) {
    X_BG->R = R_;
    X_BG->p = p_;
  }
  if (v != nullptr) *v = v_;
  if (w != nullptr) *w = w_;
  return screw_axis(p_, v_, w_).r;
}

void estimate_contact_location(double L, int intervals, double theta_c, double delta_c,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out) {
  ContactSample at;
  at.theta = theta_c;
  at.delta = delta_c;
  estimate_contact_location(L, intervals, at, window, options, out);
}

void estimate_contact_location_and_instant(double L, int intervals, std::span<const ContactSample> onsets,
                                           std::span<const ContactSample> window,
                                           const ContactLocationOptions& options, ContactEstimate& out) {
  if (onsets.empty()) {
    out = ContactEstimate{};
    return;
  }
  const int N = std::clamp(intervals, 1, kMaxContactDisks - 1);
  if (onsets.size() == 1 || static_cast<int>(window.size()) < options.min_samples || !(L > 0.0)) {
    estimate_contact_location(L, N, onsets[0], window, options, out);
    return;
  }
  // Stage 1 on every stride-th sample (the filter correlates the residuals over its window, so
  // they carry little more than these few samples' worth of independent information).
  std::array<ContactSample, kSmdHistory> coarse;
  const auto stride = static_cast<size_t>(options.onset_stride);
  size_t n = 0;
  for (size_t i = stride / 2; i < window.size() && n < coarse.size(); i += stride) coarse[n++] = window[i];
  if (n < 3) {  // too short a window to stride: every sample
    n = std::min(window.size(), coarse.size());
    std::copy_n(window.begin(), n, coarse.begin());
  }
  const std::span<const ContactSample> w(coarse.data(), n);
  Trig trig;
  fill_trig(w, trig);
  const bool automatic = options.frame == ContactFrame::kAuto;
  const ContactFrame frames[2] = {automatic ? ContactFrame::kBase : options.frame, ContactFrame::kElastic};
  // d0 (the free segment) does not depend on the instant; with exclude_free it is no candidate.
  const double free_mu = options.exclude_free ? std::numeric_limits<double>::infinity()
                                              : cost_at(L, 0.0, onsets[0], frames[0], w, trig).mean_mu;
  size_t best = 0;
  double best_mu = std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < onsets.size() && o < static_cast<size_t>(kMaxContactOnsets); ++o) {
    double mu_o = free_mu;
    for (int m = 0; m < (automatic ? 2 : 1); ++m) {
      for (int j = 1; j <= N; ++j) {
        // Only the smallest mean SMD matters here: a guess stops once it exceeds both the
        // candidate's best so far and the best candidate's.
        PartialCost p;
        const GuessedContact model = guessed_contact(L, L * j / N, onsets[o], frames[m], w, trig);
        if (accumulate(model, w, trig, p, sum_limit(std::min(mu_o, best_mu), w))) {
          mu_o = std::min(mu_o, mean_cost(p, w).mean_mu);
        }
      }
    }
    if (mu_o < best_mu) {
      best_mu = mu_o;
      best = o;
    }
  }
  estimate_contact_location(L, N, onsets[best], window, options, out);
  out.onset = static_cast<int>(best);
  out.onset_mean_smd = best_mu;
}

void estimate_contact_location(double L, int intervals, const ContactSample& at,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out) {
  out = ContactEstimate{};
  const int N = std::clamp(intervals, 1, kMaxContactDisks - 1);
  out.num_disks = N + 1;
  out.samples = static_cast<int>(window.size());
  out.frame = options.frame;
  if (out.samples < options.min_samples || !(L > 0.0)) return;
  Trig trig;
  fill_trig(window, trig);

  // Algorithm 5: mean SMD per guessed disk, for each candidate model (kAuto: both the base-frame
  // contact A2 and the elastic world-fixed contact; d0, the free segment, is the same in both). The model whose
  // best guess explains the motion better is kept, with its table.
  std::array<double, kMaxContactDisks> mean_mu2{};
  int best = 0, best2 = 0;
  const bool automatic = options.frame == ContactFrame::kAuto;
  const ContactFrame candidates[2] = {automatic ? ContactFrame::kBase : options.frame, ContactFrame::kElastic};
  for (int m = 0; m < (automatic ? 2 : 1); ++m) {
    const ContactFrame frame = candidates[m];
    std::array<double, kMaxContactDisks> mu{}, mu2{};
    // kAuto's second model: a guess whose mean SMD already exceeds both the first model's
    // minimum and this model's minimum so far can neither be this model's minimum nor make it
    // win; its pass stops there (stopped[j]) and is resumed only if this model wins, for its
    // table. The table and the choice are those of complete passes.
    std::array<PartialCost, kMaxContactDisks> partial{};
    std::array<bool, kMaxContactDisks> stopped{};
    const bool bounded = m > 0;
    // The first candidate guess: d0, or d1 with exclude_free (d0 stays in the table).
    const int first = options.exclude_free ? 1 : 0;
    int b = first;
    bool have = false;  // b holds a completed candidate guess of this pass
    for (int j = 0; j <= N; ++j) {
      const auto i = static_cast<size_t>(j);
      if (j == 0 && m > 0) {  // the free segment: already evaluated
        mu[0] = out.mean_smd[0];
        mu2[0] = mean_mu2[0];
        have = first == 0;
        continue;
      }
      const GuessedContact model = guessed_contact(L, L * j / N, at, frame, window, trig);
      const double so_far = have ? mu[static_cast<size_t>(b)] : std::numeric_limits<double>::infinity();
      const double limit =
          bounded ? sum_limit(std::min(out.mean_smd[static_cast<size_t>(best)], so_far), window)
                  : std::numeric_limits<double>::infinity();
      if (!accumulate(model, window, trig, partial[i], limit)) {
        stopped[i] = true;
        continue;
      }
      const Cost c = mean_cost(partial[i], window);
      mu[i] = c.mean_mu;
      mu2[i] = c.mean_mu2;
      if (j >= first && (!have || c.mean_mu < mu[static_cast<size_t>(b)])) {
        b = j;
        have = true;
      }
    }
    if (m == 0 || (have && mu[static_cast<size_t>(b)] < out.mean_smd[static_cast<size_t>(best)])) {
      for (int j = 1; j <= N; ++j) {  // complete the stopped passes: the kept model's table
        const auto i = static_cast<size_t>(j);
        if (!stopped[i]) continue;
        accumulate(guessed_contact(L, L * j / N, at, frame, window, trig), window, trig, partial[i]);
        const Cost c = mean_cost(partial[i], window);
        mu[i] = c.mean_mu;
        mu2[i] = c.mean_mu2;
      }
      int b2 = first;  // the first minimum of each table (from d1 with exclude_free)
      b = first;
      for (int j = first + 1; j <= N; ++j) {
        if (mu[static_cast<size_t>(j)] < mu[static_cast<size_t>(b)]) b = j;
        if (mu2[static_cast<size_t>(j)] < mu2[static_cast<size_t>(b2)]) b2 = j;
      }
      out.mean_smd = mu;
      mean_mu2 = mu2;
      best = b;
      best2 = b2;
      out.frame = frame;
    }
  }
  const ContactFrame frame = out.frame;
  out.valid = true;
  out.disk = best;
  out.sigma_disk = L * best / N;
  out.sigma = out.sigma_disk;
  out.mean_smd_min = out.mean_smd[static_cast<size_t>(best)];
  if (!options.refine) return;

  // Successive parabolic interpolation of J(sigma) (the mean squared SMD) from the discrete
  // minimum and its neighbours (one-sided at the ends): each step evaluates J at the vertex of
  // the parabola through three points and keeps the best three bracketing points; at most
  // refine_steps steps, until the step is below 1e-6 L; clamped to the bracket of the discrete
  // minimum.
  const int k = std::clamp(best2, 1, N - 1);
  double xs[3] = {L * (k - 1) / N, L * k / N, L * (k + 1) / N};
  double js[3] = {mean_mu2[static_cast<size_t>(k - 1)], mean_mu2[static_cast<size_t>(k)],
                  mean_mu2[static_cast<size_t>(k + 1)]};
  double mus[3] = {out.mean_smd[static_cast<size_t>(k - 1)], out.mean_smd[static_cast<size_t>(k)],
                   out.mean_smd[static_cast<size_t>(k + 1)]};
  const double lo = std::max(0.0, L * (best2 - 1) / N), hi = std::min(L, L * (best2 + 1) / N);
  // Vertex and curvature J'' of the parabola through the three points.
  auto vertex = [&xs, &js](double& x_v, double& curv) {
    const double d01 = (js[1] - js[0]) / (xs[1] - xs[0]), d12 = (js[2] - js[1]) / (xs[2] - xs[1]);
    curv = 2.0 * (d12 - d01) / (xs[2] - xs[0]);
    if (!(curv > 0.0)) return false;
    x_v = 0.5 * (xs[0] + xs[1]) - d01 / curv;
    return std::isfinite(x_v);
  };
  double sigma = L * best2 / N, j_min = mean_mu2[static_cast<size_t>(best2)];
  double mu_min = out.mean_smd[static_cast<size_t>(best2)];
  double curv = 0.0;
  for (int it = 0; it < options.refine_steps; ++it) {
    double x_v = 0.0;
    if (!vertex(x_v, curv)) break;
    x_v = std::clamp(x_v, lo, hi);
    const int i_best = static_cast<int>(std::min_element(js, js + 3) - js);
    const bool converged = std::abs(x_v - xs[i_best]) < 1e-6 * L;
    const Cost c = cost_at(L, x_v, at, frame, window, trig);
    if (c.mean_mu2 < j_min || it == 0) {
      sigma = x_v;
      j_min = c.mean_mu2;
      mu_min = c.mean_mu;
    }
    // Keep three points ordered by sigma: drop the one farthest from the new point among those
    // that keep the smallest J inside.
    double nx[4] = {xs[0], xs[1], xs[2], x_v}, nj[4] = {js[0], js[1], js[2], c.mean_mu2},
           nm[4] = {mus[0], mus[1], mus[2], c.mean_mu};
    for (int a = 3; a > 0 && nx[a] < nx[a - 1]; --a) {  // insertion into the sorted triple
      std::swap(nx[a], nx[a - 1]);
      std::swap(nj[a], nj[a - 1]);
      std::swap(nm[a], nm[a - 1]);
    }
    const int m = static_cast<int>(std::min_element(nj, nj + 4) - nj);
    const int first = std::clamp(m - 1, 0, 1);  // the window of three around the minimum
    for (int a = 0; a < 3; ++a) {
      xs[a] = nx[first + a];
      js[a] = nj[first + a];
      mus[a] = nm[first + a];
    }
    if (!(xs[0] < xs[1] && xs[1] < xs[2])) break;  // a repeated point: no new parabola
    if (converged) break;
  }
  {
    double x_v = 0.0;
    vertex(x_v, curv);
  }
  if (j_min > mean_mu2[static_cast<size_t>(best2)]) {  // the refinement found nothing better
    sigma = L * best2 / N;
    j_min = mean_mu2[static_cast<size_t>(best2)];
    mu_min = out.mean_smd[static_cast<size_t>(best2)];
  }
  out.sigma = sigma;
  out.mean_smd_min = mu_min;
  // Gauss-Newton: n J = sum_t |r_t(sigma) - r_bar_t|^2 has the second derivative
  // 2 sum_t |dr_t/dsigma|^2 at the minimum, so sum_t |dr/dsigma|^2 = n J'' / 2.
  const double n = static_cast<double>(window.size());
  const double grad2 = 0.5 * n * curv;
  const double s2 = n * j_min / std::max(3.0 * n - 1.0, 1.0);
  const double inflation = std::min(static_cast<double>(options.correlated_samples), n);
  if (grad2 > 0.0) {
    out.sigma_std = std::sqrt(s2 * inflation / grad2);
  } else {
    out.sigma_std = L;
  }
  out.sigma_std = std::min(out.sigma_std, L);
}

}  // namespace tendril::sensing
