#include "tendril/control/hybrid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::control {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

void expect_projector(const Mat6& P, int rank) {
  EXPECT_LT((P * P - P).norm(), 1e-12) << "idempotent";
  EXPECT_LT((P - P.transpose()).norm(), 1e-12) << "symmetric";
  EXPECT_NEAR(P.trace(), rank, 1e-12);
}

TEST(ContactBases, ReciprocalAndProjectionsForPointLinePlane) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 n = random_unit(rng), l = random_unit(rng);
    const ContactDescription cs[] = {point_contact(n), line_contact(n, l), plane_contact(n)};
    const int degree[] = {1, 2, 3};
    for (int c = 0; c < 3; ++c) {
      const ContactDescription& k = cs[c];
      ASSERT_EQ(k.degree(), degree[c]);
      ASSERT_EQ(k.T.cols(), 6 - degree[c]);
      EXPECT_LT((k.N.transpose() * k.T).norm(), 1e-12) << "V.1 N^T T = 0";
      Mat6 Of, Om;
      contact_projections(k, Of, Om);
      expect_projector(Of, degree[c]);
      expect_projector(Om, 6 - degree[c]);
      EXPECT_LT((Of + Om - Mat6::Identity()).norm(), 1e-12) << "V.4";
      // Omega_m from T directly (V.4 first form) equals I - Omega_f.
      Mat6 OmT;
      projector(k.T, OmT);
      EXPECT_LT((OmT - Om).norm(), 1e-10);
      // Constraint wrenches pass Omega_f untouched; allowed twists pass Omega_m.
      for (int j = 0; j < k.degree(); ++j) EXPECT_LT((Of * k.N.col(j) - k.N.col(j)).norm(), 1e-12);
      for (int j = 0; j < k.T.cols(); ++j) EXPECT_LT((Om * k.T.col(j) - k.T.col(j)).norm(), 1e-12);
      // The normal force is always constrained; a tangent translation always allowed.
      Vec6 fn = Vec6::Zero();
      fn.head<3>() = n;
      EXPECT_LT((Of * fn - fn).norm(), 1e-12);
      Vec6 vt = Vec6::Zero();
      vt.head<3>() = k.tangent;
      EXPECT_LT((Om * vt - vt).norm(), 1e-12);
    }
  }
}

TEST(ContactBases, PointContactAlongZIsFigureV3) {
  // Fig. V.3: force along z, translations x, y and all rotations free.
  Mat6 Of, Om;
  contact_projections(point_contact(Vec3::UnitZ()), Of, Om);
  Mat6 expected = Mat6::Zero();
  expected(2, 2) = 1.0;
  EXPECT_LT((Of - expected).norm(), 1e-12);
}

TEST(ContactBases, LineContactResistsTheLiftingMomentOnly) {
  const ContactDescription c = line_contact(Vec3::UnitZ(), Vec3::UnitX());
  Mat6 Of, Om;
  contact_projections(c, Of, Om);
  Vec6 m_lift = Vec6::Zero(), m_roll = Vec6::Zero();
  m_lift[4] = 1.0;  // about y = n x l
  m_roll[3] = 1.0;  // about the line itself: the body rolls freely
  EXPECT_LT((Of * m_lift - m_lift).norm(), 1e-12);
  EXPECT_LT((Of * m_roll).norm(), 1e-12);
}

TEST(ContactBases, BadInputIsRejected) {
  EXPECT_THROW(point_contact(Vec3::Zero()), InputError);
  EXPECT_THROW(line_contact(Vec3::UnitZ(), Vec3::UnitZ()), InputError);
  MatX N(6, 2);
  N.setZero();
  N(0, 0) = 1.0;
  N(0, 1) = 2.0;  // dependent columns
  EXPECT_THROW(custom_contact(N), InputError);
  EXPECT_THROW(custom_contact(MatX::Zero(5, 1)), InputError);
  MatX good = MatX::Zero(6, 2);
  good(0, 0) = 1.0;
  good(5, 1) = 1.0;
  const ContactDescription c = custom_contact(good);
  EXPECT_EQ(c.degree(), 2);
  EXPECT_LT((c.N.transpose() * c.T).norm(), 1e-12);
}

TEST(ShiftWrench, MomentAboutAnotherPoint) {
  Vec6 w;
  w << 1.0, 2.0, -0.5, 0.1, 0.0, 0.3;
  const Vec3 a(0.01, 0.02, 0.03), b(-0.02, 0.0, 0.05);
  const Vec6 wb = shift_wrench(w, a, b);
  // The moment about any point c must agree: m_c = m_a + (a - c) x f = m_b + (b - c) x f.
  const Vec3 c(0.3, -0.1, 0.2), f = w.head<3>();
  EXPECT_LT((Vec3(w.tail<3>()) + (a - c).cross(f) - (Vec3(wb.tail<3>()) + (b - c).cross(f))).norm(), 1e-14);
}

TEST(ConfigurationSplit, SelectsCoordinatesAsVI66) {
  const model::Robot robot = model::builtin_robot("transnasal");
  std::vector<std::string> names;
  for (const std::string& nm : robot.psi_names()) {
    if (nm.find("delta") != std::string::npos || nm == "insertion") names.push_back(nm);
  }
  ASSERT_FALSE(names.empty());
  const ConfigurationSplit split = ConfigurationSplit::from_names(robot, names);
  const int n = robot.num_psi();
  for (int i = 0; i < n; ++i) {
    const bool motion = std::find(names.begin(), names.end(), robot.psi_names()[static_cast<size_t>(i)]) != names.end();
    EXPECT_NEAR(split.Omega()(i, i), motion ? 1.0 : 0.0, 1e-12);
    EXPECT_NEAR(split.Omega_bar()(i, i), motion ? 0.0 : 1.0, 1e-12);
  }
  VecX m = VecX::LinSpaced(n, 1.0, 2.0), c = VecX::LinSpaced(n, -3.0, -1.0), out(n);
  split.merge(m, c, out);
  for (int i = 0; i < n; ++i) EXPECT_DOUBLE_EQ(out[i], split.Omega()(i, i) > 0.5 ? m[i] : c[i]);
  // A non-canonical basis: the projector still is idempotent and of its rank (VI.64 with +).
  MatX T = MatX::Zero(n, 3);
  T(0, 0) = 1.0;
  T(1, 0) = 1.0;
  T(1, 1) = 2.0;
  T(0, 2) = 3.0;  // col 2 = 3 col0 - 1.5 col1 + ... dependent on the first two in rows 0-1
  T(1, 2) = 0.0;
  const ConfigurationSplit s2(robot, T);
  EXPECT_LT((s2.Omega() * s2.Omega() - s2.Omega()).norm(), 1e-12);
  EXPECT_NEAR(s2.Omega().trace(), 2.0, 1e-9);
  EXPECT_THROW(ConfigurationSplit(robot, MatX::Zero(n + 1, 1)), InputError);
}

struct Probe {
  model::Robot robot = model::builtin_robot("probe1seg");
  VecX psi;
  Probe(double theta_deg = 60.0, double delta_deg = 0.0) {
    psi = robot.psi_home();
    psi[robot.psi_index("insertion")] = 0.01;
    psi[robot.psi_index("seg1.theta")] = theta_deg * kDeg;
    psi[robot.psi_index("seg1.delta")] = delta_deg * kDeg;
  }
};

Pose tip_at(const model::Robot& robot, const VecX& psi) {
  kinematics::Workspace ws(robot);
  return kinematics::forward_kinematics(robot, ws, psi);
}

TEST(HybridController, MotionBranchRealisesTheProjectedTwist) {
  // V.6 checked by finite differences of the forward kinematics: the tip moves with
  // Omega_m t_des (position rows, the probe has three coordinates).
  Probe p(60.0, 10.0);
  HybridOptions o;
  o.kp_force = 0.0;
  o.ki_force = 0.0;
  HybridController hc(p.robot, o);
  hc.reset(p.psi);
  hc.engage(point_contact(Vec3(1.0, 0.2, 0.0)));
  Vec6 t;
  t << 0.002, -0.003, 0.001, 0.0, 0.0, 0.0;
  hc.update(t, Vec6::Zero(), Vec6::Zero(), 1e-3, VecX());
  const VecX& rate = hc.psi_dot_motion();
  const double h = 1e-6;
  const Vec3 v_fd = (tip_at(p.robot, p.psi + h * rate).p - tip_at(p.robot, p.psi - h * rate).p) / (2 * h);
  const Vec6 t_m = hc.Omega_m() * t;
  EXPECT_LT((v_fd - t_m.head<3>()).norm(), 1e-4 * t.norm());  // damped least squares
  const Vec3 n = hc.contact().normal;
  EXPECT_LT(std::abs(v_fd.dot(n)), 1e-7) << "no motion along the constrained normal";
}

// V.10 with the robot's straight crossing (as the motion controllers): a tip target on the other
// side of the axis is reached through straight, theta reflected and delta turned by pi, instead
// of stalling at theta_0 (the plain integration clamps theta there).
TEST(HybridController, ResolvedRatesCrossStraight) {
  Probe p(84.0, 0.0);
  HybridController hc(p.robot, HybridOptions{});
  hc.reset(p.psi);
  Pose X = tip_at(p.robot, p.psi);
  const Vec3 start = X.p;
  Pose target = X;
  target.p.x() = -start.x();  // mirrored through the insertion axis
  for (int k = 0; k < 2000; ++k) {
    X = tip_at(p.robot, hc.psi());
    hc.update(pose_twist(target, X, 2.0, 0.0, Vec6::Zero()), Vec6::Zero(), Vec6::Zero(), 5e-3, VecX());
  }
  X = tip_at(p.robot, hc.psi());
  EXPECT_LT((X.p - target.p).norm(), 2e-4) << "tip at " << X.p.transpose() << ", start " << start.transpose();
  const int jt = p.robot.psi_index("seg1.theta"), jd = p.robot.psi_index("seg1.delta");
  EXPECT_LT(hc.psi()[jt], model::kTheta0);
  EXPECT_NEAR(std::abs(hc.psi()[jd]), M_PI, 1e-9);
}

TEST(HybridController, ForceBranchIsThePiLawThroughTheCompliance) {
  // V.7-V.8: w_des = K_p w_e + K_i int w_e; Psi_dot_f = -K^-1 J^T Omega_f w_des with K the
  // configuration-space stiffness (plus the rigid-coordinate stiffness).
  Probe p(70.0, 0.0);
  HybridOptions o;
  o.kp_force = 3.0;
  o.ki_force = 5.0;
  o.feed_forward = false;
  o.limits.psi_dot_max = 1e3;
  o.limits.q_dot_max = 1e3;
  HybridController hc(p.robot, o);
  hc.reset(p.psi);
  hc.engage(point_contact(Vec3::UnitX()));
  Vec6 w_ref = Vec6::Zero(), w_s = Vec6::Zero();
  w_ref[0] = -0.1;  // the environment pushes back along -x: the robot presses along +x
  w_s[0] = -0.04;
  w_s[1] = 0.5;     // a tangential component: projected out
  const double dt = 0.005;
  for (int k = 1; k <= 4; ++k) {
    const VecX psi_before = hc.psi();
    hc.update(Vec6::Zero(), w_ref, w_s, dt, VecX());
    const double we = -0.1 - (-0.04);
    EXPECT_NEAR(hc.w_des()[0], o.kp_force * we + o.ki_force * k * dt * we, 1e-12);
    EXPECT_NEAR(hc.w_des()[1], 0.0, 1e-15);
    // Independent K and J at the previous configuration.
    statics::StaticsWorkspace sws(p.robot);
    MatX K = statics::configuration_stiffness(p.robot, sws, psi_before, Vec6::Zero());
    K(0, 0) += o.rigid_stiffness;
    const Mat6X J = sws.kin.J_task;
    Vec6 wd = Vec6::Zero();
    wd[0] = hc.w_des()[0];
    const VecX expected = -K.ldlt().solve(J.transpose() * wd);
    EXPECT_LT((hc.psi_dot_force() - expected).norm(), 1e-9 * (1.0 + expected.norm()));
    // The tip is driven into the surface (+x): the sign that makes the pressing force grow.
    const double h = 1e-6;
    const Vec3 v = (tip_at(p.robot, psi_before + h * hc.psi_dot_force()).p -
                    tip_at(p.robot, psi_before - h * hc.psi_dot_force()).p) / (2 * h);
    EXPECT_GT(v.x(), 0.0);
  }
}

TEST(HybridController, ForceBranchPredictsTheLockedActuatorWrench) {
  // The compliance used in V.8 is the right one: moving Psi by dPsi with the contact blocking
  // the tip, the generalised force the environment must supply is K dPsi (finite differences
  // of grad U - J_joint^T tau with tau from line stretch, V.37).
  Probe p(55.0, 20.0);
  statics::StaticsWorkspace sws(p.robot);
  const MatX K = statics::configuration_stiffness(p.robot, sws, p.psi, Vec6::Zero());
  const VecX tau0 = sws.tau;
  const VecX Ka = sws.K_a;
  kinematics::Workspace ws(p.robot);
  const VecX q0 = kinematics::inverse_position(p.robot, ws, p.psi);
  auto gen = [&](const VecX& psi) {
    statics::StaticsWorkspace s2(p.robot);
    statics::energy_gradient_hessian(p.robot, s2, psi);
    kinematics::Workspace w2(p.robot);
    const VecX q = kinematics::inverse_position(p.robot, w2, psi);
    const MatX Jq = kinematics::joint_jacobian(p.robot, w2, psi);
    // Locked actuators at q0: a longer backbone stretches its line, tau drops by K_a dq.
    const VecX tau = tau0 - Ka.cwiseProduct(q - q0);
    return VecX(s2.grad_U - Jq.transpose() * tau);
  };
  const int n = p.robot.num_psi();
  for (int j = 1; j < n; ++j) {  // segment coordinates (insertion carries no stiffness)
    VecX d = VecX::Zero(n);
    d[j] = 1e-6;
    const VecX fd = (gen(p.psi + d) - gen(p.psi - d)) / 2e-6;
    for (int i = 1; i < n; ++i) EXPECT_NEAR(fd[i], K(i, j), 1e-5 * K.norm()) << i << "," << j;
  }
}

TEST(HybridController, SwitchingIsBumpless) {
  Probe p(70.0, 0.0);
  auto run = [&](double ff_tc, double& jump_engage, double& jump_disengage, double& typical) {
    HybridOptions o;
    o.feed_forward_time_constant = ff_tc;
    HybridController hc(p.robot, o);
    hc.reset(p.psi);
    Vec6 w_ref = Vec6::Zero();
    w_ref[0] = -0.15;
    Vec6 t = Vec6::Zero();
    t[1] = 0.002;  // slide along y
    VecX q_prev = hc.joint_command(VecX());
    typical = 0.0;
    jump_engage = jump_disengage = 0.0;
    for (int k = 0; k < 300; ++k) {
      if (k == 100) hc.engage(point_contact(Vec3::UnitX()));
      if (k == 200) hc.disengage();
      // Before engaging, the sensed force is what the environment holds; afterwards the PI acts.
      Vec6 w_s = Vec6::Zero();
      w_s[0] = -0.05;
      const VecX& q = hc.update(t, w_ref, w_s, 0.005, VecX());
      const double dq = (q - q_prev).cwiseAbs().maxCoeff();
      if (k < 100) typical = std::max(typical, dq);
      if (k == 100) jump_engage = dq;
      if (k == 200) jump_disengage = dq;
      q_prev = q;
      // Psi never jumps: one tick moves it by at most dt * psi_dot_max.
      EXPECT_TRUE(hc.psi().allFinite());
    }
  };
  // Bumpless: at the switching tick q_des moves no more than the actuators may in one tick.
  const double bound = HybridOptions{}.limits.q_dot_max * 0.005;
  double je, jd, typ;
  run(0.05, je, jd, typ);
  EXPECT_GT(typ, 0.0);
  EXPECT_LT(je, bound) << "engage";
  EXPECT_LT(jd, bound) << "disengage";
  // Without the ramp the feed-forward of V.11 steps q: the test would see it.
  double je0, jd0, typ0;
  run(0.0, je0, jd0, typ0);
  EXPECT_GT(je0, 2.0 * bound);
  EXPECT_GT(jd0, 2.0 * bound);
}

TEST(HybridController, EngageStartsTheIntegratorAtZero) {
  Probe p(70.0, 0.0);
  HybridController hc(p.robot, HybridOptions{});
  hc.reset(p.psi);
  hc.engage(point_contact(Vec3::UnitX()));
  Vec6 w_ref = Vec6::Zero();
  w_ref[0] = -0.1;
  for (int k = 0; k < 50; ++k) hc.update(Vec6::Zero(), w_ref, Vec6::Zero(), 0.005, VecX());
  EXPECT_GT(std::abs(hc.state().integral[0]), 0.0);
  hc.disengage();
  hc.engage(point_contact(Vec3::UnitX()));
  EXPECT_EQ(hc.state().integral.norm(), 0.0);
}

TEST(HybridController, RejectsNonFiniteInputAndHolds) {
  Probe p;
  HybridController hc(p.robot, HybridOptions{});
  hc.reset(p.psi);
  const VecX q0 = hc.joint_command(VecX());
  Vec6 bad = Vec6::Zero();
  bad[2] = std::nan("");
  hc.update(Vec6::Zero(), Vec6::Zero(), bad, 0.005, VecX());
  EXPECT_TRUE(hc.rate_status() & kRateRejected);
  EXPECT_EQ((hc.q_des() - q0).norm(), 0.0);
  EXPECT_THROW(hc.reset(VecX::Zero(2)), InputError);
  HybridOptions o;
  o.kp_force = -1.0;
  EXPECT_THROW(HybridController(p.robot, o), InputError);
  o = HybridOptions{};
  o.rigid_stiffness = 0.0;
  EXPECT_THROW(HybridController(p.robot, o), InputError);
}

TEST(HybridController, FeedForwardIsTheStaticsOfV11) {
  // With the feed-forward settled, q_des = q(Psi) + K_a^-1 tau(Psi, Omega_f w_ref) + preload.
  Probe p(60.0, 0.0);
  HybridOptions o;
  o.kp_force = 0.0;
  o.ki_force = 0.0;
  o.feed_forward_time_constant = 0.0;
  HybridController hc(p.robot, o);
  hc.reset(p.psi);
  hc.engage(point_contact(Vec3::UnitX()));
  Vec6 w_ref = Vec6::Zero();
  w_ref << -0.1, 0.3, 0.0, 0.0, 0.0, 0.0;  // the y part is not in the wrench space
  hc.update(Vec6::Zero(), w_ref, w_ref, 0.005, VecX());
  statics::StaticsWorkspace sws(p.robot);
  Vec6 wf = Vec6::Zero();
  wf[0] = -0.1;
  const VecX eps = statics::compensation(p.robot, sws, hc.psi(), wf, VecX(), o.compensation_options);
  kinematics::Workspace ws(p.robot);
  const VecX q = kinematics::inverse_position(p.robot, ws, hc.psi()) + eps;
  EXPECT_LT((hc.q_des() - q).norm(), 1e-12);
}

TEST(HybridController, TickAllocatesNothing) {
  Probe p(60.0, 5.0);
  HybridController hc(p.robot, HybridOptions{});
  hc.reset(p.psi);
  hc.engage(point_contact(Vec3::UnitX()));
  IntrinsicWrenchSensor sensor(p.robot, IntrinsicSensingOptions{});
  statics::UncertaintyTable table(statics::UncertaintyGrid{}, 3, "seg1");
  IntrinsicWrenchSensor sensor_lut(p.robot, IntrinsicSensingOptions{}, {&table});
  const VecX tau = VecX::Constant(p.robot.num_q(), -0.3);
  const statics::ContactPrior prior = contact_prior(hc.contact());
  Vec6 w_ref = Vec6::Zero();
  w_ref[0] = -0.1;
  Vec6 t = Vec6::Zero();
  t[1] = 1e-3;
  hc.update(t, w_ref, Vec6::Zero(), 0.005, VecX());  // warm
  sensor_lut.update(hc.psi(), hc.state().psi_dot, tau, prior);
  testing::AllocationScope scope;
  for (int k = 0; k < 20; ++k) {
    const Vec6& w = sensor_lut.update(hc.psi(), hc.state().psi_dot, tau, prior);
    hc.update(t, w_ref, w, 0.005, sensor_lut.lambda());
    sensor.update(hc.psi(), hc.state().psi_dot, tau, prior);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(IntrinsicWrenchSensor, KeepsTheDirectionOfMotionWhenStopped) {
  Probe p(60.0, 0.0);
  statics::UncertaintyTable table(statics::UncertaintyGrid{}, 3, "seg1");
  VecX bend = VecX::Constant(3, 0.2), straighten = VecX::Constant(3, -0.2);
  for (int i = 0; i < table.grid().theta_nodes(); ++i) {
    for (int j = 0; j < table.grid().delta_nodes(); ++j) {
      table.set_node(statics::MotionDirection::kBending, i, j, bend);
      table.set_node(statics::MotionDirection::kStraightening, i, j, straighten);
    }
  }
  IntrinsicWrenchSensor s(p.robot, IntrinsicSensingOptions{}, {&table});
  const VecX tau = VecX::Constant(4, -0.5);
  VecX rate = VecX::Zero(3);
  rate[1] = -0.1;  // bending
  s.update(p.psi, rate, tau, statics::ContactPrior{});
  EXPECT_NEAR(s.lambda()[1], 0.2, 1e-12);
  rate.setZero();  // stopped: still the bending table
  s.update(p.psi, rate, tau, statics::ContactPrior{});
  EXPECT_EQ(s.direction(0), statics::MotionDirection::kBending);
  EXPECT_NEAR(s.lambda()[1], 0.2, 1e-12);
  rate[1] = 0.1;
  s.update(p.psi, rate, tau, statics::ContactPrior{});
  EXPECT_NEAR(s.lambda()[1], -0.2, 1e-12);
  statics::UncertaintyTable wrong(statics::UncertaintyGrid{}, 2, "seg1");
  EXPECT_THROW(IntrinsicWrenchSensor(p.robot, IntrinsicSensingOptions{}, {&wrong}), InputError);
}

TEST(IntrinsicWrenchSensor, RecoversAModelTipForceWithThePointPrior) {
  // Load cells that read exactly the model's tau for a tip force: the estimate returns it.
  Probe p(50.0, 0.0);
  statics::StaticsWorkspace sws(p.robot);
  Vec6 w = Vec6::Zero();
  w[0] = -0.12;
  const VecX tau = statics::actuation_forces(p.robot, sws, p.psi, w);
  IntrinsicWrenchSensor s(p.robot, IntrinsicSensingOptions{});
  const Vec6& est = s.update(p.psi, VecX::Zero(3), tau, contact_prior(point_contact(Vec3::UnitX())));
  EXPECT_NEAR(est[0], -0.12, 1e-6);
  EXPECT_LT(est.tail<5>().norm(), 1e-6);
}

TEST(IntrinsicWrenchSensor, ForceCalibrationAppliesTheAffineMap) {
  Probe p(50.0, 0.0);
  statics::StaticsWorkspace sws(p.robot);
  Vec6 w = Vec6::Zero();
  w[0] = -0.12;
  const VecX tau = statics::actuation_forces(p.robot, sws, p.psi, w);
  statics::UncertaintyTable cal(statics::UncertaintyGrid{}, 12, "seg1");
  Eigen::Matrix<double, 12, 1> v;
  v << 2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0, 0.01, 0.0, -0.02;  // f = 2 f_est + c0
  for (int d = 0; d < 2; ++d) {
    for (int i = 0; i < cal.grid().theta_nodes(); ++i) {
      for (int j = 0; j < cal.grid().delta_nodes(); ++j) cal.set_node(static_cast<statics::MotionDirection>(d), i, j, v);
    }
  }
  IntrinsicWrenchSensor s(p.robot, IntrinsicSensingOptions{});
  s.set_force_calibration(&cal);
  const Vec6 est = s.update(p.psi, VecX::Zero(3), tau, contact_prior(point_contact(Vec3::UnitX())));
  EXPECT_NEAR(est[0], 2.0 * -0.12 + 0.01, 1e-6);
  EXPECT_NEAR(est[2], -0.02, 1e-6);
  EXPECT_NEAR(s.raw()[0], -0.12, 1e-6);
  statics::UncertaintyTable wrong(statics::UncertaintyGrid{}, 3, "seg1");
  EXPECT_THROW(s.set_force_calibration(&wrong), InputError);
  const VecX rate = VecX::Zero(3);
  const statics::ContactPrior prior = contact_prior(point_contact(Vec3::UnitX()));
  testing::AllocationScope scope;
  s.update(p.psi, rate, tau, prior);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace tendril::control

namespace tendril::control {
namespace {

// Load cells behind capstan friction: tau_sensed = e^{s kappa} (tau_robot + preload) per line,
// the two direction tables recorded the same way in free space. The additive table (V.14)
// leaves the load increment scaled by e^{s kappa}; with the friction the tip force comes back.
TEST(IntrinsicWrenchSensor, CapstanFrictionTakesTheLoadIncrementBackToTheRobotSide) {
  Probe p(50.0, 0.0);
  statics::StaticsWorkspace sws(p.robot);
  const double c0 = 0.08, c1 = 0.1, preload = 0.4;
  // The actuator drives a line (+) when its force does positive work on it (bending: theta_dot < 0,
  // -tau dq/dtheta > 0), the robot (-) otherwise; at theta = 50 deg every line is driven in bending.
  auto s_bend_at = [&](int k, const VecX& tau) {
    return -(tau[k] + preload) * sws.J_joint_scaled(1 + k, 1) > 0.0 ? 1.0 : -1.0;
  };
  statics::UncertaintyTable table(statics::UncertaintyGrid{}, 3, "seg1");
  VecX psi = p.psi;
  for (int i = 0; i < table.grid().theta_nodes(); ++i) {
    for (int j = 0; j < table.grid().delta_nodes(); ++j) {
      psi[1] = table.node_theta(i);
      psi[2] = table.node_delta(j);
      const VecX tau = statics::actuation_forces(p.robot, sws, psi, Vec6::Zero()).segment(1, 3);
      const double kappa = c0 + c1 * std::abs(model::kTheta0 - psi[1]);
      for (int d = 0; d < 2; ++d) {
        Eigen::Vector3d dev;
        for (int k = 0; k < 3; ++k) {
          const double s = d == 0 ? s_bend_at(k, tau) : -s_bend_at(k, tau);
          dev[k] = std::exp(s * kappa) * (tau[k] + preload) - tau[k];
        }
        table.set_node(static_cast<statics::MotionDirection>(d), i, j, dev);
      }
    }
  }
  // At a node (theta = 50 deg, delta = 0) the tables are exact; the sensed forces under a tip force.
  Vec6 w = Vec6::Zero();
  w[0] = -0.12;
  const VecX tau_free = statics::actuation_forces(p.robot, sws, p.psi, Vec6::Zero()).segment(1, 3);
  double s_bend[3];
  for (int k = 0; k < 3; ++k) s_bend[k] = s_bend_at(k, tau_free);
  EXPECT_EQ(s_bend[0] + s_bend[1] + s_bend[2], 3.0);
  VecX tau = statics::actuation_forces(p.robot, sws, p.psi, w);
  const double kappa = c0 + c1 * 40.0 * kDeg;
  for (int k = 0; k < 3; ++k) tau[1 + k] = std::exp(s_bend[k] * kappa) * (tau[1 + k] + preload);
  const statics::ContactPrior prior = contact_prior(point_contact(Vec3::UnitX()));
  const VecX rate = VecX::Zero(3);
  IntrinsicWrenchSensor additive(p.robot, IntrinsicSensingOptions{}, {&table});
  const double f_additive = additive.update(p.psi, rate, tau, prior)[0];
  EXPECT_GT(std::abs(f_additive + 0.12), 0.005) << "the additive table should leave the friction in";
  IntrinsicWrenchSensor sensor(p.robot, IntrinsicSensingOptions{}, {&table});
  statics::CapstanFriction f;
  f.identified = true;
  f.c0 = c0;
  f.c1 = c1;
  sensor.set_capstan_friction({f});
  const Vec6 est = sensor.update(p.psi, rate, tau, prior);
  EXPECT_NEAR(est[0], -0.12, 1e-6);
  EXPECT_LT(est.segment<2>(1).norm(), 1e-6);
  EXPECT_EQ(sensor.direction(0), statics::MotionDirection::kBending);
  // The friction identified from these tables is the one they were made with.
  const statics::CapstanFriction id = statics::identify_capstan_friction(p.robot, 1, table, p.psi);
  EXPECT_NEAR(id.c0, c0, 1e-6);
  EXPECT_NEAR(id.c1, c1, 1e-6);
  // An unidentified friction leaves the table additive; a wrong count is rejected.
  IntrinsicWrenchSensor plain(p.robot, IntrinsicSensingOptions{}, {&table});
  plain.set_capstan_friction({statics::CapstanFriction{}});
  EXPECT_NEAR(plain.update(p.psi, rate, tau, prior)[0], f_additive, 1e-12);
  EXPECT_THROW(sensor.set_capstan_friction({f, f}), InputError);
  testing::AllocationScope scope;
  sensor.update(p.psi, rate, tau, prior);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace tendril::control
