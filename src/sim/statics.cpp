#include "tendril/sim/statics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tendril/math/minimize.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"

namespace tendril::sim {

using model::Robot;
using model::Stage;
using model::StageType;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kFree = 2;  // friction mode: no friction on this line

inline Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return m;
}

// Solves the dense n x n system in place (LU with partial pivoting, no allocation).
void lu_factor(MatX& A, int n, std::vector<int>& piv) {
  for (int k = 0; k < n; ++k) {
    int p = k;
    double best = std::abs(A(k, k));
    for (int i = k + 1; i < n; ++i) {
      if (std::abs(A(i, k)) > best) {
        best = std::abs(A(i, k));
        p = i;
      }
    }
    piv[static_cast<size_t>(k)] = p;
    if (p != k) {
      for (int j = 0; j < n; ++j) std::swap(A(k, j), A(p, j));
    }
    const double d = A(k, k);
    if (d == 0.0) continue;
    for (int i = k + 1; i < n; ++i) {
      const double f = A(i, k) / d;
      A(i, k) = f;
      if (f == 0.0) continue;
      for (int j = k + 1; j < n; ++j) A(i, j) -= f * A(k, j);
    }
  }
}

void lu_solve(const MatX& A, int n, const std::vector<int>& piv, double* b) {
  for (int k = 0; k < n; ++k) {
    const int p = piv[static_cast<size_t>(k)];
    if (p != k) std::swap(b[k], b[p]);
  }
  for (int i = 1; i < n; ++i) {
    double s = b[i];
    for (int j = 0; j < i; ++j) s -= A(i, j) * b[j];
    b[i] = s;
  }
  for (int i = n - 1; i >= 0; --i) {
    double s = b[i];
    for (int j = i + 1; j < n; ++j) s -= A(i, j) * b[j];
    b[i] = A(i, i) != 0.0 ? s / A(i, i) : 0.0;
  }
}

double inf_norm(const double* r, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m = std::max(m, std::abs(r[i]));
  return std::isfinite(m) ? m : std::numeric_limits<double>::infinity();
}

double sq_norm(const double* r, int n) {
  double m = 0.0;
  for (int i = 0; i < n; ++i) m += r[i] * r[i];
  return std::isfinite(m) ? m : std::numeric_limits<double>::infinity();
}

}  // namespace

// ---- Options ----------------------------------------------------------------------------

StaticsOptions StaticsOptions::ideal() {
  StaticsOptions o;
  o.line_compliance = false;
  o.backlash = false;
  o.line_friction = false;
  o.disk_friction = false;
  o.gravity = false;
  o.backbone_extensible = false;
  return o;
}

bool StaticsOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (steps_per_segment < 2 || steps_per_segment > 1000) return fail("steps_per_segment: must be in [2, 1000]");
  if (max_iterations < 1) return fail("max_iterations: must be at least 1");
  if (!(tolerance > 0.0)) return fail("tolerance: must be positive");
  if (!(moment_scale > 0.0)) return fail("moment_scale: must be positive");
  if (!(length_scale > 0.0)) return fail("length_scale: must be positive");
  if (!(fd_step > 0.0 && fd_step < 1e-2)) return fail("fd_step: must be in (0, 0.01)");
  if (!(refresh_rate > 0.0 && refresh_rate < 1.0)) return fail("refresh_rate: must be in (0, 1)");
  if (max_continuation_steps < 1) return fail("max_continuation_steps: must be at least 1");
  if (!(backlash_smoothing > 0.0)) return fail("backlash_smoothing: must be positive");
  if (!g_W.allFinite()) return fail("g_W: must be finite");
  if (!(density >= 0.0)) return fail("density: must be >= 0");
  if (!(contact_tolerance >= 0.0)) return fail("contact_tolerance: must be >= 0");
  if (max_active_set_rounds < 1) return fail("max_active_set_rounds: must be at least 1");
  if (!(body_radius >= 0.0)) return fail("body_radius: must be >= 0");
  if (!(probe_radius >= 0.0) || !std::isfinite(probe_radius)) return fail("probe_radius: must be >= 0");
  if (!(probe_rigid_stiffness > 0.0) || !std::isfinite(probe_rigid_stiffness)) {
    return fail("probe_rigid_stiffness: must be positive");
  }
  return true;
}

// ---- Construction -----------------------------------------------------------------------

StaticsSolver::StaticsSolver(const Robot& robot, const StaticsOptions& options)
    : robot_(&robot), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("statics options: " + why);
  if (robot.num_segments() == 0) {
    throw InputError("plant: robot '" + robot.name() + "' has no continuum segment");
  }
  stage_kind_.assign(static_cast<size_t>(robot.num_stages()), 0);
  double s = 0.0;
  int node = 0;
  std::vector<int> seg_of_stage(static_cast<size_t>(robot.num_stages()), -1);
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Stage& st = robot.stage(i);
    if (st.type == StageType::kSegment) {
      SegmentLayout sg;
      sg.stage = i;
      sg.length = st.segment.length;
      sg.s_begin = s;
      sg.steps = options_.steps_per_segment;
      sg.h = sg.length / sg.steps;
      sg.node_offset = node;
      node += sg.steps + 1;
      s += sg.length;
      seg_of_stage[static_cast<size_t>(i)] = static_cast<int>(segments_.size());
      stage_kind_[static_cast<size_t>(i)] = static_cast<int>(segments_.size());
      segments_.push_back(sg);
    } else {
      RigidLayout rg;
      rg.stage = i;
      stage_kind_[static_cast<size_t>(i)] = -(1 + static_cast<int>(rigid_.size()));
      rigid_.push_back(rg);
    }
  }
  total_length_ = s;
  // Mechanical backbones: the segments' secondary backbones (wrist drive lines are not
  // modelled as loads).
  const auto& bbs = robot.backbones();
  for (size_t k = 0; k < bbs.size(); ++k) {
    const model::Backbone& bb = bbs[k];
    if (bb.local_index < 0) continue;
    const Stage& owner = robot.stage(bb.stage);
    BackboneLayout b;
    b.robot_index = static_cast<int>(k);
    b.actuator = bb.actuator;
    b.sign = bb.sign;
    b.r = Vec3(bb.radius * std::cos(bb.angle), bb.radius * std::sin(bb.angle), 0.0);
    b.area = owner.segment.secondary.area();
    // Axially rigid backbones (ideal): 1e4 times stiffer, so that antagonistic pretension of
    // opposing pairs stays determined.
    b.EA = owner.segment.secondary.E * b.area * (options_.backbone_extensible ? 1.0 : 1e4);
    b.L0 = 0.0;
    for (int t : bb.through) b.L0 += robot.stage(t).segment.length;
    b.term_segment = seg_of_stage[static_cast<size_t>(bb.stage)];
    const model::ActuationLine& line = owner.segment.line;
    b.k_line = line.stiffness();
    b.backlash = line.backlash;
    b.mu = line.mu;
    b.wrap = line.wrap_angle;
    b.coupled = robot.actuators()[static_cast<size_t>(bb.actuator)].backbones.size() > 1;
    backbones_.push_back(b);
  }
  num_mech_ = static_cast<int>(backbones_.size());
  // Wrist drive lines: unloaded paths whose length change turns the wrist (q = r_w gamma + dl).
  for (size_t k = 0; k < bbs.size(); ++k) {
    const model::Backbone& bb = bbs[k];
    if (bb.local_index >= 0) continue;
    BackboneLayout b;
    b.robot_index = static_cast<int>(k);
    b.actuator = bb.actuator;
    b.r = Vec3(bb.radius * std::cos(bb.angle), bb.radius * std::sin(bb.angle), 0.0);
    for (int t : bb.through) b.L0 += robot.stage(t).segment.length;
    b.term_segment = -1;
    backbones_.push_back(b);
  }
  if (static_cast<int>(backbones_.size()) > kMaxBackbones) {
    throw InputError("plant: robot '" + robot.name() + "' has " + std::to_string(num_mech_) +
                     " backbones; at most " + std::to_string(kMaxBackbones) + " are supported");
  }
  for (int b = 0; b < static_cast<int>(backbones_.size()); ++b) {
    const model::Backbone& bb = bbs[static_cast<size_t>(backbones_[static_cast<size_t>(b)].robot_index)];
    for (int t : bb.through) {
      SegmentLayout& sg = segments_[static_cast<size_t>(seg_of_stage[static_cast<size_t>(t)])];
      sg.present[static_cast<size_t>(sg.num_present++)] = b;
    }
    if (b >= num_mech_) continue;
    SegmentLayout& owner = segments_[static_cast<size_t>(backbones_[static_cast<size_t>(b)].term_segment)];
    owner.term[static_cast<size_t>(owner.num_term++)] = b;
  }
  for (SegmentLayout& sg : segments_) {
    const model::SegmentParams& sp = robot.stage(sg.stage).segment;
    const model::Tube& p = sp.primary;
    double EI = p.E * p.second_moment(), GJ = p.G * p.polar_moment(), area = p.area();
    for (int k = 0; k < sg.num_present; ++k) {
      if (sg.present[static_cast<size_t>(k)] >= num_mech_) continue;
      const BackboneLayout& b = backbones_[static_cast<size_t>(sg.present[static_cast<size_t>(k)])];
      const model::Tube& t =
          robot.stage(bbs[static_cast<size_t>(b.robot_index)].stage).segment.secondary;
      EI += t.E * t.second_moment();  // K_bt lumps the backbones present at s (§4.2)
      GJ += t.G * t.polar_moment();
      area += t.area();
    }
    sg.kse = Vec3(p.G * p.area(), p.G * p.area(), p.E * p.area());
    sg.kbt = Vec3(EI, EI, GJ);
    sg.kse_inv = sg.kse.cwiseInverse();
    sg.kbt_inv = sg.kbt.cwiseInverse();
    sg.mass_per_length = options_.density * area;
    sg.body_radius = options_.body_radius > 0.0
                         ? options_.body_radius
                         : std::max(sp.pitch_radius + sp.secondary.od, 0.5 * p.od);
  }
  for (size_t a = 0; a < robot.actuators().size(); ++a) {
    const model::Actuator& act = robot.actuators()[a];
    if (act.kind == model::ActuatorKind::kBackbone && act.backbones.size() > 1) {
      coupled_slot_.push_back(static_cast<int>(coupled_.size()));
      coupled_.push_back(static_cast<int>(a));
    } else {
      coupled_slot_.push_back(-1);
    }
  }
  base_unknowns_ = 6 + num_mech_ + static_cast<int>(coupled_.size());
  const int nmax = base_unknowns_ + kContactUnknowns * kMaxContacts;
  x_ = VecX::Zero(nmax);
  r_ = VecX::Zero(nmax);
  r_try_ = VecX::Zero(nmax);
  x_try_ = VecX::Zero(nmax);
  dx_ = VecX::Zero(nmax);
  r_base_ = VecX::Zero(nmax);
  lu_ = MatX::Zero(nmax, nmax);
  Ax_ = MatX::Zero(nmax, nmax);
  piv_.assign(static_cast<size_t>(nmax), 0);

  const int m = robot.num_q();
  const int nodes = node;
  result_.X_stage.assign(static_cast<size_t>(robot.num_stages()), Pose());
  result_.nodes.assign(static_cast<size_t>(nodes), Pose());
  result_.curvature.assign(static_cast<size_t>(nodes), Vec3::Zero());
  result_.strain.assign(static_cast<size_t>(nodes), Vec3::UnitZ());
  result_.node_s.assign(static_cast<size_t>(nodes), 0.0);
  result_.node_stage.assign(static_cast<size_t>(nodes), 0);
  for (const SegmentLayout& sg : segments_) {
    for (int j = 0; j <= sg.steps; ++j) {
      result_.node_s[static_cast<size_t>(sg.node_offset + j)] = sg.s_begin + j * sg.h;
      result_.node_stage[static_cast<size_t>(sg.node_offset + j)] = sg.stage;
    }
  }
  const auto nb = static_cast<Eigen::Index>(bbs.size());
  result_.backbone_tension = VecX::Zero(nb);
  result_.backbone_actuator_force = VecX::Zero(nb);
  result_.backbone_length = VecX::Zero(nb);
  result_.backbone_slide = VecX::Zero(nb);
  result_.actuator_force = VecX::Zero(m);
  result_.actuator_position = VecX::Zero(m);
  result_.contacts.reserve(kMaxContacts);

  state_.x = VecX::Zero(nmax);
  state_.J = MatX::Zero(nmax, nmax);
  state_.slide_prev = VecX::Zero(num_mech_);
  state_.friction_mode.assign(static_cast<size_t>(num_mech_), kFree);
  state_.bend_angle = VecX::Zero(num_mech_);
  state_.contact_pin.fill(kNaN);
  state_.contact_friction.fill(kContactFrictionless);
  state_.contact_anchor.fill(Vec3::Zero());
  state_.contact_anchor_s.fill(0.0);
  state_.contact_anchor_normal.fill(Vec3::Zero());
  state_.contact_slip_dir.fill(Vec2::Zero());
  saved_state_ = state_;
  cont_input_ = make_input();
  last_q_ = VecX::Zero(m);
}

StaticsInput StaticsSolver::make_input() const {
  StaticsInput in;
  const int m = robot_->num_q();
  in.mode.assign(static_cast<size_t>(m), ActuatorMode::kPosition);
  in.q = VecX::Zero(m);
  in.force = VecX::Zero(m);
  return in;
}

int StaticsSolver::num_unknowns() const { return base_unknowns_ + kContactUnknowns * state_.num_contacts; }

void StaticsSolver::reset() {
  records_valid_ = false;
  state_.x.setZero();
  state_.num_contacts = 0;
  state_.contact_pin.fill(kNaN);
  state_.contact_friction.fill(kContactFrictionless);
  state_.slide_prev.setZero();
  std::fill(state_.friction_mode.begin(), state_.friction_mode.end(), kFree);
  state_.bend_angle.setZero();
  state_.jacobian_valid = false;
  state_.initialized = false;
}

void StaticsSolver::set_state(const StaticsState& s) {
  if (s.x.size() != state_.x.size() || s.slide_prev.size() != state_.slide_prev.size()) {
    throw InputError("plant: statics state belongs to another robot or solver");
  }
  state_ = s;
  records_valid_ = false;
}

void StaticsSolver::check_input(const StaticsInput& in) const {
  const int m = robot_->num_q();
  if (static_cast<int>(in.mode.size()) != m || in.q.size() != m || in.force.size() != m) {
    throw InputError("plant: input: expected " + std::to_string(m) +
                     " actuator modes, positions and forces for robot '" + robot_->name() + "'");
  }
  for (int a = 0; a < m; ++a) {
    if (!std::isfinite(in.q[a])) {
      throw InputError("plant: input: q of " + robot_->q_names()[static_cast<size_t>(a)] + " is not finite");
    }
    if (!std::isfinite(in.force[a])) {
      throw InputError("plant: input: force of " + robot_->q_names()[static_cast<size_t>(a)] +
                       " is not finite");
    }
  }
  if (!in.tip_wrench_W.allFinite()) throw InputError("plant: input: tip wrench is not finite");
  if (in.obstacles) {
    if (in.obstacles->size() > 64) throw InputError("plant: input: at most 64 obstacles");
    std::string why;
    for (size_t k = 0; k < in.obstacles->size(); ++k) {
      if (!(*in.obstacles)[k].is_valid(&why)) {
        throw InputError("plant: obstacle " + std::to_string(k) + ": " + why);
      }
    }
  }
}

// ---- Line model ------------------------------------------------------------------------

double StaticsSolver::friction_exponent(int b) const {
  const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
  double phi = 0.0;
  if (options_.line_friction) phi += bl.wrap;
  if (options_.disk_friction) phi += state_.bend_angle[b];
  return bl.mu * phi;
}

// Actuator-side tension for robot-side tension tau when the line slides toward the actuator
// (mode -1: the actuator drives against friction when pulling) or toward the robot (+1), by
// the capstan relation tau_act = tau e^{+-mu phi} (§3, item 1).
double StaticsSolver::actuator_side(int b, double tau, int mode) const {
  if (mode == kFree || mode == 0) return tau;
  const double e = std::exp(friction_exponent(b));
  const bool up = (mode == -1) == (tau >= 0.0);
  return up ? tau * e : tau / e;
}

// Robot-side displacement of the line end relative to the actuator: series spring and the
// backlash, taken up on the side the force pulls (smoothed over backlash_smoothing).
double StaticsSolver::line_displacement(int b, double tau_act) const {
  const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
  double d = 0.0;
  if (options_.line_compliance && bl.k_line > 0.0) d += tau_act / bl.k_line;
  if (options_.backlash && bl.backlash > 0.0) {
    d += 0.5 * bl.backlash * std::tanh(tau_act / options_.backlash_smoothing);
  }
  return d;
}

double StaticsSolver::line_force_from_displacement(int b, double d) const {
  const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
  const bool spring = options_.line_compliance && bl.k_line > 0.0;
  const bool play = options_.backlash && bl.backlash > 0.0;
  if (!spring && !play) return d > 0.0 ? 1e300 : (d < 0.0 ? -1e300 : 0.0);
  if (!play) return d * bl.k_line;
  if (!spring) {
    const double z = std::clamp(2.0 * d / bl.backlash, -1.0 + 1e-15, 1.0 - 1e-15);
    return options_.backlash_smoothing * std::atanh(z);
  }
  // Monotone scalar equation: Newton from the spring-only guess, safeguarded by bisection.
  double lo = (d - 0.5 * bl.backlash) * bl.k_line, hi = (d + 0.5 * bl.backlash) * bl.k_line;
  double f = std::clamp(d * bl.k_line, lo, hi);
  for (int it = 0; it < 60; ++it) {
    const double g = line_displacement(b, f) - d;
    if (std::abs(g) < 1e-15) break;
    if (g > 0.0) hi = f; else lo = f;
    const double th = std::tanh(f / options_.backlash_smoothing);
    const double dg = 1.0 / bl.k_line + 0.5 * bl.backlash * (1.0 - th * th) / options_.backlash_smoothing;
    double fn = f - g / dg;
    if (!(fn > lo && fn < hi)) fn = 0.5 * (lo + hi);
    f = fn;
  }
  return f;
}

// ---- Rod integration --------------------------------------------------------------------

namespace {

struct RodRhs {
  const Vec3* kse;
  const Vec3* kbt;
  const int* present;
  int num_present;
  const Vec3* r;        // per mechanical backbone
  const double* tau;    // per mechanical backbone
  Vec3 fe_W;            // distributed force per length, world
};

// Solves M x = b for a symmetric positive definite 6 x 6 M (LDL^T of the lower triangle, in
// place; no square roots). b is overwritten with x.
inline void spd6_solve(double (&M)[6][6], double (&b)[6]) {
  double d_inv[6];
#pragma GCC unroll 6
  for (int j = 0; j < 6; ++j) {
    double ld[6];  // L(j, k) d_k
    double d = M[j][j];
#pragma GCC unroll 6
    for (int k = 0; k < j; ++k) {
      ld[k] = M[j][k] * M[k][k];
      d -= M[j][k] * ld[k];
    }
    M[j][j] = d;
    d_inv[j] = 1.0 / d;
#pragma GCC unroll 6
    for (int i = j + 1; i < 6; ++i) {
      double v = M[i][j];
#pragma GCC unroll 6
      for (int k = 0; k < j; ++k) v -= M[i][k] * ld[k];
      M[i][j] = v * d_inv[j];
    }
  }
#pragma GCC unroll 6
  for (int i = 1; i < 6; ++i) {
#pragma GCC unroll 6
    for (int k = 0; k < i; ++k) b[i] -= M[i][k] * b[k];
  }
#pragma GCC unroll 6
  for (int i = 0; i < 6; ++i) b[i] *= d_inv[i];
#pragma GCC unroll 6
  for (int i = 4; i >= 0; --i) {
#pragma GCC unroll 6
    for (int k = i + 1; k < 6; ++k) b[i] -= M[k][i] * b[k];
  }
}

// Rucker-Webster equilibrium (plant-model.md §1.3, §4.2): solves
// [Kse + A, G; G^T, Kbt + H] [v'; u'] = [-u x n - R^T f - a; -u x m - v x n - b]
// with A_i = tau_i/|pdot_i| (I - t t^T), G_i = -A_i [r_i]x, H_i = [r_i]x G_i,
// a_i = A_i (u x pdot_i) = tau_i/|pdot_i| u x pdot_i, b_i = r_i x a_i.
// With E_i = [I, -[r_i]x] the backbone block is c_i E_i^T (I - t t^T) E_i, c_i = tau_i/|pdot_i|:
//   sum_i c_i [I, -[r_i]x; [r_i]x, |r_i|^2 I - r_i r_i^T] - sum_i c_i g_i g_i^T, g_i = [t_i; r_i x t_i],
// and [a; b] = [u x sum c_i pdot_i; u sum c_i (r_i . pdot_i) - sum c_i (r_i . u) pdot_i]
// (r x (u x s) = u (r . s) - s (r . u)): one symmetric rank-one update per backbone.
inline void rod_rhs(const RodRhs& c, const Mat3& R, const Vec3& v, const Vec3& u, Vec3& dp,
                    Mat3& dR, Vec3& dv, Vec3& du, double* dl) {
  const Vec3 n = c.kse->cwiseProduct(v - Vec3::UnitZ());
  const Vec3 m = c.kbt->cwiseProduct(u);
  double S[6][6] = {};  // sum c g g^T, lower triangle
  double sum_c = 0.0, sum_cr2 = 0.0;
  double crr00 = 0.0, crr01 = 0.0, crr02 = 0.0, crr11 = 0.0, crr12 = 0.0, crr22 = 0.0;
  double cr0 = 0.0, cr1 = 0.0, cr2 = 0.0;  // sum c r
  double cs0 = 0.0, cs1 = 0.0, cs2 = 0.0;  // sum c pdot
  double c_rs = 0.0;                       // sum c (r . pdot)
  double crs0 = 0.0, crs1 = 0.0, crs2 = 0.0;  // sum c (r . u) pdot
  const double v0 = v.x(), v1 = v.y(), v2 = v.z(), u0 = u.x(), u1 = u.y(), u2 = u.z();
  for (int k = 0; k < c.num_present; ++k) {
    const int i = c.present[k];
    const Vec3& r = c.r[i];
    const double r0 = r.x(), r1 = r.y(), r2 = r.z();
    const double s0 = v0 + (u1 * r2 - u2 * r1);
    const double s1 = v1 + (u2 * r0 - u0 * r2);
    const double s2 = v2 + (u0 * r1 - u1 * r0);
    const double ns = std::sqrt(s0 * s0 + s1 * s1 + s2 * s2);
    dl[k] = ns;
    const double tau = c.tau[i];
    if (tau == 0.0) continue;
    const double inv = 1.0 / ns;
    const double ci = tau * inv;
    const double g[6] = {s0 * inv, s1 * inv, s2 * inv, (r1 * s2 - r2 * s1) * inv,
                         (r2 * s0 - r0 * s2) * inv, (r0 * s1 - r1 * s0) * inv};
#pragma GCC unroll 6
    for (int a = 0; a < 6; ++a) {
      const double cg = ci * g[a];
#pragma GCC unroll 6
      for (int b = 0; b <= a; ++b) S[a][b] += cg * g[b];
    }
    sum_c += ci;
    sum_cr2 += ci * (r0 * r0 + r1 * r1 + r2 * r2);
    crr00 += ci * r0 * r0;
    crr01 += ci * r0 * r1;
    crr02 += ci * r0 * r2;
    crr11 += ci * r1 * r1;
    crr12 += ci * r1 * r2;
    crr22 += ci * r2 * r2;
    cr0 += ci * r0;
    cr1 += ci * r1;
    cr2 += ci * r2;
    cs0 += ci * s0;
    cs1 += ci * s1;
    cs2 += ci * s2;
    c_rs += ci * (r0 * s0 + r1 * s1 + r2 * s2);
    const double cru = ci * (r0 * u0 + r1 * u1 + r2 * u2);
    crs0 += cru * s0;
    crs1 += cru * s1;
    crs2 += cru * s2;
  }
  // M (lower triangle) = K + sum c [I, -[cr]x; [cr]x, |r|^2 I - r r^T] - S.
  double M[6][6];
  const Vec3& kse = *c.kse;
  const Vec3& kbt = *c.kbt;
  M[0][0] = kse.x() + sum_c - S[0][0];
  M[1][0] = -S[1][0];
  M[1][1] = kse.y() + sum_c - S[1][1];
  M[2][0] = -S[2][0];
  M[2][1] = -S[2][1];
  M[2][2] = kse.z() + sum_c - S[2][2];
  // Lower-left block [cr]x - sum c w t^T.
  M[3][0] = -S[3][0];
  M[3][1] = -cr2 - S[3][1];
  M[3][2] = cr1 - S[3][2];
  M[4][0] = cr2 - S[4][0];
  M[4][1] = -S[4][1];
  M[4][2] = -cr0 - S[4][2];
  M[5][0] = -cr1 - S[5][0];
  M[5][1] = cr0 - S[5][1];
  M[5][2] = -S[5][2];
  M[3][3] = kbt.x() + sum_cr2 - crr00 - S[3][3];
  M[4][3] = -crr01 - S[4][3];
  M[4][4] = kbt.y() + sum_cr2 - crr11 - S[4][4];
  M[5][3] = -crr02 - S[5][3];
  M[5][4] = -crr12 - S[5][4];
  M[5][5] = kbt.z() + sum_cr2 - crr22 - S[5][5];
  const Vec3 fe_B = R.transpose() * c.fe_W;
  const Vec3 cs(cs0, cs1, cs2);
  const Vec3 a = u.cross(cs);
  const Vec3 b = c_rs * u - Vec3(crs0, crs1, crs2);
  const Vec3 top = -u.cross(n) - fe_B - a;
  const Vec3 bottom = -u.cross(m) - v.cross(n) - b;
  double x[6] = {top.x(), top.y(), top.z(), bottom.x(), bottom.y(), bottom.z()};
  spd6_solve(M, x);
  dv = Vec3(x[0], x[1], x[2]);
  du = Vec3(x[3], x[4], x[5]);
  dp.noalias() = R * v;
  dR.noalias() = R * hat(u);
}

// One classical RK4 step of length h of the rod state (p, R, v, u) and the path lengths of the
// backbones present in the segment (accumulated into len, indexed by backbone).
inline void rk4_step(const RodRhs& rhs, const StaticsSolver::SegmentLayout& sg, double h, Vec3& p,
                     Mat3& R, Vec3& v, Vec3& u, double* len) {
  double dl1[kMaxBackbones], dl2[kMaxBackbones], dl3[kMaxBackbones], dl4[kMaxBackbones];
  Vec3 dp1, dv1, du1, dp2, dv2, du2, dp3, dv3, du3, dp4, dv4, du4;
  Mat3 dR1, dR2, dR3, dR4;
  rod_rhs(rhs, R, v, u, dp1, dR1, dv1, du1, dl1);
  const double hh = 0.5 * h;
  rod_rhs(rhs, R + hh * dR1, v + hh * dv1, u + hh * du1, dp2, dR2, dv2, du2, dl2);
  rod_rhs(rhs, R + hh * dR2, v + hh * dv2, u + hh * du2, dp3, dR3, dv3, du3, dl3);
  rod_rhs(rhs, R + h * dR3, v + h * dv3, u + h * du3, dp4, dR4, dv4, du4, dl4);
  const double w = h / 6.0;
  p += w * (dp1 + 2.0 * dp2 + 2.0 * dp3 + dp4);
  R += w * (dR1 + 2.0 * dR2 + 2.0 * dR3 + dR4);
  v += w * (dv1 + 2.0 * dv2 + 2.0 * dv3 + dv4);
  u += w * (du1 + 2.0 * du2 + 2.0 * du3 + du4);
  for (int q = 0; q < sg.num_present; ++q) {
    len[sg.present[static_cast<size_t>(q)]] += w * (dl1[q] + 2.0 * dl2[q] + 2.0 * dl3[q] + dl4[q]);
  }
}

}  // namespace

void StaticsSolver::integrate(const StaticsInput& in, const double* x, bool record) {
  const Robot& robot = *robot_;
  const double ms = options_.moment_scale, ls = options_.length_scale;
  const double lam = in.load_scale;
  Pose X = robot.X_WB();
  Pose X_last_disk = X;
  Vec3 n(x[0], x[1], x[2]);
  Vec3 m(x[3] * ms, x[4] * ms, x[5] * ms);
  std::array<double, kMaxBackbones> tau{};
  std::array<Vec3, kMaxBackbones> rs;
  const int nbl = static_cast<int>(backbones_.size());
  for (int b = 0; b < nbl; ++b) {
    tau[static_cast<size_t>(b)] = b < num_mech_ ? x[6 + b] : 0.0;
    rs[static_cast<size_t>(b)] = backbones_[static_cast<size_t>(b)].r;
    len_[static_cast<size_t>(b)] = 0.0;
  }
  const int nc = state_.num_contacts;
  // Contact positions along the continuum part (clamped to the body).
  std::array<double, kMaxContacts> cs{};
  for (int k = 0; k < nc; ++k) {
    cs[static_cast<size_t>(k)] = std::clamp(x[contact_slot(k) + 1] * ls, 0.0, total_length_);
  }
  int last_segment = static_cast<int>(segments_.size()) - 1;
  std::array<Vec3, kMaxBackbones> t_prev;
  bool have_prev = false;
  for (int i = 0; i < robot.num_stages(); ++i) {
    const int kind = stage_kind_[static_cast<size_t>(i)];
    const Stage& st = robot.stage(i);
    if (kind < 0) {
      Pose X_AB;
      const double* q = in.q.data() + st.q_offset;
      switch (st.type) {
        case StageType::kInsertion: X_AB.p = st.insertion.axis * (q[0] * lam); break;
        case StageType::kPlanar: X_AB.p = Vec3(q[0], 0.0, q[1]) * lam; break;
        case StageType::kWristRoll: {
          // q = r_w gamma + the length change of the drive line through the segments.
          double dl = 0.0;
          for (int b = num_mech_; b < nbl; ++b) {
            const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
            if (robot.backbones()[static_cast<size_t>(bl.robot_index)].stage == i) {
              dl = len_[static_cast<size_t>(b)] - bl.L0;
            }
          }
          X_AB.R = math::rot_z((q[0] * lam - dl) / st.wrist.radius);
          break;
        }
        case StageType::kToolOffset: X_AB = st.tool.X; break;
        case StageType::kSegment: break;
      }
      // The rod wrench passes the rigid stage: n_B = R^T n_A, m_B = R^T (m_A - p x n_A).
      const Vec3 mB = X_AB.R.transpose() * (m - X_AB.p.cross(n));
      n = X_AB.R.transpose() * n;
      m = mB;
      X = X * X_AB;
      if (record) result_.X_stage[static_cast<size_t>(i)] = X;
      continue;
    }
    const SegmentLayout& sg = segments_[static_cast<size_t>(kind)];
    RodRhs rhs{&sg.kse, &sg.kbt, sg.present.data(), sg.num_present, rs.data(), tau.data(),
               Vec3::Zero()};
    if (options_.gravity) rhs.fe_W = options_.g_W * (sg.mass_per_length * lam);
    Vec3 p = X.p;
    Mat3 R = X.R;
    Vec3 v = sg.kse_inv.cwiseProduct(n) + Vec3::UnitZ();
    Vec3 u = sg.kbt_inv.cwiseProduct(m);
    if (have_prev) {
      // Backbones passing the end disk of the previous segment change direction there (the
      // strains jump with the stiffness): the disk takes the kink force
      // F_i = tau_i (t_i^+ - t_i^-) of each one (n+ = n- - F, m+ = m- - r x F). Fixed point in
      // (v, u): the kink forces are small against the rod's stiffness.
      const Vec3 n0 = n, m0 = m;
      for (int it = 0; it < 8; ++it) {
        Vec3 Fb = Vec3::Zero(), Mb = Vec3::Zero();
        for (int k = 0; k < sg.num_present; ++k) {
          const int b = sg.present[static_cast<size_t>(k)];
          const double tb = tau[static_cast<size_t>(b)];
          if (tb == 0.0) continue;
          const Vec3& r = rs[static_cast<size_t>(b)];
          const Vec3 t_plus = (v + u.cross(r)).normalized();
          const Vec3 F = tb * (t_plus - R.transpose() * t_prev[static_cast<size_t>(b)]);
          Fb += F;
          Mb += r.cross(F);
        }
        n = n0 - Fb;
        m = m0 - Mb;
        v = sg.kse_inv.cwiseProduct(n) + Vec3::UnitZ();
        u = sg.kbt_inv.cwiseProduct(m);
      }
    }
    // Contacts in this segment, sorted by arc length.
    std::array<int, kMaxContacts> order{};
    int nseg = 0;
    const double s0 = sg.s_begin, s1 = sg.s_begin + sg.length;
    const bool is_last = kind == last_segment;
    for (int k = 0; k < nc; ++k) {
      const double sk = cs[static_cast<size_t>(k)];
      const bool inside = sk >= s0 && (sk < s1 || (is_last && sk <= s1));
      if (!inside) continue;
      int j = nseg++;
      while (j > 0 && cs[static_cast<size_t>(order[static_cast<size_t>(j - 1)])] > sk) {
        order[static_cast<size_t>(j)] = order[static_cast<size_t>(j - 1)];
        --j;
      }
      order[static_cast<size_t>(j)] = k;
    }
    int next = 0;
    auto apply_contacts_until = [&](double s_local_end, double& s_local, bool inclusive) {
      (void)inclusive;
      while (next < nseg) {
        const int k = order[static_cast<size_t>(next)];
        // (min: the tip's arc length less s0 may round past the segment's length)
        const double sk = std::min(cs[static_cast<size_t>(k)] - s0, sg.length);
        if (sk > s_local_end) break;
        // Integrate to the contact point, then apply its force as a jump in n.
        const double hstep = sk - s_local;
        if (hstep > 0.0) {
          rk4_step(rhs, sg, hstep, p, R, v, u, len_.data());  // variable step in this cell (§4.3)
          s_local = sk;
        }
        ContactEval& ce = ceval_[static_cast<size_t>(k)];
        ce.s_local = sk;
        ce.segment = kind;
        ce.p = p;
        ce.t = (R * v).normalized();
        const Obstacle& ob = (*in.obstacles)[static_cast<size_t>(state_.contact_obstacle[static_cast<size_t>(k)])];
        ce.gap = obstacle_gap(ob, p, sg.body_radius, ce.normal);
        if (!std::isfinite(ce.gap)) ce.gap = 1.0;
        const int slot = contact_slot(k);
        Vec3 F = ce.normal * x[slot];
        if (state_.contact_friction[static_cast<size_t>(k)] != kContactFrictionless) {
          // Tangential (friction) force in the basis fixed at the anchor.
          const Vec3& nu = state_.contact_anchor_normal[static_cast<size_t>(k)];
          const Vec3 e1 = nu.unitOrthogonal(), e2 = nu.cross(e1);
          F += x[slot + 2] * e1 + x[slot + 3] * e2;
        }
        n = sg.kse.cwiseProduct(v - Vec3::UnitZ());
        n -= R.transpose() * F;  // n+ = n- - R^T F
        v = sg.kse_inv.cwiseProduct(n) + Vec3::UnitZ();
        ++next;
      }
    };
    double s_local = 0.0;
    apply_contacts_until(0.0, s_local, true);
    auto record_node = [&](int j) {
      if (!record) return;
      const auto idx = static_cast<size_t>(sg.node_offset + j);
      result_.nodes[idx].p = p;
      result_.nodes[idx].R = R;
      result_.curvature[idx] = u;
      result_.strain[idx] = v;
    };
    record_node(0);
    for (int j = 0; j < sg.steps; ++j) {
      const double s_end = j + 1 == sg.steps ? sg.length : (j + 1) * sg.h;
      apply_contacts_until(s_end, s_local, false);
      const double hstep = s_end - s_local;
      if (hstep > 0.0) {
        rk4_step(rhs, sg, hstep, p, R, v, u, len_.data());
      }
      s_local = s_end;
      record_node(j + 1);
    }
    apply_contacts_until(sg.length, s_local, true);
    // Rod wrench after the contacts of the last cell.
    n = sg.kse.cwiseProduct(v - Vec3::UnitZ());
    m = sg.kbt.cwiseProduct(u);
    for (int k = 0; k < sg.num_present; ++k) {
      const int b = sg.present[static_cast<size_t>(k)];
      t_prev[static_cast<size_t>(b)] = R * (v + u.cross(rs[static_cast<size_t>(b)])).normalized();
    }
    have_prev = true;
    // End disk: terminating backbones apply F_i = -tau_i t_i at r_i (§4.2);
    // n+ = n- - F_i, m+ = m- - r_i x F_i.
    for (int k = 0; k < sg.num_term; ++k) {
      const int b = sg.term[static_cast<size_t>(k)];
      const Vec3& r = rs[static_cast<size_t>(b)];
      const Vec3 s = v + u.cross(r);
      const Vec3 F = -tau[static_cast<size_t>(b)] * s.normalized();
      n -= F;
      m -= r.cross(F);
    }
    X.p = p;
    X.R = R;
    if (record) result_.X_stage[static_cast<size_t>(i)] = X;
    if (kind == last_segment) {
      // Tip: the remaining wrench equals the applied tip wrench (in the body frame).
      const Vec3 f = R.transpose() * (in.tip_wrench_W.head<3>() * lam);
      const Vec3 l = R.transpose() * (in.tip_wrench_W.tail<3>() * lam);
      tip_residual_.head<3>() = n - f;
      tip_residual_.tail<3>() = (m - l) / ms;
      X_last_disk = X;
    }
  }
  if (options_.probe_radius > 0.0 && in.obstacles && !in.obstacles->empty()) {
    // The probe at the chain tip: its contact force F (a smooth function of the tip position
    // for soft obstacles) loads the last end disk with F and (p_tip - p_disk) x F.
    double gap = 0.0;
    const Vec3 F = sphere_contact_force(*in.obstacles, X.p, options_.probe_radius,
                                        options_.probe_rigid_stiffness, &gap);
    const Mat3 Rt = X_last_disk.R.transpose();
    tip_residual_.head<3>() -= Rt * F;
    tip_residual_.tail<3>() -= Rt * (X.p - X_last_disk.p).cross(F) / ms;
    if (record) {
      result_.probe_force_W = F;
      result_.probe_gap = gap;
    }
  } else if (record) {
    result_.probe_force_W.setZero();
    result_.probe_gap = std::numeric_limits<double>::infinity();
  }
  if (record) result_.tip = X;
}

// ---- Residual assembly ------------------------------------------------------------------

void StaticsSolver::assemble(const StaticsInput& in, const double* x, double* r) {
  const double ls = options_.length_scale;
  const double lam = in.load_scale;
  for (int i = 0; i < 6; ++i) r[i] = tip_residual_[i];
  for (int b = 0; b < num_mech_; ++b) {
    const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
    const int a = bl.actuator;
    const double tau = x[6 + b];
    const double ext = 1.0 + tau / bl.EA;
    const int fm = state_.friction_mode[static_cast<size_t>(b)];
    const bool force_mode = in.mode[static_cast<size_t>(a)] == ActuatorMode::kForce;
    double& out = r[6 + b];
    if (bl.coupled || !force_mode) {
      const double qa = bl.coupled ? x[6 + num_mech_ + coupled_slot_[static_cast<size_t>(a)]] * ls
                                   : in.q[a] * lam;
      double y;
      if (fm == 0) {
        y = state_.slide_prev[b];
      } else {
        y = bl.sign * qa + line_displacement(b, actuator_side(b, tau, fm));
      }
      out = (len_[static_cast<size_t>(b)] - (bl.L0 + y) * ext) / ls;
    } else {
      if (fm == 0) {
        out = (len_[static_cast<size_t>(b)] - (bl.L0 + state_.slide_prev[b]) * ext) / ls;
      } else {
        const double f = in.force[a] * lam;
        double tau_req = f;
        if (fm != kFree) {
          const double e = std::exp(friction_exponent(b));
          const bool up = (fm == -1) == (f >= 0.0);
          tau_req = up ? f / e : f * e;
        }
        out = tau - tau_req;
      }
    }
  }
  for (size_t c = 0; c < coupled_.size(); ++c) {
    const int a = coupled_[c];
    double& out = r[6 + num_mech_ + static_cast<int>(c)];
    if (in.mode[static_cast<size_t>(a)] == ActuatorMode::kForce) {
      double sum = 0.0;
      for (int rb : robot_->actuators()[static_cast<size_t>(a)].backbones) {
        for (int b = 0; b < num_mech_; ++b) {
          if (backbones_[static_cast<size_t>(b)].robot_index != rb) continue;
          sum += backbones_[static_cast<size_t>(b)].sign *
                 actuator_side(b, x[6 + b], state_.friction_mode[static_cast<size_t>(b)]);
        }
      }
      out = sum - in.force[a] * lam;
    } else {
      out = x[6 + num_mech_ + static_cast<int>(c)] - in.q[a] * lam / ls;
    }
  }
  for (int k = 0; k < state_.num_contacts; ++k) {
    const ContactEval& ce = ceval_[static_cast<size_t>(k)];
    const Obstacle& ob = (*in.obstacles)[static_cast<size_t>(state_.contact_obstacle[static_cast<size_t>(k)])];
    const int slot = contact_slot(k);
    const double lambda = x[slot];
    double* rc = r + slot;
    rc[0] = ob.soft() ? lambda - contact_force_law(ob, obstacle_stiffness(ob, ce.p), ce.gap) : ce.gap / ls;
    const double pin = state_.contact_pin[static_cast<size_t>(k)];
    const int fr = state_.contact_friction[static_cast<size_t>(k)];
    const auto ks = static_cast<size_t>(k);
    if (fr == kContactStick) {
      // Stuck: the material point at the anchor's arc length stays at the anchor.
      const Vec3& nu = state_.contact_anchor_normal[ks];
      const Vec3 e1 = nu.unitOrthogonal(), e2 = nu.cross(e1);
      const Vec3 d = ce.p - state_.contact_anchor[ks];
      rc[1] = x[slot + 1] - state_.contact_anchor_s[ks];
      rc[2] = e1.dot(d) / ls;
      rc[3] = e2.dot(d) / ls;
    } else {
      rc[1] = std::isnan(pin) ? ce.normal.dot(ce.t) : x[slot + 1] - pin;
      if (fr == kContactSlip) {
        // Slipping: the friction force is mu lambda along the direction the stuck trial found.
        const double mu_lambda = ob.mu * lambda;
        rc[2] = x[slot + 2] - mu_lambda * state_.contact_slip_dir[ks].x();
        rc[3] = x[slot + 3] - mu_lambda * state_.contact_slip_dir[ks].y();
      } else {
        rc[2] = x[slot + 2];
        rc[3] = x[slot + 3];
      }
    }
  }
}

void StaticsSolver::evaluate(const StaticsInput& in, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> r) {
  // Records the nodes: the last evaluation of a converged Newton run is at the solution.
  integrate(in, x.data(), true);
  assemble(in, x.data(), r.data());
  ++result_.evaluations;
}

void StaticsSolver::residual(const StaticsInput& in, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> r) {
  check_input(in);
  const int n = num_unknowns();
  if (x.size() != n || r.size() != n) throw InputError("plant: residual: wrong size of x or r");
  x_.head(n) = x;
  records_valid_ = false;
  evaluate(in, x_.head(n), r_.head(n));
  r = r_.head(n);
}

// The Jacobian is split as J = B + A: B = (d assemble / d records) (d records / d x), the
// part through the rod integration (tip wrench, backbone lengths, contact gaps), and
// A = d assemble / d x with the records held, the explicit algebraic part (line compliance,
// backlash, capstan friction, force-mode and coupled rows, soft contact laws). A is strongly
// nonlinear (the backlash dead band is 0.02 N wide) but costs only assemblies, so it is
// recomputed at every iterate; B is smooth and kept between solves with Broyden updates.

// B by forward differences: integrate at x + h e_j, assemble at the unperturbed x.
void StaticsSolver::refresh_jacobian(const StaticsInput& in) {
  const int n = num_unknowns();
  MatX& B = state_.J;
  // r_ at x_ is current (records at x_).
  assemble(in, x_.data(), r_base_.data());
  const int alg0 = 6 + num_mech_, alg1 = base_unknowns_;
  for (int j = 0; j < n; ++j) {
    const bool frictionless_force =
        j >= alg1 && (j - alg1) % kContactUnknowns >= 2 &&
        state_.contact_friction[static_cast<size_t>((j - alg1) / kContactUnknowns)] == kContactFrictionless;
    if ((j >= alg0 && j < alg1) || frictionless_force) {
      // Coupled actuator positions and the unused friction forces of frictionless contacts
      // do not enter the integration.
      B.col(j).head(n).setZero();
      continue;
    }
    const double xj = x_[j];
    double h = options_.fd_step * std::max(1.0, std::abs(xj));
    // A contact's arc length at the tip differences backward: the body ends there.
    const bool arc_length = j >= alg1 && (j - alg1) % kContactUnknowns == 1;
    if (arc_length && (xj + h) * options_.length_scale > total_length_) h = -h;
    x_[j] = xj + h;
    integrate(in, x_.data(), true);
    ++result_.evaluations;
    x_[j] = xj;
    assemble(in, x_.data(), r_try_.data());
    for (int i = 0; i < n; ++i) B(i, j) = (r_try_[i] - r_base_[i]) / h;
  }
  state_.jacobian_valid = true;
  ++result_.jacobians;
}

// A at x (the records of the last integration held): forward differences of the assembly.
void StaticsSolver::explicit_jacobian(const StaticsInput& in, double* x) {
  const int n = num_unknowns();
  assemble(in, x, r_base_.data());
  for (int j = 0; j < n; ++j) {
    if (j < 6) {  // n(0), m(0) enter only the integration
      Ax_.col(j).head(n).setZero();
      continue;
    }
    const double xj = x[j];
    const double h = options_.fd_step * std::max(1.0, std::abs(xj));
    x[j] = xj + h;
    assemble(in, x, r_try_.data());
    x[j] = xj;
    for (int i = 0; i < n; ++i) Ax_(i, j) = (r_try_[i] - r_base_[i]) / h;
  }
}

bool StaticsSolver::records_reusable(const StaticsInput& in) const {
  if (!records_valid_ || in.load_scale != last_scale_ || in.obstacles != last_obstacles_ ||
      state_.num_contacts != last_contacts_ || in.tip_wrench_W != last_tip_) {
    return false;
  }
  for (int a = 0; a < robot_->num_q(); ++a) {
    if (robot_->actuators()[static_cast<size_t>(a)].kind != model::ActuatorKind::kBackbone &&
        in.q[a] != last_q_[a]) {
      return false;
    }
  }
  return true;
}

bool StaticsSolver::pin_leaving_contacts(const double* dx) {
  const double ls = options_.length_scale;
  bool pinned = false;
  for (int k = 0; k < state_.num_contacts; ++k) {
    double& pin = state_.contact_pin[static_cast<size_t>(k)];
    if (!std::isnan(pin)) continue;
    const int slot = contact_slot(k);
    const double s = (x_[slot + 1] + dx[slot + 1]) * ls;
    if (s >= 0.0 && s <= total_length_) continue;
    if (!pinned) state_.x.head(num_unknowns()) = x_.head(num_unknowns());  // restart from x_
    pin = (s > total_length_ ? total_length_ : 0.0) / ls;
    state_.x[slot + 1] = pin;
    pinned = true;
  }
  if (pinned) {
    state_.jacobian_valid = false;
    newton_pinned_ = true;
  }
  return pinned;
}

bool StaticsSolver::run_newton(const StaticsInput& in) {
  newton_pinned_ = false;
  const int n = num_unknowns();
  x_.head(n) = state_.x.head(n);
  if (records_reusable(in)) {
    assemble(in, x_.data(), r_.data());  // the rod at x is unchanged: only the targets moved
  } else {
    evaluate(in, x_.head(n), r_.head(n));
  }
  records_valid_ = false;
  double norm = inf_norm(r_.data(), n);
  result_.residual = norm;
  if (norm <= options_.tolerance) return true;
  bool fresh = false;
  // J = B + A at x_ (records at x_); refresh_jacobian() leaves the records perturbed, so A first.
  auto factor = [&](bool refresh) {
    explicit_jacobian(in, x_.data());
    if (refresh) {
      refresh_jacobian(in);
      fresh = true;
    }
    lu_.topLeftCorner(n, n) = state_.J.topLeftCorner(n, n) + Ax_.topLeftCorner(n, n);
    lu_factor(lu_, n, piv_);
  };
  factor(!state_.jacobian_valid);
  for (int it = 0; it < options_.max_iterations; ++it) {
    ++result_.iterations;
    dx_.head(n) = -r_.head(n);
    lu_solve(lu_, n, piv_, dx_.data());
    if (!dx_.head(n).allFinite()) {
      evaluate(in, x_.head(n), r_.head(n));
      return false;
    }
    // A free contact the full step carries past an end of the body is pinned at that end (the
    // arc length has no body there, so the closest-point row would stall): Newton restarts
    // with the pinned row (solve_with_active_sets counts it as an active-set round).
    if (pin_leaving_contacts(dx_.data())) {
      evaluate(in, state_.x.head(n), r_.head(n));
      return false;
    }
    const double sq0 = sq_norm(r_.data(), n);
    double alpha = 1.0, sq_try = 0.0;
    bool accepted = false;
    for (int k = 0; k < 12; ++k) {
      x_try_.head(n) = x_.head(n) + alpha * dx_.head(n);
      evaluate(in, x_try_.head(n), r_try_.head(n));
      sq_try = sq_norm(r_try_.data(), n);
      if (sq_try < (1.0 - 1e-4 * alpha) * sq0) {
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) {
      if (fresh) {
        state_.x.head(n) = x_.head(n);
        evaluate(in, x_.head(n), r_.head(n));  // leave the records at state_.x
        return false;
      }
      evaluate(in, x_.head(n), r_.head(n));  // records back at x_
      factor(true);
      continue;
    }
    // Broyden (good) update of B along the step with the records' share of the change:
    // B += (y - B dx) dx^T / |dx|^2, y = assemble(records(x_new), x_old) - r(x_old).
    dx_.head(n) = x_try_.head(n) - x_.head(n);
    const double dd = dx_.head(n).squaredNorm();
    if (dd > 0.0) {
      assemble(in, x_.data(), r_base_.data());
      r_base_.head(n) -= r_.head(n);
      r_base_.head(n).noalias() -= state_.J.topLeftCorner(n, n) * dx_.head(n);
      state_.J.topLeftCorner(n, n).noalias() += (r_base_.head(n) / dd) * dx_.head(n).transpose();
    }
    x_.head(n) = x_try_.head(n);
    r_.head(n) = r_try_.head(n);
    const double norm_new = inf_norm(r_.data(), n);
    const double rate = norm_new / norm;
    norm = norm_new;
    result_.residual = norm;
    state_.x.head(n) = x_.head(n);
    if (norm <= options_.tolerance) return true;
    fresh = false;
    const bool refresh = rate > options_.refresh_rate;
    factor(refresh);
  }
  state_.x.head(n) = x_.head(n);
  evaluate(in, x_.head(n), r_.head(n));
  return false;
}

// ---- Active sets ------------------------------------------------------------------------

bool StaticsSolver::contact_pass(const StaticsInput& in) {
  if (!in.obstacles || in.obstacles->empty()) {
    if (state_.num_contacts == 0) return false;
    state_.num_contacts = 0;
    state_.jacobian_valid = false;
    return true;
  }
  const double ls = options_.length_scale;
  bool changed = false;
  // Drop contacts that pull (rigid: lambda < 0; soft: lambda < 0 means a positive gap); pin
  // contacts whose arc length left the body.
  for (int k = 0; k < state_.num_contacts;) {
    const int slot = contact_slot(k);
    const double lambda = state_.x[slot];
    if (lambda < -1e-9) {
      drop_contact(k);
      changed = true;
      continue;
    }
    const double s = state_.x[slot + 1] * ls;
    double& pin = state_.contact_pin[static_cast<size_t>(k)];
    if (std::isnan(pin) && (s < 0.0 || s > total_length_)) {
      pin = std::clamp(s, 0.0, total_length_) / ls;
      changed = true;
    } else if (!std::isnan(pin)) {
      // A pinned contact is released when the gap falls from the end into the body
      // (dg/ds = nu . t): the obstacle's closest point has moved back onto the body.
      const ContactEval& ce = ceval_[static_cast<size_t>(k)];
      const double slope = ce.normal.dot(ce.t);
      const bool at_tip = pin * ls >= 0.5 * total_length_;
      if ((at_tip && slope > 1e-6) || (!at_tip && slope < -1e-6)) {
        pin = kNaN;
        changed = true;
      }
    }
    ++k;
  }
  // New contacts: the deepest point of each obstacle along the centreline (searched between
  // the nodes, so a rod across a cell is found when it first touches), deeper than the
  // tolerance and away from the contacts already held on that obstacle.
  for (size_t o = 0; o < in.obstacles->size(); ++o) {
    const Obstacle& ob = (*in.obstacles)[o];
    double best = -options_.contact_tolerance;
    double best_s = kNaN;
    for (size_t seg = 0; seg < segments_.size(); ++seg) {
      const SegmentLayout& sg = segments_[seg];
      for (int j = 0; j < sg.steps; ++j) {
        double s_at = 0.0;
        const double g = cell_min_gap(ob, static_cast<int>(seg), j, s_at);
        if (!(g < best)) continue;
        bool near = false;
        for (int k = 0; k < state_.num_contacts; ++k) {
          if (state_.contact_obstacle[static_cast<size_t>(k)] != static_cast<int>(o)) continue;
          const double sk = state_.x[contact_slot(k) + 1] * ls;
          if (std::abs(sk - s_at) < 3.0 * sg.h) near = true;
        }
        if (near) continue;
        best = g;
        best_s = s_at;
      }
    }
    const bool found = !std::isnan(best_s);
    if (found && state_.num_contacts < kMaxContacts) {
      const int k = state_.num_contacts++;
      state_.contact_obstacle[static_cast<size_t>(k)] = static_cast<int>(o);
      state_.contact_pin[static_cast<size_t>(k)] = kNaN;
      // At an end of the body with the gap still falling outward, the closest point lies
      // beyond the body: the contact starts pinned at that end (s past an end has no body).
      const bool at_tip = best_s >= total_length_ - 1e-12, at_base = best_s <= 1e-12;
      if (at_tip || at_base) {
        const auto j = at_tip ? result_.nodes.size() - 1 : size_t{0};
        const int seg = stage_kind_[static_cast<size_t>(result_.node_stage[j])];
        Vec3 nrm;
        obstacle_gap(ob, result_.nodes[j].p, segments_[static_cast<size_t>(seg)].body_radius, nrm);
        const double slope = nrm.dot(result_.nodes[j].R * result_.strain[j]);
        if ((at_tip && slope <= 0.0) || (at_base && slope >= 0.0)) {
          state_.contact_pin[static_cast<size_t>(k)] = (at_tip ? total_length_ : 0.0) / ls;
        }
      }
      const int slot = contact_slot(k);
      state_.x[slot] = 0.0;
      state_.x[slot + 1] = best_s / ls;
      state_.x[slot + 2] = state_.x[slot + 3] = 0.0;
      // A new contact is found without friction; its friction acts from the next solve on.
      state_.contact_friction[static_cast<size_t>(k)] = kContactFrictionless;
      changed = true;
    }
  }
  if (changed) state_.jacobian_valid = false;
  return changed;
}

void StaticsSolver::drop_contact(int k) {
  for (int j = k; j + 1 < state_.num_contacts; ++j) {
    const auto a = static_cast<size_t>(j), b = static_cast<size_t>(j + 1);
    for (int i = 0; i < kContactUnknowns; ++i) state_.x[contact_slot(j) + i] = state_.x[contact_slot(j + 1) + i];
    state_.contact_obstacle[a] = state_.contact_obstacle[b];
    state_.contact_pin[a] = state_.contact_pin[b];
    state_.contact_friction[a] = state_.contact_friction[b];
    state_.contact_anchor[a] = state_.contact_anchor[b];
    state_.contact_anchor_s[a] = state_.contact_anchor_s[b];
    state_.contact_anchor_normal[a] = state_.contact_anchor_normal[b];
    state_.contact_slip_dir[a] = state_.contact_slip_dir[b];
  }
  --state_.num_contacts;
  state_.jacobian_valid = false;
}

// Coulomb at the contacts: a stuck contact whose tangential force exceeds mu lambda slips,
// with the friction force mu lambda along the stuck trial's force (return mapping).
bool StaticsSolver::contact_friction_pass(const StaticsInput& in) {
  bool changed = false;
  for (int k = 0; k < state_.num_contacts; ++k) {
    const auto ks = static_cast<size_t>(k);
    if (state_.contact_friction[ks] != kContactStick) continue;
    const Obstacle& ob = (*in.obstacles)[static_cast<size_t>(state_.contact_obstacle[ks])];
    const int slot = contact_slot(k);
    const double lambda = std::max(0.0, state_.x[slot]);
    const Vec2 f(state_.x[slot + 2], state_.x[slot + 3]);
    const double ft = f.norm();
    if (ft > ob.mu * lambda * (1.0 + 1e-9) + 1e-12) {
      state_.contact_friction[ks] = kContactSlip;
      state_.contact_slip_dir[ks] = f / ft;
      state_.jacobian_valid = false;
      changed = true;
    }
  }
  return changed;
}

bool StaticsSolver::friction_pass(const StaticsInput& in) {
  bool changed = false;
  const double lam = in.load_scale;
  const double ftol = 1e-9, ytol = 1e-12;
  for (int b = 0; b < num_mech_; ++b) {
    const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
    int& fm = state_.friction_mode[static_cast<size_t>(b)];
    if (fm == kFree) continue;
    if (bl.coupled) continue;  // coupled pairs slide in the direction chosen at the start
    const int a = bl.actuator;
    const bool force_mode = in.mode[static_cast<size_t>(a)] == ActuatorMode::kForce;
    const double tau = state_.x[6 + b];
    const double ext = 1.0 + tau / bl.EA;
    const double y_prev = state_.slide_prev[b];
    const double hi = actuator_side(b, tau, -1), lo = actuator_side(b, tau, +1);
    if (fm == 0) {
      const double tau_act = force_mode ? in.force[a] * lam
                                        : line_force_from_displacement(b, y_prev - bl.sign * in.q[a] * lam);
      if (tau_act > std::max(hi, lo) + ftol) {
        fm = -1;
        changed = true;
      } else if (tau_act < std::min(hi, lo) - ftol) {
        fm = +1;
        changed = true;
      }
    } else {
      double y;
      if (force_mode) {
        y = len_[static_cast<size_t>(b)] / ext - bl.L0;
      } else {
        y = bl.sign * in.q[a] * lam + line_displacement(b, actuator_side(b, tau, fm));
      }
      // At zero force both sliding directions are the same free line: no direction to check.
      const bool free_line = force_mode && std::abs(in.force[a] * lam) <= ftol;
      if (!free_line && ((fm == -1 && y > y_prev + ytol) || (fm == +1 && y < y_prev - ytol))) {
        fm = 0;
        changed = true;
      }
    }
  }
  // A mode change alters one residual row; the Broyden updates repair J (no refresh).
  return changed;
}

const StaticsResult& StaticsSolver::solve_with_active_sets(const StaticsInput& in) {
  bool ok = false;
  for (int round = 0; round < options_.max_active_set_rounds; ++round) {
    ok = run_newton(in);
    if (!ok && newton_pinned_) continue;  // a contact reached an end: solve again, pinned
    if (!ok) break;
    // The nodes and lengths of the last evaluation (at the solution) feed the scans.
    const bool c = contact_pass(in);
    const bool f = friction_pass(in);
    const bool cf = in.obstacles && contact_friction_pass(in);
    if (!c && !f && !cf) break;
    // Last round: solve once more with the final sets and accept that equilibrium.
    ok = round + 1 < options_.max_active_set_rounds ? false : run_newton(in);
  }
  result_.converged = ok;
  return result_;
}

void StaticsSolver::finish(const StaticsInput& in) {
  const double ls = options_.length_scale;
  const double lam = in.load_scale;
  const int n = num_unknowns();
  // integrate() of the last evaluation was at state_.x (converged or not).
  assemble(in, state_.x.data(), r_.data());
  result_.residual = inf_norm(r_.data(), n);
  records_valid_ = true;
  last_tip_ = in.tip_wrench_W;
  last_scale_ = in.load_scale;
  last_obstacles_ = in.obstacles;
  last_contacts_ = state_.num_contacts;
  last_q_ = in.q;
  result_.backbone_tension.setZero();
  result_.backbone_actuator_force.setZero();
  result_.backbone_length.setZero();
  result_.backbone_slide.setZero();
  result_.actuator_force.setZero();
  for (int a = 0; a < robot_->num_q(); ++a) result_.actuator_position[a] = in.q[a] * lam;
  for (int b = 0; b < num_mech_; ++b) {
    const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
    const int a = bl.actuator;
    const double tau = state_.x[6 + b];
    const double ext = 1.0 + tau / bl.EA;
    const int fm = state_.friction_mode[static_cast<size_t>(b)];
    const bool force_mode = in.mode[static_cast<size_t>(a)] == ActuatorMode::kForce;
    const double y = len_[static_cast<size_t>(b)] / ext - bl.L0;
    double tau_act;
    if (fm == 0) {
      tau_act = force_mode ? in.force[a] * lam
                           : line_force_from_displacement(b, y - bl.sign * in.q[a] * lam);
      if (!std::isfinite(tau_act) || std::abs(tau_act) > 1e299) tau_act = tau;
    } else {
      tau_act = actuator_side(b, tau, fm);
    }
    const auto k = static_cast<Eigen::Index>(bl.robot_index);
    result_.backbone_tension[k] = tau;
    result_.backbone_actuator_force[k] = tau_act;
    result_.backbone_length[k] = len_[static_cast<size_t>(b)];
    result_.backbone_slide[k] = y;
    result_.actuator_force[a] += bl.sign * tau_act;
    if (bl.coupled) {
      result_.actuator_position[a] = state_.x[6 + num_mech_ + coupled_slot_[static_cast<size_t>(a)]] * ls;
    } else if (force_mode) {
      result_.actuator_position[a] = bl.sign * (y - line_displacement(b, tau_act));
    }
    state_.slide_prev[b] = y;
  }
  // Bend of each backbone inside the robot (for the disk friction of the next solve).
  state_.bend_angle.setZero();
  for (const SegmentLayout& sg : segments_) {
    double bend = 0.0;
    for (int j = 0; j < sg.steps; ++j) {
      const Vec3& u0 = result_.curvature[static_cast<size_t>(sg.node_offset + j)];
      const Vec3& u1 = result_.curvature[static_cast<size_t>(sg.node_offset + j + 1)];
      bend += 0.5 * sg.h * (u0.head<2>().norm() + u1.head<2>().norm());
    }
    for (int k = 0; k < sg.num_present; ++k) {
      const int b = sg.present[static_cast<size_t>(k)];
      if (b < num_mech_) state_.bend_angle[b] += bend;
    }
  }
  result_.contacts.clear();
  for (int k = 0; k < state_.num_contacts; ++k) {
    const ContactEval& ce = ceval_[static_cast<size_t>(k)];
    ContactResult c;
    c.obstacle = state_.contact_obstacle[static_cast<size_t>(k)];
    c.stage = segments_[static_cast<size_t>(ce.segment)].stage;
    c.sigma = ce.s_local;
    c.p_W = ce.p;
    const int slot = contact_slot(k);
    const auto ks = static_cast<size_t>(k);
    c.normal_force = state_.x[slot];
    c.friction = state_.contact_friction[ks];
    if (c.friction != kContactFrictionless) {
      const Vec3& nu = state_.contact_anchor_normal[ks];
      const Vec3 e1 = nu.unitOrthogonal(), e2 = nu.cross(e1);
      c.friction_W = state_.x[slot + 2] * e1 + state_.x[slot + 3] * e2;
    }
    c.force_W = ce.normal * c.normal_force + c.friction_W;
    c.gap = ce.gap;
    result_.contacts.push_back(c);
    // Return mapping for the next solve: a stuck trial from where the contact is now.
    const Obstacle& ob = (*in.obstacles)[static_cast<size_t>(c.obstacle)];
    if (ob.mu > 0.0) {
      // The stuck rows replace the closest-point row: B must be rebuilt unless already stuck.
      if (state_.contact_friction[ks] != kContactStick) state_.jacobian_valid = false;
      state_.contact_friction[ks] = kContactStick;
      state_.contact_anchor[ks] = ce.p;
      state_.contact_anchor_s[ks] = state_.x[slot + 1];
      if (state_.contact_anchor_normal[ks] != ce.normal) {
        // A new tangent basis: the friction force re-expressed in it changes the rod's load
        // slightly, so the records of this solve no longer belong to state_.x.
        state_.contact_anchor_normal[ks] = ce.normal;
        const Vec3 e1 = ce.normal.unitOrthogonal(), e2 = ce.normal.cross(e1);
        const Vec3 ft = c.friction_W - ce.normal * ce.normal.dot(c.friction_W);
        state_.x[slot + 2] = e1.dot(ft);
        state_.x[slot + 3] = e2.dot(ft);
        records_valid_ = false;
      }
    } else {
      state_.contact_friction[ks] = kContactFrictionless;
    }
  }
  state_.initialized = true;
}

const StaticsResult& StaticsSolver::solve(const StaticsInput& in) {
  check_input(in);
  if (!state_.initialized) return solve_cold(in);
  const int num_obstacles = in.obstacles ? static_cast<int>(in.obstacles->size()) : 0;
  for (int k = 0; k < state_.num_contacts; ++k) {
    if (state_.contact_obstacle[static_cast<size_t>(k)] >= num_obstacles) {
      state_.num_contacts = 0;  // the environment changed: find the contacts again
      state_.jacobian_valid = false;
      break;
    }
  }
  for (int k = 0; k < state_.num_contacts;) {
    // An obstacle that disappeared releases its contacts.
    if (!(*in.obstacles)[static_cast<size_t>(state_.contact_obstacle[static_cast<size_t>(k)])].present) {
      drop_contact(k);
    } else {
      ++k;
    }
  }
  result_.iterations = result_.evaluations = result_.jacobians = 0;
  cont_input_ = in;
  cont_input_.load_scale = 1.0;
  solve_with_active_sets(cont_input_);
  if (!result_.converged) {
    // Fall back to continuation from the last equilibrium is not possible without the
    // path; restart from the straight robot.
    const int it = result_.iterations, ev = result_.evaluations, jac = result_.jacobians;
    solve_cold(in);
    result_.iterations += it;
    result_.evaluations += ev;
    result_.jacobians += jac;
    return result_;
  }
  finish(cont_input_);
  return result_;
}

const StaticsResult& StaticsSolver::solve_cold(const StaticsInput& in) {
  check_input(in);
  reset();
  result_.iterations = result_.evaluations = result_.jacobians = 0;
  cont_input_ = in;
  const bool friction = options_.line_friction || options_.disk_friction;
  double done = 0.0, step = 1.0;
  const double min_step = 1.0 / options_.max_continuation_steps;
  bool ok = true;
  while (done < 1.0) {
    const double lam = std::min(1.0, done + step);
    cont_input_.load_scale = lam;
    saved_state_ = state_;
    solve_with_active_sets(cont_input_);
    if (result_.converged) {
      done = lam;
      step = std::min(1.0, 2.0 * step);
    } else {
      state_ = saved_state_;
      step *= 0.5;
      if (step < min_step) {
        ok = false;
        break;
      }
    }
  }
  if (ok && friction) {
    // Friction with the history of a monotone move from the straight robot: every line slid
    // in the direction it ended up displaced.
    finish(cont_input_);
    for (int b = 0; b < num_mech_; ++b) {
      const BackboneLayout& bl = backbones_[static_cast<size_t>(b)];
      if (bl.mu <= 0.0) continue;
      const double y = state_.slide_prev[b];
      state_.friction_mode[static_cast<size_t>(b)] = y < 0.0 ? -1 : +1;
      state_.slide_prev[b] = 0.0;
    }
    state_.jacobian_valid = false;
    solve_with_active_sets(cont_input_);
    ok = result_.converged;
  }
  result_.converged = ok;
  finish(cont_input_);
  result_.converged = ok && result_.residual <= options_.tolerance;
  return result_;
}

double StaticsSolver::cell_min_gap(const Obstacle& ob, int seg, int j, double& s_at) const {
  const SegmentLayout& sg = segments_[static_cast<size_t>(seg)];
  const auto i0 = static_cast<size_t>(sg.node_offset + j), i1 = i0 + 1;
  const double rho = sg.body_radius;
  const double s0 = result_.node_s[i0], h = result_.node_s[i1] - s0;
  Vec3 nrm;
  const double g0 = obstacle_gap(ob, result_.nodes[i0].p, rho, nrm);
  const double g1 = obstacle_gap(ob, result_.nodes[i1].p, rho, nrm);
  s_at = g1 < g0 ? result_.node_s[i1] : s0;
  // The gap is 1-Lipschitz in the point and the cell's points lie within about h of both ends:
  // a cell whose ends are both clear by more than its length has no point in contact.
  if (!(std::isfinite(g0) && std::isfinite(g1)) || 0.5 * (g0 + g1 - 1.5 * h) > 0.0) return std::min(g0, g1);
  // The centreline in the cell: the cubic Hermite curve of the end points and tangents R v
  // (dp/ds), accurate to the RK4 step's order; sampled, then refined by golden section.
  const Vec3& p0 = result_.nodes[i0].p;
  const Vec3& p1 = result_.nodes[i1].p;
  const Vec3 m0 = h * (result_.nodes[i0].R * result_.strain[i0]);
  const Vec3 m1 = h * (result_.nodes[i1].R * result_.strain[i1]);
  auto gap_at = [&](double a) {
    const double a2 = a * a, a3 = a2 * a;
    const Vec3 p = (2.0 * a3 - 3.0 * a2 + 1.0) * p0 + (a3 - 2.0 * a2 + a) * m0 + (3.0 * a2 - 2.0 * a3) * p1 +
                   (a3 - a2) * m1;
    Vec3 n;
    const double g = obstacle_gap(ob, p, rho, n);
    return std::isfinite(g) ? g : 1.0;
  };
  constexpr int kSamples = 8;
  int i_best = 0;
  double g_best = g0;
  for (int i = 1; i <= kSamples; ++i) {
    const double g = i == kSamples ? g1 : gap_at(static_cast<double>(i) / kSamples);
    if (g < g_best) {
      g_best = g;
      i_best = i;
    }
  }
  double lo = std::max(0, i_best - 1) / static_cast<double>(kSamples);
  double hi = std::min(kSamples, i_best + 1) / static_cast<double>(kSamples);
  double a_min = 0.0;
  const double g_min = math::golden_section_minimize(gap_at, lo, hi, 24, a_min);
  // g_best holds the ends and the samples; the refinement wins only when deeper.
  if (g_min < g_best) {
    s_at = s0 + a_min * h;
    return g_min;
  }
  s_at = i_best == kSamples ? result_.node_s[i1] : s0 + (static_cast<double>(i_best) / kSamples) * h;
  return g_best;
}

double StaticsSolver::penetration(const Obstacle& obstacle) const {
  Obstacle o = obstacle;
  o.present = true;
  o.retract = 0.0;
  double depth = 0.0;
  Vec3 nrm;
  for (size_t seg = 0; seg < segments_.size(); ++seg) {
    for (int j = 0; j < segments_[seg].steps; ++j) {
      double s_at = 0.0;
      const double g = cell_min_gap(o, static_cast<int>(seg), j, s_at);
      if (std::isfinite(g)) depth = std::max(depth, -g);
    }
  }
  if (options_.probe_radius > 0.0) {  // the probe sphere at the chain tip
    const double g = obstacle_gap(o, result_.tip.p, options_.probe_radius, nrm);
    if (std::isfinite(g)) depth = std::max(depth, -g);
  }
  return depth;
}

void StaticsSolver::section_forces(std::vector<Vec3>& out) const {
  out.clear();
  for (const SegmentLayout& sg : segments_) {
    for (int j = 0; j <= sg.steps; ++j) {
      const auto idx = static_cast<size_t>(sg.node_offset + j);
      const Mat3& R = result_.nodes[idx].R;
      const Vec3& u = result_.curvature[idx];
      const Vec3& v = result_.strain[idx];
      Vec3 n = R * sg.kse.cwiseProduct(v - Vec3::UnitZ());
      for (int k = 0; k < sg.num_present; ++k) {
        const int b = sg.present[static_cast<size_t>(k)];
        if (b >= num_mech_) continue;
        const Vec3 t = (v + u.cross(backbones_[static_cast<size_t>(b)].r)).normalized();
        n += state_.x[6 + b] * (R * t);
      }
      out.push_back(n);
    }
  }
}

}  // namespace tendril::sim
