#include "tendril/sensing/synthetic.hpp"

#include <algorithm>
#include <cmath>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/model/error.hpp"

namespace tendril::sensing {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
}  // namespace

SyntheticTracker::SyntheticTracker(const SyntheticTrackerOptions& options)
    : options_(options), rng_(options.seed) {
  std::mt19937_64 field(options.field_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int W = std::max(options.bias_waves, 1);
  // 3D RMS over space of sum_i a_i sin(k_i x + phi_i) with E|a_i|^2 = 3 s^2: sqrt(1.5 W) s.
  const double s_p = options.bias_position / std::sqrt(1.5 * W);
  const double s_r = options.bias_angle / std::sqrt(1.5 * W);
  for (int i = 0; i < W; ++i) {
    Wave w;
    Vec3 dir(gauss(field), gauss(field), gauss(field));
    dir.normalize();
    const double lambda =
        options.wavelength_min + (options.wavelength_max - options.wavelength_min) * u(field);
    w.k = dir * (2.0 * kPi / lambda);
    w.phase = 2.0 * kPi * u(field);
    w.amp_p = Vec3(gauss(field), gauss(field), gauss(field)) * s_p;
    w.amp_r = Vec3(gauss(field), gauss(field), gauss(field)) * s_r;
    waves_.push_back(w);
  }
}

void SyntheticTracker::bias(const Vec3& x, Vec3& dp, Vec3& dphi) const {
  dp.setZero();
  dphi.setZero();
  for (const Wave& w : waves_) {
    const double s = std::sin(w.k.dot(x) + w.phase);
    dp += s * w.amp_p;
    dphi += s * w.amp_r;
  }
}

Pose SyntheticTracker::measure(const Pose& X) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double sp = options_.jitter_position / std::sqrt(3.0);
  const double sr = options_.jitter_angle / std::sqrt(3.0);
  Vec3 dp, dphi;
  bias(X.p, dp, dphi);
  Pose Y;
  Y.R = math::exp_so3(dphi) * X.R;
  Y.p = X.p + dp;
  const Vec3 np(gauss(rng_) * sp, gauss(rng_) * sp, gauss(rng_) * sp);
  const Vec3 nr(gauss(rng_) * sr, gauss(rng_) * sr, gauss(rng_) * sr);
  Y.R = math::exp_so3(nr) * Y.R;
  Y.p += np;
  return Y;
}

void chapter4_trajectory(VecX& psi_start, VecX& psi_end) {
  psi_start.resize(6);
  psi_end.resize(6);
  psi_start << 72, 0, 72, 0, 72, 45;
  psi_end << 45, 45, 45, -45, 45, 45;
  psi_start *= kDeg;
  psi_end *= kDeg;
}

SyntheticRun synthetic_run(const model::Robot& robot, const VecX& psi_start, const VecX& psi_end,
                           double T, double rate_hz, std::span<const SyntheticContact> contacts,
                           SyntheticTracker* tracker, double rest_before, double rest_after) {
  const auto& segs = robot.segment_stages();
  const auto nseg = segs.size();
  for (size_t k = 1; k < nseg; ++k) {
    if (segs[k] != segs[k - 1] + 1) {
      throw InputError("synthetic_run: segments of '" + robot.name() + "' are not adjacent");
    }
  }
  for (const SyntheticContact& c : contacts) {
    if (c.segment < 0 || static_cast<size_t>(c.segment) >= nseg) {
      throw InputError("synthetic_run: contact segment out of range");
    }
  }
  kinematics::Workspace ws(robot);
  SyntheticRun run;
  run.rate_hz = rate_hz;
  run.theta_c.assign(nseg, 0.0);
  run.delta_c.assign(nseg, 0.0);
  std::vector<bool> applied(contacts.size(), false);
  const long samples = std::lround((rest_before + T + rest_after) * rate_hz) + 1;
  VecX psi(robot.num_psi()), psi_dot(robot.num_psi());
  for (long i = 0; i < samples; ++i) {
    const double t = i / rate_hz;
    math::quintic(psi_start, psi_end, rest_before, T, t, psi, psi_dot);
    for (size_t c = 0; c < contacts.size(); ++c) {
      if (applied[c] || t < contacts[c].time) continue;
      const int stage = segs[static_cast<size_t>(contacts[c].segment)];
      const model::Stage& st = robot.stage(stage);
      const double th = psi[st.psi_offset], de = psi[st.psi_offset + 1];
      kinematics::set_contact(robot, ws, stage, contacts[c].sigma, th, de);
      run.theta_c[static_cast<size_t>(contacts[c].segment)] = th;
      run.delta_c[static_cast<size_t>(contacts[c].segment)] = de;
      applied[c] = true;
    }
    kinematics::forward_kinematics(robot, ws, psi);
    std::vector<Pose> readings(nseg + 1);
    readings[0] = kinematics::stage_base_frame(robot, ws, segs[0]);
    for (size_t k = 0; k < nseg; ++k) readings[k + 1] = ws.X_0[static_cast<size_t>(segs[k])];
    if (tracker != nullptr) {
      for (Pose& X : readings) X = tracker->measure(X);
    }
    run.t.push_back(t);
    run.psi.push_back(psi);
    run.psi_dot.push_back(psi_dot);
    run.base.emplace_back(readings.begin(), readings.end() - 1);
    run.end.emplace_back(readings.begin() + 1, readings.end());
  }
  return run;
}

}  // namespace tendril::sensing
