// Uncertainty look-up table (V.14): interpolation, building from samples, files.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "statics_test_util.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/uncertainty_table.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::test {
namespace {

using statics::MotionDirection;
using statics::UncertaintyGrid;
using statics::UncertaintyTable;

// A bilinear function of (theta, delta) per value; bilinear interpolation reproduces it.
Eigen::Vector3d bilinear(double theta, double delta) {
  return Eigen::Vector3d(0.1 + 0.3 * theta - 0.2 * delta + 0.5 * theta * delta,
                         -0.4 + 0.1 * theta + 0.7 * theta * delta, 2.0 * delta);
}

double node_theta(const UncertaintyGrid& g, int i) {
  return g.theta_min + (g.theta_max - g.theta_min) * i / g.theta_cells;
}
double node_delta(const UncertaintyGrid& g, int j) {
  return g.delta_min + (g.delta_max - g.delta_min) * j / g.delta_cells;
}

UncertaintyTable filled_table() {
  UncertaintyGrid g;
  UncertaintyTable t(g, 3, "seg1");
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      const Eigen::Vector3d v = bilinear(node_theta(g, i), node_delta(g, j));
      t.set_node(MotionDirection::kBending, i, j, v);
      t.set_node(MotionDirection::kStraightening, i, j, -v);
    }
  }
  return t;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("tendril_statics_" + name)).string();
}

TEST(UncertaintyTable, DefaultGridIsTheReferenceFiveDegreeGrid) {
  const UncertaintyGrid g;
  EXPECT_EQ(g.delta_cells, 36);
  EXPECT_EQ(g.theta_cells, 18);
  EXPECT_NEAR((g.delta_max - g.delta_min) / g.delta_cells, 5.0 * kPi / 180.0, 1e-15);
  EXPECT_NEAR((g.theta_max - g.theta_min) / g.theta_cells, 5.0 * kPi / 180.0, 1e-15);
}

TEST(UncertaintyTable, ExactAtNodesAndBilinearBetween) {
  const UncertaintyTable t = filled_table();
  const UncertaintyGrid& g = t.grid();
  Eigen::VectorXd out(3);
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      t.lookup(MotionDirection::kBending, node_theta(g, i), node_delta(g, j), out);
      EXPECT_LE((out - t.node(MotionDirection::kBending, i, j)).norm(), 1e-15);
    }
  }
  std::mt19937_64 rng(101);
  std::uniform_real_distribution<double> ut(g.theta_min, g.theta_max), ud(g.delta_min, g.delta_max);
  for (int c = 0; c < 1000; ++c) {
    const double th = ut(rng), de = ud(rng);
    t.lookup(MotionDirection::kBending, th, de, out);
    EXPECT_LE((out - bilinear(th, de)).norm(), 1e-12);
    t.lookup(MotionDirection::kStraightening, th, de, out);
    EXPECT_LE((out + bilinear(th, de)).norm(), 1e-12);  // one table per direction
  }
  // A non-bilinear node pattern: the cell centre is the mean of its four corners.
  UncertaintyTable s(g, 1);
  s.set_node(MotionDirection::kBending, 3, 4, VecX::Constant(1, 4.0));
  Eigen::VectorXd one(1);
  s.lookup(MotionDirection::kBending, 0.5 * (node_theta(g, 3) + node_theta(g, 4)),
           0.5 * (node_delta(g, 4) + node_delta(g, 5)), one);
  EXPECT_NEAR(one[0], 1.0, 1e-15);
  // Outside the grid: the edge value.
  t.lookup(MotionDirection::kBending, -1.0, 0.0, out);
  EXPECT_LE((out - bilinear(g.theta_min, 0.0)).norm(), 1e-12);
}

TEST(UncertaintyTable, RoundTripsThroughItsFile) {
  const UncertaintyTable t = filled_table();
  const std::string path = temp_path("roundtrip.json");
  t.save(path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(::getpid())));
  const UncertaintyTable r = UncertaintyTable::load(path);
  EXPECT_EQ(r.segment(), "seg1");
  EXPECT_EQ(r.num_values(), 3);
  for (MotionDirection d : {MotionDirection::kBending, MotionDirection::kStraightening}) {
    for (int i = 0; i < t.grid().theta_nodes(); ++i) {
      for (int j = 0; j < t.grid().delta_nodes(); ++j) {
        EXPECT_EQ(r.node(d, i, j), t.node(d, i, j));  // bit for bit
      }
    }
  }
  // Saving again replaces the file.
  UncertaintyTable z(t.grid(), 3, "seg1");
  z.save(path);
  EXPECT_EQ(UncertaintyTable::load(path).node(MotionDirection::kBending, 2, 2).norm(), 0.0);
  std::filesystem::remove(path);
}

TEST(UncertaintyTable, BuiltFromSamplesAtNodesReproducesThem) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const int stage = robot.stage_index("seg1");
  UncertaintyTable t(UncertaintyGrid{}, robot.stage(stage).q_count, "seg1");
  const UncertaintyGrid& g = t.grid();
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      VecX psi = robot.psi_home();
      psi[robot.stage(stage).psi_offset] = node_theta(g, i);
      psi[robot.stage(stage).psi_offset + 1] = node_delta(g, j);
      VecX dev = VecX::Zero(robot.num_q());
      dev.segment(robot.stage(stage).q_offset, 3) = bilinear(node_theta(g, i), node_delta(g, j));
      statics::add_robot_sample(robot, stage, t, psi, -0.1, dev);  // bending only
    }
  }
  EXPECT_EQ(t.finish_samples(), g.theta_nodes() * g.delta_nodes());  // straightening empty
  VecX psi = robot.psi_home();
  psi[robot.stage(stage).psi_offset] = 0.7;
  psi[robot.stage(stage).psi_offset + 1] = -0.3;
  VecX lambda = VecX::Constant(robot.num_q(), 9.0);
  testing::AllocationScope scope;
  statics::lookup_robot(robot, stage, t, psi, -1.0, lambda);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_LE((lambda.segment(robot.stage(stage).q_offset, 3) - bilinear(0.7, -0.3)).norm(), 1e-12);
  EXPECT_EQ(lambda[robot.psi_index("insertion")], 9.0);  // other actuators untouched
}

void expect_load_error(const std::string& text, const std::string& needle) {
  try {
    UncertaintyTable::parse(text, "table.json");
    ADD_FAILURE() << "no error for: " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("table.json: ", 0), 0u) << e.what();
  }
}

TEST(UncertaintyTable, BadFilesGiveClearErrors) {
  const std::string good = filled_table().to_json();
  EXPECT_NO_THROW(UncertaintyTable::parse(good, "table.json"));
  expect_load_error("{not json", "not valid JSON");
  expect_load_error("[]", "must be an object");
  expect_load_error(R"({"format": "other"})", "format");
  std::string s = good;
  s.replace(s.find("\"cells\":18"), 10, "\"cells\":17");
  expect_load_error(s, "tables.bending: must be an array of 18 theta rows");
  s = good;
  s.replace(s.find("\"values_per_node\":3"), 19, "\"values_per_node\":2");
  expect_load_error(s, "tables.bending[0][0]: must be an array of 2 numbers");
  s = good;
  s.replace(s.find("\"version\":1"), 11, "\"version\":7");
  expect_load_error(s, "version");
  s = good;
  s.erase(s.find("\"delta\":"), std::string("\"delta\":").size());
  expect_load_error(s, "not valid JSON");
  EXPECT_THROW(UncertaintyTable::load(temp_path("does_not_exist.json")), InputError);
  EXPECT_THROW(UncertaintyTable(UncertaintyGrid{}, 0), InputError);
  UncertaintyGrid bad;
  bad.theta_cells = 0;
  EXPECT_THROW(UncertaintyTable(bad, 3), InputError);
}

}  // namespace
}  // namespace tendril::test

namespace tendril::test {
namespace {

using statics::MotionDirection;
using statics::UncertaintyGrid;
using statics::UncertaintyTable;

// Capstan friction from the two direction tables: synthetic scan tables of probe1seg whose
// sensed forces are tau_d = e^{s_d kappa} (tau_model + preload), kappa = c0 + c1 |Theta|, with a
// line-dependent sliding pattern (s_s = -s_b). The identification recovers c0 and c1.
UncertaintyTable capstan_table(const model::Robot& robot, double c0, double c1, bool sample, bool partial) {
  UncertaintyGrid g;
  g.delta_min = -15.0 * M_PI / 180.0;
  g.delta_max = 15.0 * M_PI / 180.0;
  g.delta_cells = 6;
  UncertaintyTable t(g, 3, "seg1");
  statics::StaticsWorkspace sws(robot);
  VecX psi = robot.psi_home();
  const int seg = robot.stage_index("seg1");
  const int it = robot.stage(seg).psi_offset;
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      psi[it] = node_theta(g, i);
      psi[it + 1] = node_delta(g, j);
      const VecX tau = statics::actuation_forces(robot, sws, psi, Vec6::Zero()).segment(1, 3);
      const double kappa = c0 + c1 * std::abs(M_PI / 2 - psi[it]);
      for (int d = 0; d < 2; ++d) {
        if (partial && d == 0 && i % 3 == 0) continue;  // unsampled nodes keep a zero deviation
        Eigen::Vector3d dev;
        for (int k = 0; k < 3; ++k) {
          // The actuator drives a line (+) when its force does positive work on it: bending is
          // theta_dot < 0, so -tau dq/dtheta > 0; the robot drives it (-) the other way.
          const double s_bend = -(tau[k] + 0.4) * sws.J_joint_scaled(1 + k, it) > 0.0 ? 1.0 : -1.0;
          const double s = d == 0 ? s_bend : -s_bend;
          dev[k] = std::exp(s * kappa) * (tau[k] + 0.4) - tau[k];
        }
        if (sample) {
          t.add_sample(static_cast<MotionDirection>(d), psi[it], psi[it + 1], dev);
        } else {
          t.set_node(static_cast<MotionDirection>(d), i, j, dev);
        }
      }
    }
  }
  if (sample) t.finish_samples();
  return t;
}

TEST(CapstanFriction, IdentifiedFromTheTwoDirectionTables) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const int seg = robot.stage_index("seg1");
  for (const bool sample : {false, true}) {
    const UncertaintyTable t = capstan_table(robot, 0.08, 0.1, sample, false);
    const statics::CapstanFriction f = statics::identify_capstan_friction(robot, seg, t);
    EXPECT_TRUE(f.identified);
    EXPECT_NEAR(f.c0, 0.08, 1e-6) << "sampled " << sample;
    EXPECT_NEAR(f.c1, 0.1, 1e-6);
    EXPECT_LT(f.rms, 1e-6);
    EXPECT_GT(f.nodes, 100);
    EXPECT_NEAR(f.exponent(40.0 * M_PI / 180.0), 0.08 + 0.1 * 50.0 * M_PI / 180.0, 1e-6);
  }
  // Nodes a direction never sampled (zero deviation) are left out of the fit; counted in,
  // they would pull the friction toward zero.
  const UncertaintyTable partial = capstan_table(robot, 0.08, 0.1, true, true);
  const statics::CapstanFriction f = statics::identify_capstan_friction(robot, seg, partial);
  EXPECT_NEAR(f.c0, 0.08, 1e-6);
  EXPECT_NEAR(f.c1, 0.1, 1e-6);
  // No friction: the two tables agree.
  const statics::CapstanFriction none =
      statics::identify_capstan_friction(robot, seg, capstan_table(robot, 0.0, 0.0, false, false));
  EXPECT_NEAR(none.c0, 0.0, 1e-9);
  EXPECT_NEAR(none.c1, 0.0, 1e-9);
}

// The scan's two sweeps do not reach the commanded configuration: the lines' compliance and
// backlash leave each direction lagging its own way, and the lines' internal load differs
// between the directions. Both are separated from the friction when the scan's tracked
// configuration is given; without it the lag is read as friction.
TEST(CapstanFriction, ConfigurationLagAndInternalLoadAreSeparatedFromTheFriction) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const int seg = robot.stage_index("seg1");
  const int it = robot.stage(seg).psi_offset;
  const double c0 = 0.08, c1 = 0.1, deg = M_PI / 180.0;
  const double lag[2] = {1.3 * deg, -2.0 * deg}, internal[2] = {0.4, 0.5};  // bending, straightening
  UncertaintyGrid g;
  g.delta_min = -15.0 * deg;
  g.delta_max = 15.0 * deg;
  g.delta_cells = 6;
  UncertaintyTable t(g, 3, "seg1"), conf(g, 2, "seg1");
  statics::StaticsWorkspace sws(robot);
  VecX psi = robot.psi_home();
  for (int i = 0; i < g.theta_nodes(); ++i) {
    for (int j = 0; j < g.delta_nodes(); ++j) {
      psi[it] = node_theta(g, i);
      psi[it + 1] = node_delta(g, j);
      const VecX tau_cmd = statics::actuation_forces(robot, sws, psi, Vec6::Zero()).segment(1, 3);
      for (int d = 0; d < 2; ++d) {
        VecX reached = psi;
        reached[it] = std::clamp(psi[it] + lag[d], robot.psi_min()[it], robot.psi_max()[it]);
        const Eigen::Vector2d l(reached[it] - psi[it], 0.0);
        conf.set_node(static_cast<MotionDirection>(d), i, j, l);
        const VecX tau = statics::actuation_forces(robot, sws, reached, Vec6::Zero()).segment(1, 3);
        const double kappa = c0 + c1 * std::abs(M_PI / 2 - reached[it]);
        Eigen::Vector3d dev;
        for (int k = 0; k < 3; ++k) {
          const double s_bend = -(tau[k] + internal[d]) * sws.J_joint_scaled(1 + k, it) > 0.0 ? 1.0 : -1.0;
          const double s = d == 0 ? s_bend : -s_bend;
          dev[k] = std::exp(s * kappa) * (tau[k] + internal[d]) - tau_cmd[k];
        }
        t.set_node(static_cast<MotionDirection>(d), i, j, dev);
      }
    }
  }
  const statics::CapstanFriction f = statics::identify_capstan_friction(robot, seg, t, VecX(), 0.05, &conf);
  EXPECT_NEAR(f.c0, c0, 1e-6);
  EXPECT_NEAR(f.c1, c1, 1e-6);
  EXPECT_LT(f.rms, 1e-6);
  const statics::CapstanFriction blind = statics::identify_capstan_friction(robot, seg, t);
  EXPECT_GT(std::abs(blind.exponent(40.0 * deg) - f.exponent(40.0 * deg)), 0.01)
      << "without the lag: c0 " << blind.c0 << ", c1 " << blind.c1;
  // A configuration table of another grid or size is rejected.
  UncertaintyTable other(UncertaintyGrid{}, 2, "seg1");
  EXPECT_THROW(statics::identify_capstan_friction(robot, seg, t, VecX(), 0.05, &other), InputError);
  UncertaintyTable three(g, 3, "seg1");
  EXPECT_THROW(statics::identify_capstan_friction(robot, seg, t, VecX(), 0.05, &three), InputError);
}

TEST(CapstanFriction, BadInputIsRejected) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const UncertaintyTable t = capstan_table(robot, 0.08, 0.1, false, false);
  EXPECT_THROW(statics::identify_capstan_friction(robot, robot.stage_index("insertion"), t), InputError);
  EXPECT_THROW(statics::identify_capstan_friction(robot, robot.stage_index("seg1"), t, VecX::Zero(2)), InputError);
  EXPECT_THROW(statics::identify_capstan_friction(robot, robot.stage_index("seg1"), t, VecX(), -1.0), InputError);
  // Every force below min_force: nothing to fit.
  EXPECT_THROW(statics::identify_capstan_friction(robot, robot.stage_index("seg1"), t, VecX(), 1e3), InputError);
}

}  // namespace
}  // namespace tendril::test
