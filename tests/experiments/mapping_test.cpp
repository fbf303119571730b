// Ch. V mapping on the plant: small versions of the `shape-estimation` and `stiffness-imaging`
// experiments (fewer raster lines, faster scans) and bad parameters. The shape scan feeds back
// the intrinsic estimator without the look-up table calibration; the stiffness scans the tip
// force sensor: the small stiffness map from the estimator depends on the seed (docs/mapping.md:
// 0.8 mm at seed 1, 3.8 mm at seed 8), from the sensor it does not (1.2 mm at seed 8, 1.6 mm at 3).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tendril/app/experiment.hpp"
#include "tendril/app/palpation.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

double metric(const ExperimentResult& r, const std::string& name) {
  const auto it = r.metrics.find(name);
  if (it == r.metrics.end()) {
    ADD_FAILURE() << "missing metric " << name;
    return std::nan("");
  }
  return it->second;
}

ExperimentOptions small(std::vector<std::string> overrides) {
  ExperimentOptions o;
  o.seed = 8;
  o.quiet = true;
  o.write_files = false;
  o.overrides = std::move(overrides);
  return o;
}

TEST(ShapeEstimation, ForceRegulatedScanKeepsContactAndRecoversTheDiamondWithinOneMillimetre) {
  const ExperimentResult r =
      run_experiment("shape-estimation", small({"lines=4", "speed=0.008", "table=none"}));
  EXPECT_EQ(metric(r, "scan.lost_contact_samples"), 0.0);
  EXPECT_GT(metric(r, "scan.min_true_force_n"), 0.0);
  EXPECT_GT(metric(r, "shape.scored_nodes"), 200.0);
  EXPECT_LE(metric(r, "shape.rms_error_mm"), 1.0);
  EXPECT_GT(metric(r, "shape.rms_error_mm"), 0.0);
  EXPECT_EQ(metric(r, "scan.plant_failures"), 0.0);
  EXPECT_TRUE(r.all_checks_ok());
  RecordProperty("shape_rms_error_mm", std::to_string(metric(r, "shape.rms_error_mm")));
}

TEST(StiffnessImaging, FiveScansPlaceTheStiffTubeWithinTwoMillimetres) {
  const ExperimentResult r =
      run_experiment("stiffness-imaging", small({"lines=6", "speed=0.004", "source=sensor"}));
  EXPECT_EQ(metric(r, "scan.lost_contact_samples"), 0.0);
  EXPECT_LE(metric(r, "stiffness.inclusion_error_mm"), 2.0);
  EXPECT_GT(metric(r, "stiffness.contrast"), 1.3);
  EXPECT_EQ(r.rows.size(), 5u);
  EXPECT_TRUE(r.all_checks_ok());
  RecordProperty("inclusion_error_mm", std::to_string(metric(r, "stiffness.inclusion_error_mm")));
}

TEST(MappingExperiments, RejectUnknownOrBadParameters) {
  EXPECT_THROW(run_experiment("shape-estimation", small({"lines=1"})), InputError);
  EXPECT_THROW(run_experiment("shape-estimation", small({"source=magic"})), InputError);
  try {
    run_experiment("stiffness-imaging", small({"colour=red"}));
    FAIL() << "unknown parameter accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown parameter"), std::string::npos);
  }
}

TEST(PalpationScan, RejectsBadOptionsNamingTheField) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  PalpationScanOptions o;
  o.psi0 = robot.psi_home();
  o.path = {Vec3(0.01, 0.0, 0.04), Vec3(0.01, 0.005, 0.04)};
  o.push_direction = Vec3(1.0, 1.0, 0.0);
  try {
    run_palpation_scan(robot, o, 1);
    FAIL() << "non-unit push direction accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("push_direction"), std::string::npos);
  }
  o.push_direction = Vec3::UnitX();
  o.path.resize(1);
  EXPECT_THROW(run_palpation_scan(robot, o, 1), InputError);
  EXPECT_THROW(raster_path(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitY(), 0.01, 0.01, 3), InputError);
  const std::vector<Vec3> path = raster_path(Vec3::Zero(), Vec3::UnitY(), Vec3::UnitZ(), 0.02, 0.01, 3);
  ASSERT_EQ(path.size(), 6u);
  EXPECT_NEAR(path[0].y(), -0.01, 1e-15);
  EXPECT_NEAR(path[1].y(), 0.01, 1e-15);
  EXPECT_NEAR(path[2].y(), 0.01, 1e-15);  // boustrophedon: the next line runs back
  EXPECT_NEAR(path[5].z(), 0.005, 1e-15);
}

}  // namespace
}  // namespace tendril::app
