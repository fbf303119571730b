// Validation of the plant's quasi-static mechanics (plant-model.md §4.4) against the
// constant-curvature kinematics, an independent planar elastica, and physical invariants.

#include "tendril/sim/statics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "test_robots.hpp"

namespace tendril::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double continuum_length(const model::Robot& robot) {
  double L = 0.0;
  for (int s : robot.segment_stages()) L += robot.stage(s).segment.length;
  return L;
}

VecX random_psi(const model::Robot& robot, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  VecX psi = robot.psi_home();
  for (int i = 0; i < robot.num_psi(); ++i) {
    double lo = robot.psi_min()[i], hi = robot.psi_max()[i];
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -kPi;
      hi = kPi;
    }
    psi[i] = lo + (hi - lo) * u01(rng);
  }
  return psi;
}

// Bend angle and plane (theta, delta) of a segment from its base and end frames.
Vec2 fit_segment(const Pose& X_base, const Pose& X_end) {
  const Vec3 z = X_base.R.transpose() * X_end.R.col(2);
  const double beta = std::atan2(z.head<2>().norm(), z.z());
  const double delta = std::atan2(-z.y(), z.x());
  return Vec2(model::kTheta0 - beta, delta);
}

const Pose& base_of(const model::Robot& robot, const StaticsResult& r, int stage) {
  return stage == 0 ? robot.X_WB() : r.X_stage[static_cast<size_t>(stage - 1)];
}

std::vector<std::string> preset_names() { return model::builtin_robot_names(); }

TEST(PlantStatics, StraightWithZeroActuationAndNoLoad) {
  const model::Robot robot = testing::three_segment_robot();
  StaticsSolver solver(robot);
  StaticsInput in = solver.make_input();
  const StaticsResult& r = solver.solve_cold(in);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR((r.tip.p - Vec3(0, 0, continuum_length(robot))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((r.tip.R - Mat3::Identity()).norm(), 0.0, 1e-12);
  EXPECT_LT(r.backbone_tension.cwiseAbs().maxCoeff(), 1e-9);
}

// Ideal plant (no line effects, stiff backbones), no load: the shape is the CC arc chain the
// controllers assume, for random Psi of every preset (§4.4 items 1-2). A passive segment is
// not commanded: its configuration is the plant's own equilibrium (found by fixed point).
TEST(PlantStatics, IdealUnloadedMatchesConstantCurvatureOnEveryPreset) {
  std::vector<model::Robot> robots;
  for (const std::string& name : preset_names()) robots.push_back(model::builtin_robot(name));
  robots.push_back(testing::three_segment_robot());
  std::mt19937_64 rng(7);
  for (const model::Robot& robot : robots) {
    kinematics::Workspace ws(robot);
    StaticsSolver solver(robot, StaticsOptions::ideal());
    StaticsInput in = solver.make_input();
    const double L = continuum_length(robot);
    double worst = 0.0;
    for (int trial = 0; trial < 8; ++trial) {
      VecX psi = random_psi(robot, rng);
      for (int fixed_point = 0; fixed_point < 30; ++fixed_point) {
        in.q = kinematics::inverse_position(robot, ws, psi);
        const StaticsResult& r = solver.solve(in);
        ASSERT_TRUE(r.converged) << robot.name() << " trial " << trial;
        bool moved = false;
        for (int s : robot.segment_stages()) {
          if (!robot.stage(s).segment.passive) continue;
          const Vec2 fit = fit_segment(base_of(robot, r, s), r.X_stage[static_cast<size_t>(s)]);
          const int o = robot.stage(s).psi_offset;
          if (std::abs(fit[0] - psi[o]) > 1e-10) moved = true;
          psi[o] = fit[0];
          psi[o + 1] = fit[1];
        }
        if (!moved) break;
      }
      const StaticsResult& r = solver.solve(in);
      const Pose& tip = kinematics::forward_kinematics(robot, ws, psi);
      const double err = (r.tip.p - tip.p).norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.005 * L) << robot.name() << " trial " << trial;
      EXPECT_LE(r.residual, 1e-9);
    }
    RecordProperty(robot.name() + "_worst_tip_error_m", std::to_string(worst));
  }
}

// Independent reference: planar elastica theta'' = -(F x t)/EI(s) by shooting on m(0).
struct Elastica {
  Vec3 tip = Vec3::Zero();
  double tip_angle = 0.0;
};

Elastica planar_elastica(const std::vector<double>& seg_L, const std::vector<double>& seg_EI,
                         double Fx, double Fz) {
  auto shoot = [&](double m0, Elastica* out) {
    double x = 0.0, z = 0.0, th = 0.0, m = m0;
    for (size_t k = 0; k < seg_L.size(); ++k) {
      const int n = 4000;
      const double h = seg_L[k] / n, EI = seg_EI[k];
      auto f = [&](double th_, double m_, double* d) {
        d[0] = std::sin(th_);
        d[1] = std::cos(th_);
        d[2] = m_ / EI;
        d[3] = -(std::cos(th_) * Fx - std::sin(th_) * Fz);
      };
      for (int j = 0; j < n; ++j) {
        double k1[4], k2[4], k3[4], k4[4];
        f(th, m, k1);
        f(th + 0.5 * h * k1[2], m + 0.5 * h * k1[3], k2);
        f(th + 0.5 * h * k2[2], m + 0.5 * h * k2[3], k3);
        f(th + h * k3[2], m + h * k3[3], k4);
        x += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
        z += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
        th += h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]);
        m += h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]);
      }
    }
    if (out) {
      out->tip = Vec3(x, 0.0, z);
      out->tip_angle = th;
    }
    return m;  // tip moment, zero at the solution
  };
  // Continuation in the load with secant iterations on m(0).
  double m0 = 0.0;
  double L = 0.0;
  for (double l : seg_L) L += l;
  m0 = Fx * L;  // linear guess
  double a = m0, fa = shoot(a, nullptr);
  double b = 0.9 * m0, fb = shoot(b, nullptr);
  for (int it = 0; it < 100 && std::abs(fb) > 1e-14; ++it) {
    const double c = b - fb * (b - a) / (fb - fa);
    a = b;
    fa = fb;
    b = c;
    fb = shoot(b, nullptr);
  }
  Elastica e;
  shoot(b, &e);
  return e;
}

double summed_EI(const model::Robot& robot, int stage) {
  const model::SegmentParams& sp = robot.stage(stage).segment;
  double EI = sp.primary.E * sp.primary.second_moment();
  for (const model::Backbone& bb : robot.backbones()) {
    if (bb.local_index < 0) continue;
    for (int t : bb.through) {
      if (t == stage) {
        const model::Tube& tube = robot.stage(bb.stage).segment.secondary;
        EI += tube.E * tube.second_moment();
      }
    }
  }
  return EI;
}

TEST(PlantStatics, ZeroForceBackbonesFollowPlanarElasticaFromSmallToLargeDeflection) {
  for (const model::Robot& robot : {testing::one_segment_robot(), testing::three_segment_robot()}) {
    StaticsSolver solver(robot);
    StaticsInput in = solver.make_input();
    std::fill(in.mode.begin(), in.mode.end(), ActuatorMode::kForce);
    std::vector<double> Ls, EIs;
    for (int s : robot.segment_stages()) {
      Ls.push_back(robot.stage(s).segment.length);
      EIs.push_back(summed_EI(robot, s));
    }
    const double L = continuum_length(robot);
    // Load scale: F_ref L^2 / EI_1 = 1 gives a tip angle of about 30 deg for one segment.
    const double F_ref = EIs[0] / (L * L);
    double largest_angle = 0.0;
    for (double load : {0.05, 0.3, 1.0, 2.0, 4.0}) {
      in.tip_wrench_W.setZero();
      in.tip_wrench_W[0] = load * F_ref;
      const StaticsResult& r = solver.solve(in);
      ASSERT_TRUE(r.converged) << robot.name() << " load " << load;
      const Elastica e = planar_elastica(Ls, EIs, load * F_ref, 0.0);
      EXPECT_LT((r.tip.p - e.tip).norm(), 0.01 * L) << robot.name() << " load " << load;
      const double angle = std::atan2(r.tip.R(0, 2), r.tip.R(2, 2));
      EXPECT_NEAR(angle, e.tip_angle, 0.01) << robot.name() << " load " << load;
      largest_angle = std::max(largest_angle, angle);
      EXPECT_LT(r.backbone_tension.cwiseAbs().maxCoeff(), 1e-9);
    }
    EXPECT_GE(largest_angle, kPi / 3.0) << robot.name();
  }
}

// Coupling (§4.4 item 4, §4.6): segment 1 bent with segment 2's actuators held at zero: the
// path length of segment 2's backbones through segment 1 makes segment 2 bend back, as
// predicted by the controllers' q(Psi).
TEST(PlantStatics, BendingSegmentOneWithSegmentTwoHeldBendsSegmentTwoTheOtherWay) {
  const model::Robot robot = testing::two_segment_robot();
  kinematics::Workspace ws(robot);
  for (bool ideal : {true, false}) {
    StaticsSolver solver(robot, ideal ? StaticsOptions::ideal() : StaticsOptions{});
    StaticsInput in = solver.make_input();
    VecX psi = robot.psi_home();
    psi[0] = model::kTheta0 - 0.5;  // segment 1 bent by 0.5 rad
    psi[1] = 0.3;
    in.q = kinematics::inverse_position(robot, ws, psi);
    in.q.segment(3, 3).setZero();  // segment 2's actuators held at their straight lengths
    const StaticsResult& r = solver.solve(in);
    ASSERT_TRUE(r.converged);
    const Vec2 s1 = fit_segment(robot.X_WB(), r.X_stage[0]);
    const Vec2 s2 = fit_segment(r.X_stage[0], r.X_stage[1]);
    const double beta1 = model::kTheta0 - s1[0], beta2 = model::kTheta0 - s2[0];
    // Bending directions of the two segments are opposite.
    const Vec2 d1(std::cos(s1[1]), -std::sin(s1[1])), d2(std::cos(s2[1]), -std::sin(s2[1]));
    EXPECT_LT(d1.dot(d2), -0.99) << "ideal " << ideal;
    EXPECT_GT(beta2, 0.8 * beta1) << "ideal " << ideal;
    // q(Psi) of the plant's configuration predicts the held lengths of segment 2.
    VecX psi_fit(4);
    psi_fit << s1[0], s1[1], s2[0], s2[1];
    const VecX q_pred = kinematics::inverse_position(robot, ws, psi_fit);
    const double q_scale = in.q.head(3).cwiseAbs().maxCoeff();
    const double tol = ideal ? 0.01 : 0.1;
    EXPECT_LT(q_pred.segment(3, 3).cwiseAbs().maxCoeff(), tol * q_scale) << "ideal " << ideal;
  }
}

TEST(PlantStatics, SectionForceIsConstantAlongTheBodyAndEqualsTheTipForce) {
  const model::Robot robot = testing::three_segment_robot();
  StaticsSolver solver(robot);
  StaticsInput in = solver.make_input();
  in.q << -0.002, 0.001, 0.001, 0.0005, -0.001, 0.0005, -0.001, 0.0, 0.001;
  in.tip_wrench_W << 0.2, -0.1, 0.05, 0.0, 0.001, 0.0;
  const StaticsResult& r = solver.solve(in);
  ASSERT_TRUE(r.converged);
  std::vector<Vec3> section;
  solver.section_forces(section);
  // Exact in the ODE; the RK4 truncation of v times K_se (~1e4 N) leaves ~1e-8 N.
  for (const Vec3& n : section) EXPECT_LT((n - in.tip_wrench_W.head<3>()).norm(), 1e-6);
}

TEST(PlantStatics, ResidualsBelowOneNanoInScaledUnitsAndReproducedByTheResidualFunction) {
  const model::Robot robot = testing::three_segment_robot();
  StaticsOptions opt;  // friction memory advances after a solve; without it x stays a root
  opt.line_friction = opt.disk_friction = false;
  StaticsSolver solver(robot, opt);
  StaticsInput in = solver.make_input();
  in.q << -0.003, 0.0015, 0.0015, 0.001, -0.002, 0.001, 0.0, 0.0, 0.0;
  in.tip_wrench_W[1] = 0.3;
  const StaticsResult& r = solver.solve(in);
  ASSERT_TRUE(r.converged);
  EXPECT_LE(r.residual, 1e-9);
  VecX res(solver.num_unknowns());
  solver.residual(in, solver.state().x.head(solver.num_unknowns()), res);
  EXPECT_LE(res.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PlantStatics, SameInputsGiveBitIdenticalResults) {
  const model::Robot robot = testing::three_segment_robot();
  auto run = [&]() {
    StaticsSolver solver(robot);
    StaticsInput in = solver.make_input();
    std::vector<double> out;
    for (int k = 0; k < 20; ++k) {
      in.q[0] = -0.0002 * k;
      in.q[4] = 0.0001 * k;
      const StaticsResult& r = solver.solve(in);
      for (int i = 0; i < 3; ++i) out.push_back(r.tip.p[i]);
      for (Eigen::Index i = 0; i < r.actuator_force.size(); ++i) out.push_back(r.actuator_force[i]);
    }
    return out;
  };
  const std::vector<double> a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(PlantStatics, TipConvergedInTheNumberOfSteps) {
  const model::Robot robot = testing::three_segment_robot();
  StaticsOptions coarse, fine;
  fine.steps_per_segment = 64;
  StaticsSolver a(robot, coarse), b(robot, fine);
  StaticsInput in = a.make_input();
  in.q << -0.003, 0.0015, 0.0015, 0.001, -0.002, 0.001, 0.0, 0.0, 0.0;
  in.tip_wrench_W[0] = 0.2;
  const Vec3 pa = a.solve(in).tip.p, pb = b.solve(in).tip.p;
  EXPECT_LT((pa - pb).norm(), 1e-6);
}

// Friction (§4.4 item 7): a back-and-forth sweep of one actuator. The load cell's force on
// the two branches at the same position differs by the capstan factor e^{2 mu phi}; the loop
// has zero width at mu = 0 and widens with mu.
double hysteresis_width(double mu, double* ratio) {
  model::Robot base = testing::one_segment_robot();
  model::RobotDescription d = base.description();
  d.stages[0].segment.line.mu = mu;
  d.stages[0].segment.line.wrap_angle = 1.5;
  d.stages[0].segment.line.backlash = 0.0;
  const model::Robot robot(d);
  StaticsOptions opt;
  opt.disk_friction = false;
  StaticsSolver solver(robot, opt);
  StaticsInput in = solver.make_input();
  const int n = 40;
  const double amp = 0.0006;
  std::vector<double> down(n + 1), up(n + 1);
  for (int k = 0; k <= n; ++k) {  // pull
    in.q[0] = -amp * k / n;
    down[static_cast<size_t>(k)] = solver.solve(in).actuator_force[0];
    EXPECT_TRUE(solver.result().converged);
  }
  for (int k = n; k >= 0; --k) {  // release
    in.q[0] = -amp * k / n;
    up[static_cast<size_t>(k)] = solver.solve(in).actuator_force[0];
    EXPECT_TRUE(solver.result().converged);
  }
  double width = 0.0;
  for (int k = 0; k <= n; ++k) width = std::max(width, std::abs(down[static_cast<size_t>(k)] - up[static_cast<size_t>(k)]));
  // Ratio on the sliding parts (pulling branch near the end, releasing branch once it slides).
  if (ratio) *ratio = down[static_cast<size_t>(n / 2)] / up[static_cast<size_t>(n / 2)];
  return width;
}

TEST(PlantStatics, FrictionHysteresisWidthIsZeroWithoutFrictionAndGrowsWithMu) {
  double ratio0 = 0.0;
  const double w0 = hysteresis_width(0.0, &ratio0);
  const double w1 = hysteresis_width(0.05, nullptr);
  double ratio2 = 0.0;
  const double w2 = hysteresis_width(0.1, &ratio2);
  const double w3 = hysteresis_width(0.2, nullptr);
  EXPECT_LT(w0, 1e-6);  // the solver tolerance (1e-12 m) times the line stiffness
  EXPECT_GT(w1, 1e-3);
  EXPECT_GT(w2, 1.5 * w1);
  EXPECT_GT(w3, 1.5 * w2);
  EXPECT_NEAR(ratio0, 1.0, 1e-9);
  // Both branches slide at mid-sweep: tau_pull / tau_release = e^{2 mu phi}.
  EXPECT_NEAR(ratio2, std::exp(2.0 * 0.1 * 1.5), 0.02);
}

TEST(PlantStatics, BadInputThrowsInputErrorAndOptionsAreValidated) {
  const model::Robot robot = testing::three_segment_robot();
  StaticsOptions bad;
  bad.steps_per_segment = 0;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("steps_per_segment"), std::string::npos);
  EXPECT_THROW(StaticsSolver(robot, bad), InputError);
  StaticsSolver solver(robot);
  StaticsInput in = solver.make_input();
  in.q[2] = std::nan("");
  EXPECT_THROW(solver.solve(in), InputError);
  in.q = VecX::Zero(3);
  EXPECT_THROW(solver.solve(in), InputError);
}

}  // namespace
}  // namespace tendril::sim
