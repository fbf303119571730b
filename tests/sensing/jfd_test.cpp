// The joint force deviation with the capstan model of the lines (jfd.hpp): synthetic load
// cells whose friction follows the direction of each line's motion.
#include "tendril/sensing/jfd.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "sensing_test_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

// The exponent of the robot model's capstan for actuator a at psi: mu (wrap + the bends of the
// segments the backbone crosses), written out independently of the detector.
double kappa(const model::Robot& robot, int a, const VecX& psi) {
  const model::Backbone& bb = robot.backbones()[static_cast<size_t>(robot.actuators()[static_cast<size_t>(a)].backbones.front())];
  const model::ActuationLine& line = robot.stage(bb.stage).segment.line;
  double bend = line.wrap_angle;
  for (int s : bb.through) bend += std::abs(psi[robot.stage(s).psi_offset] - model::kTheta0);
  return line.mu * bend;
}

struct Motion {
  std::vector<double> t;
  std::vector<VecX> psi, psi_dot, tau_lc, tau_model;
  std::vector<MatX> J;
};

// A bend of every segment at constant rate that reverses at t = 0.6 s; the load cells read the
// robot-side model forces times e^{+-kappa}, + while the actuator drives the line (power
// tau qdot > 0), switching at once when qdot changes sign; noise 0.01 N; a generalised force
// g on theta of segment `contact` from t = 1.0 s (none when contact < 0).
Motion synthetic_motion(int contact, double g) {
  const model::Robot& robot = test::bajo3seg();
  kinematics::Workspace ws(robot);
  statics::StaticsWorkspace sws(robot);
  Motion m;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  VecX psi0(6), rate(6);
  psi0 << 1.1, 0.2, 1.0, -0.4, 0.9, 0.6;
  rate << -0.25, 0.1, -0.2, 0.15, -0.3, -0.1;
  for (int i = 0; i < 300; ++i) {
    const double t = i * 0.005;
    const double s = t < 0.6 ? 1.0 : -1.0;
    const VecX psi = psi0 + rate * (t < 0.6 ? t : 1.2 - t);
    const VecX psi_dot = s * rate;
    kinematics::forward_kinematics(robot, ws, psi);
    const MatX J = kinematics::joint_jacobian(robot, ws, psi);
    const VecX tau_model = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
    VecX tau_r = tau_model;
    if (contact >= 0 && t >= 1.0) {
      VecX gen = VecX::Zero(6);
      gen[2 * contact] = g;
      tau_r -= J.transpose().completeOrthogonalDecomposition().pseudoInverse() * gen;
    }
    const VecX qdot = J * psi_dot;
    VecX tau_lc(9);
    for (int a = 0; a < 9; ++a) {
      const double drive = tau_r[a] * qdot[a] > 0.0 ? 1.0 : -1.0;
      tau_lc[a] = tau_r[a] * std::exp(drive * kappa(robot, a, psi)) + noise(rng);
    }
    m.t.push_back(t);
    m.psi.push_back(psi);
    m.psi_dot.push_back(psi_dot);
    m.J.push_back(J);
    m.tau_lc.push_back(tau_lc);
    m.tau_model.push_back(tau_model);
  }
  return m;
}

double largest_ratio(JfdDetector& det, const Motion& m, bool capstan, double t_end) {
  double r = 0.0;
  for (size_t i = 0; i < m.t.size() && m.t[i] < t_end; ++i) {
    if (capstan) {
      det.update(m.t[i], m.psi[i], m.psi_dot[i], m.J[i], m.tau_lc[i], m.tau_model[i]);
    } else {
      det.update(m.t[i], m.J[i], m.tau_lc[i], m.tau_model[i]);
    }
    // Not while the lines' directions are unknown (start) or reversing (the synthetic friction
    // switches at once, the detector's play state within the band: AReversalWidens... below).
    if (m.t[i] < 0.1 || (m.t[i] >= 0.6 && m.t[i] < 0.65)) continue;
    for (const JfdSegment& s : det.state().segments) r = std::max(r, s.chi / s.xi);
  }
  return r;
}

TEST(JointForceDeviation, TheCapstanModelRemovesTheLineFrictionOfFreeMotion) {
  const model::Robot& robot = test::bajo3seg();
  const Motion m = synthetic_motion(-1, 0.0);
  JfdOptions o;  // kCapstan
  JfdDetector capstan(robot, o);
  const double r_capstan = largest_ratio(capstan, m, true, 10.0);
  for (const JfdSegment& s : capstan.state().segments) EXPECT_FALSE(s.detected);
  EXPECT_LT(r_capstan, 0.5);
  // The robot side recovered line by line to the noise (last sample, lines moving).
  const VecX& tau_r = capstan.robot_side();
  EXPECT_LT((tau_r - m.tau_model.back()).cwiseAbs().maxCoeff(), 0.06);
  // Without the direction of motion the same load cells deviate by the whole friction: the
  // IV.2 statistic is many times larger.
  o.model = JfdModel::kFraction;
  o.friction_fraction = 0.0;
  JfdDetector raw(robot, o);
  largest_ratio(raw, m, false, 10.0);
  double chi_raw = 0.0, chi_capstan = 0.0;
  for (size_t k = 0; k < 3; ++k) {
    chi_raw = std::max(chi_raw, raw.state().segments[k].chi);
    chi_capstan = std::max(chi_capstan, capstan.state().segments[k].chi);
  }
  EXPECT_GT(chi_raw, 5.0 * chi_capstan);
}

TEST(JointForceDeviation, TheCapstanModelDetectsASmallGeneralisedForceOnTheTouchedSegment) {
  const model::Robot& robot = test::bajo3seg();
  // 8 mN m on theta_k: about 1.5 times the whole friction's deviation of free motion (the raw
  // statistic of the test above), well above the capstan model's threshold.
  for (int k = 0; k < 3; ++k) {
    const Motion m = synthetic_motion(k, 0.008);
    JfdDetector capstan(robot, JfdOptions{});
    largest_ratio(capstan, m, true, 10.0);
    const JfdSegment& s = capstan.state().segments[static_cast<size_t>(k)];
    EXPECT_TRUE(s.detected) << k;
    EXPECT_GE(s.detect_time, 1.0) << k;
    EXPECT_LT(s.detect_time, 1.0 + 0.1) << k;
    for (int j = k + 1; j < 3; ++j) EXPECT_FALSE(capstan.state().segments[static_cast<size_t>(j)].detected) << k << j;
  }
}

TEST(JointForceDeviation, AReversalWidensTheThresholdUntilTheLinesHaveMovedThroughTheirBand) {
  const model::Robot& robot = test::bajo3seg();
  const Motion m = synthetic_motion(-1, 0.0);
  JfdDetector det(robot, JfdOptions{});
  double xi_before = 0.0, xi_peak = 0.0;
  for (size_t i = 0; i < m.t.size(); ++i) {
    det.update(m.t[i], m.psi[i], m.psi_dot[i], m.J[i], m.tau_lc[i], m.tau_model[i]);
    if (m.t[i] > 0.5 && m.t[i] < 0.6) xi_before = std::max(xi_before, det.state().segments[0].xi);
    if (m.t[i] >= 0.6 && m.t[i] < 0.65) xi_peak = std::max(xi_peak, det.state().segments[0].xi);
    if (m.t[i] > 0.8) {
      // A line moving at 0.5 mm/s has crossed its band (backlash 0.02 mm plus the stretch).
      const VecX qdot = m.J[i] * m.psi_dot[i];
      for (int a = 0; a < 9; ++a) {
        if (std::abs(qdot[a]) > 5e-4) {
          EXPECT_NEAR(std::abs(det.state().direction[static_cast<size_t>(a)]), 1.0, 1e-12) << a;
        }
      }
    }
  }
  EXPECT_GT(xi_peak, 1.5 * xi_before);
  for (const JfdSegment& s : det.state().segments) EXPECT_FALSE(s.detected);
}

TEST(JointForceDeviation, CapstanUpdateAllocatesNothingAndRejectsBadInput) {
  const model::Robot& robot = test::bajo3seg();
  const Motion m = synthetic_motion(1, 0.01);
  JfdDetector det(robot, JfdOptions{});
  {
    testing::AllocationScope scope;
    for (size_t i = 0; i < m.t.size(); ++i) {
      det.update(m.t[i], m.psi[i], m.psi_dot[i], m.J[i], m.tau_lc[i], m.tau_model[i]);
    }
    EXPECT_EQ(scope.count(), 0u);
  }
  const VecX short_psi = VecX::Zero(4);
  EXPECT_THROW(det.update(0.0, short_psi, m.psi_dot[0], m.J[0], m.tau_lc[0], m.tau_model[0]), InputError);
  JfdOptions bad;
  bad.residual_fraction = 1.5;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("residual_fraction"), std::string::npos);
  bad = JfdOptions{};
  bad.load_cell_noise = -1.0;
  EXPECT_THROW(JfdDetector(robot, bad), InputError);
}

}  // namespace
}  // namespace tendril::sensing
