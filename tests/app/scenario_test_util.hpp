#pragma once
// Shared helpers for the scenario tests: run a built-in scenario quietly without files, read a
// metric, require every check of the run.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"

namespace tendril::app::test {

/// Runs the built-in scenario (or file) `name` with `overrides`, quiet and writing nothing.
inline RunResult run(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const Scenario sc = resolve_scenario(name, overrides);
  RunOptions o;
  o.quiet = true;
  o.write_files = false;
  return run_scenario(sc, o);
}

/// The metric `name` of r; a test failure and NaN when it is absent.
inline double metric(const RunResult& r, const std::string& name) {
  const auto it = r.metrics.find(name);
  EXPECT_NE(it, r.metrics.end()) << name;
  return it == r.metrics.end() ? NAN : it->second;
}

/// Every check of the run passes (and it has some).
inline void expect_checks_pass(const RunResult& r) {
  EXPECT_FALSE(r.checks.empty()) << r.scenario;
  for (const CheckResult& c : r.checks) EXPECT_TRUE(c.ok) << r.scenario << ": " << c.name << " = " << c.value;
}

}  // namespace tendril::app::test
