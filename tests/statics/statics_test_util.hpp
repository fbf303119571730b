#pragma once
// Shared helpers for the statics tests: the robots to test (every built-in preset and the
// synthetic robot of the kinematics tests), random configurations, finite differences.

#include <random>
#include <string>
#include <vector>

#include "../kinematics/kinematics_test_util.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/energy.hpp"

namespace tendril::test {

/// Every built-in preset, then the synthetic robot (passive segment, coupled backbones, wrist
/// line through the segments, more coordinates than actuators).
inline std::vector<model::Robot> statics_robots() {
  std::vector<model::Robot> robots;
  for (const std::string& name : model::builtin_robot_names()) robots.push_back(model::builtin_robot(name));
  robots.push_back(synthetic_robot());
  return robots;
}

/// A random wrench: forces up to 1 N, moments up to 0.02 N m per axis.
inline Vec6 random_wrench(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec6 w;
  for (int i = 0; i < 3; ++i) w[i] = u(rng);
  for (int i = 3; i < 6; ++i) w[i] = 0.02 * u(rng);
  return w;
}

/// Relative error with an absolute floor, for vectors.
inline double relative_error_vec(const VecX& a, const VecX& b, double floor) {
  return (a - b).norm() / std::max(b.norm(), floor);
}

}  // namespace tendril::test
