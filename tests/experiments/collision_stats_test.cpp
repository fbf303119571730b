// The collision experiments' trials on the plant (sim::Plant with the sensing layer's detector)
// and small fixed-seed runs of collision-stats and contact-estimation.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "experiments/collision_common.hpp"
#include "tendril/app/experiment.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

const model::Robot& bajo3seg() {
  static const model::Robot robot = model::builtin_robot("bajo3seg");
  return robot;
}

double metric(const ExperimentResult& r, const std::string& name) {
  const auto it = r.metrics.find(name);
  EXPECT_NE(it, r.metrics.end()) << name;
  return it == r.metrics.end() ? std::nan("") : it->second;
}

TEST(CollisionTrialOnThePlant, RodMeetsThePlannedDiskAtThePlannedTime) {
  std::mt19937_64 rng(11);
  experiments::CollisionTrialSpec spec;
  const double L = bajo3seg().stage(bajo3seg().segment_stages()[1]).segment.length;
  const double t_c = experiments::place_single_contact(bajo3seg(), rng, 1, 4.0 * L / 7.0, 2.0, 3.0, spec);
  ASSERT_EQ(spec.obstacles.size(), 1u);
  // Along the model's motion the body clears the rod until t_c and passes into it after.
  EXPECT_GT(experiments::min_body_gap(bajo3seg(), spec, spec.t_begin, t_c - 0.05, -1, 0.0, -1.0), 0.0);
  EXPECT_LT(experiments::min_body_gap(bajo3seg(), spec, t_c + 0.05, t_c + 0.1, -1, 0.0, -1.0), 0.0);
  EXPECT_NEAR(experiments::min_body_gap(bajo3seg(), spec, t_c, t_c, -1, 0.0, -1.0), 0.0, 2e-4);
}

// A second rod placed on the plant's body as the first rod leaves it is met by the planned
// point of segment 2 at the planned time (on the model's path it would be touched elsewhere or
// not at all: the first rod blocks the chain).
TEST(CollisionTrialOnThePlant, WholeMotionWindowKeepsTheBodyClearFromTheStart) {
  std::mt19937_64 rng(11);
  experiments::CollisionTrialSpec spec;
  const double L = bajo3seg().stage(bajo3seg().segment_stages()[2]).segment.length;
  const double t_c = experiments::place_single_contact(bajo3seg(), rng, 2, 3.0 * L / 7.0, 3.0, 3.5, spec,
                                                       experiments::TrialWindow::kWholeMotion);
  EXPECT_EQ(spec.t_begin, 0.0);
  EXPECT_EQ(spec.t_end, spec.duration + 0.5);
  // Nothing touches from the start of the motion until the planned contact, which then happens.
  EXPECT_GT(experiments::min_body_gap(bajo3seg(), spec, 0.0, t_c - 0.05, -1, 0.0, -1.0), 0.0);
  EXPECT_LT(experiments::min_body_gap(bajo3seg(), spec, t_c + 0.05, t_c + 0.1, -1, 0.0, -1.0), 0.0);
}

TEST(CollisionTrialOnThePlant, SecondRodOnTheBlockedChainIsMetAtThePlannedPointAndTime) {
  std::mt19937_64 rng(21);
  experiments::CollisionTrialSpec spec;
  spec.tracker.installation_seed = rng();
  spec.seed = rng();
  const double t1 = experiments::place_single_contact(bajo3seg(), rng, 0, -1.0, 1.2, 1.8, spec);
  const double t2 = t1 + 1.4;
  const double L = bajo3seg().stage(bajo3seg().segment_stages()[1]).segment.length;
  ASSERT_TRUE(experiments::add_contact_on_plant(bajo3seg(), rng, 1, 5.0 * L / 7.0, t2, spec));
  ASSERT_EQ(spec.obstacles.size(), 2u);
  spec.t_end = t2 + 0.3;
  spec.detector.locate_contacts = false;
  const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
  EXPECT_EQ(o.first_touched, 0);
  ASSERT_TRUE(o.segments[1].touched);
  // Within 0.1 s: the blocked chain moves slowly, so the few 10 um of the plant's contact
  // tolerance take tens of ms.
  EXPECT_NEAR(o.segments[1].contact_time, t2, 0.1);
  EXPECT_NEAR(o.segments[1].contact_sigma, 5.0 * L / 7.0, 0.15 * L);
}

TEST(CollisionTrialOnThePlant, FreeMotionRaisesNoAlarmWithTheDefaultTracker) {
  std::mt19937_64 rng(5);
  experiments::CollisionTrialSpec spec;
  experiments::perturbed_chapter4(rng, 0.14, spec.psi_from, spec.psi_to);
  spec.tracker.installation_seed = rng();
  spec.seed = rng();
  spec.t_end = spec.duration + 0.5;
  spec.detector.combination = sensing::DetectorCombination::kEither;  // the scenarios' default
  const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
  EXPECT_EQ(o.first_touched, -1);
  EXPECT_EQ(o.plant_failures, 0);
  for (size_t k = 0; k < o.segments.size(); ++k) {
    EXPECT_FALSE(o.segments[k].detection.collision) << "segment " << k + 1;
    EXPECT_GT(o.segments[k].max_ratio, 0.1);  // the detector ran
    EXPECT_LT(o.segments[k].max_ratio, 1.0);
    EXPECT_LT(o.segments[k].max_cusum, sensing::SmdOptions{}.cusum_limit);  // the CUSUM's margin
    EXPECT_GT(o.segments[k].max_jfd_ratio, 0.01);  // the capstan JFD ran
    EXPECT_LT(o.segments[k].max_jfd_ratio, 0.8);   // with margin (0.61 over 50 trials)
  }
}

TEST(CollisionTrialOnThePlant, ContactOnSegmentOneIsDetectedWithinAFractionOfASecondAndLocated) {
  std::mt19937_64 rng(21);
  experiments::CollisionTrialSpec spec;
  spec.tracker.installation_seed = rng();
  spec.seed = rng();
  const double L = bajo3seg().stage(bajo3seg().segment_stages()[0]).segment.length;
  experiments::place_single_contact(bajo3seg(), rng, 0, 4.0 * L / 7.0, 2.2, 2.8, spec);
  const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
  ASSERT_EQ(o.first_touched, 0);
  const auto& s = o.segments[0];
  ASSERT_TRUE(s.detection.collision);
  EXPECT_GT(s.detection.time, s.contact_time);
  EXPECT_LT(s.detection.time - s.contact_time, 0.6);
  EXPECT_EQ(s.detection.role, sensing::SegmentRole::kContact);
  ASSERT_TRUE(s.detection.estimate.valid);
  const int disk_true = static_cast<int>(std::lround(s.contact_sigma / (L / 7.0)));
  EXPECT_LE(std::abs(s.detection.estimate.disk - disk_true), 1);
  for (size_t k = 1; k < o.segments.size(); ++k) EXPECT_FALSE(o.segments[k].detection.collision);
}

// collision-stats' seed 1, segment 3, trial 25: an 8 g contact at 24.5 mm of segment 3 that
// deflects segment 2 more than segment 3 (its lever arm), so only segment 2's detectors fire.
// The load cells' change is a point force on segment 3: it is placed there and located.
TEST(CollisionTrialOnThePlant, ALightContactOnSegmentThreeIsPlacedThereByTheLoadCells) {
  ExperimentOptions eo;
  for (const bool identify : {true, false}) {
    std::mt19937_64 rng(derive_seed(1, 3 * 1000003 + 25));
    experiments::CollisionTrialSpec spec;
    spec.tracker = experiments::tracker_from_overrides(eo, true);
    spec.tracker.installation_seed = rng();
    spec.seed = rng();
    spec.detector = experiments::detector_from_overrides(eo);
    spec.detector.force_location.identify = identify;
    experiments::place_single_contact(bajo3seg(), rng, 2, -1.0, 1.5, 3.5, spec, experiments::TrialWindow::kWholeMotion);
    const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
    ASSERT_EQ(o.first_touched, 2);
    const auto& s2 = o.segments[1].detection;
    const auto& s3 = o.segments[2].detection;
    ASSERT_LT(o.segments[2].max_contact_force, 0.01 * 9.80665) << "a light contact";
    ASSERT_TRUE(s2.collision) << "segment 2's detectors fire";
    EXPECT_FALSE(s3.smd_detected || s3.jfd_detected) << "segment 3's do not";
    if (!identify) {
      EXPECT_EQ(s2.role, sensing::SegmentRole::kContact);
      EXPECT_FALSE(s3.collision);
      continue;
    }
    EXPECT_EQ(s2.role, sensing::SegmentRole::kAffected);
    ASSERT_TRUE(s3.collision && s3.identified);
    EXPECT_EQ(s3.identified_from, 1);
    EXPECT_EQ(s3.role, sensing::SegmentRole::kContact);
    EXPECT_GT(s3.time, o.segments[2].contact_time);
    ASSERT_TRUE(s3.located && s3.estimate.valid && s3.estimate.from_forces);
    const double L = bajo3seg().stage(bajo3seg().segment_stages()[2]).segment.length;
    EXPECT_LE(std::abs(s3.estimate.sigma - o.segments[2].contact_sigma), L / 7.0);
  }
}

// collision-stats' seed 1, segment 1, trial 45: a 150 g contact at 15.6 mm of segment 1 that
// begins at 3.41 s, while segment 1 moves slowly. Neither the SMD (its threshold grows as
// 1/|w|) nor the JFD (little leverage on theta) fires; the displacement test does, and
// Algorithm 5 locates the contact from the SMD's own onset.
TEST(CollisionTrialOnThePlant, ASlowContactOnSegmentOneIsFoundByTheDisplacementTest) {
  ExperimentOptions eo;
  for (const bool displacement : {true, false}) {
    std::mt19937_64 rng(derive_seed(1, 1 * 1000003 + 45));
    experiments::CollisionTrialSpec spec;
    spec.tracker = experiments::tracker_from_overrides(eo, true);
    spec.tracker.installation_seed = rng();
    spec.seed = rng();
    spec.detector = experiments::detector_from_overrides(eo);
    ASSERT_EQ(spec.detector.displacement_segments, std::vector<int>{0}) << "collision-free's detector";
    if (!displacement) spec.detector.displacement_segments.clear();
    experiments::place_single_contact(bajo3seg(), rng, 0, -1.0, 1.5, 3.5, spec, experiments::TrialWindow::kWholeMotion);
    const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
    ASSERT_EQ(o.first_touched, 0);
    ASSERT_GT(o.segments[0].contact_time, 3.3) << "a late contact";
    const auto& s1 = o.segments[0].detection;
    for (size_t k = 1; k < o.segments.size(); ++k) EXPECT_FALSE(o.segments[k].detection.collision) << k;
    if (!displacement) {
      EXPECT_FALSE(s1.collision) << "the SMD and the JFD alone miss it";
      continue;
    }
    ASSERT_TRUE(s1.collision && s1.displacement_detected);
    EXPECT_EQ(s1.smd_time, s1.displacement_time) << "the tracker's detection is the displacement test's";
    EXPECT_GT(s1.time, o.segments[0].contact_time);
    EXPECT_LT(s1.time - o.segments[0].contact_time, 1.0);
    EXPECT_EQ(s1.role, sensing::SegmentRole::kContact);
    ASSERT_TRUE(s1.located && s1.estimate.valid);
    const double L = bajo3seg().stage(bajo3seg().segment_stages()[0]).segment.length;
    EXPECT_LE(std::abs(s1.estimate.sigma - o.segments[0].contact_sigma), L / 7.0);
  }
}

TEST(CollisionStatsExperiment, SmallRunHasNoFalseAlarmAndReportsEveryMetric) {
  ExperimentOptions o;
  o.trials = 2;
  o.seed = 3;
  o.quiet = true;
  o.write_files = false;
  const ExperimentResult r = run_experiment("collision-stats", o);
  EXPECT_EQ(metric(r, "false_positive_rate"), 0.0);
  EXPECT_LE(metric(r, "latency_s.median"), 0.6);
  for (const char* seg : {"seg1", "seg2", "seg3"}) {
    const std::string s = seg;
    EXPECT_TRUE(r.metrics.count("detection_rate." + s)) << s;
    EXPECT_LE(metric(r, "detection_rate_within_1_2s." + s), metric(r, "detection_rate." + s)) << s;
    EXPECT_TRUE(r.metrics.count("disk_within_1." + s)) << s;
    EXPECT_TRUE(r.metrics.count("sigma_error_frac.median." + s)) << s;
    // Algorithm 5's own figures beside the load cells'; segment 1 is never located by them.
    EXPECT_TRUE(r.metrics.count("disk_within_1.tracker." + s)) << s;
    EXPECT_TRUE(r.metrics.count("sigma_error_frac.median.tracker." + s)) << s;
    const double by_cells = metric(r, "located_by_load_cells." + s);
    if (s == "seg1") {
      EXPECT_EQ(by_cells, 0.0);
      EXPECT_EQ(metric(r, "disk_within_1.tracker.seg1"), metric(r, "disk_within_1.seg1"));
    } else if (s == "seg2") {
      EXPECT_GT(by_cells, 0.0) << "the load cells locate segment 2's single contacts";
    }
    const double identified = metric(r, "identified_by_load_cells." + s);
    if (s == "seg1") {
      EXPECT_EQ(identified, 0.0) << "no segment is proximal to segment 1";
    }
    // The detection rate and the location within one disk by contact force: the bins partition
    // the valid trials, and together they give the overall rates.
    double trials = 0.0, detected = 0.0, near = 0.0;
    for (const char* bin : {"lt3g", "3to10g", "10to30g", "30to100g", "100to300g", "ge300g"}) {
      const double n = metric(r, "trials_valid.by_force." + std::string(bin) + "." + s);
      const double rate = metric(r, "detection_rate.by_force." + std::string(bin) + "." + s);
      const double within = metric(r, "disk_within_1.by_force." + std::string(bin) + "." + s);
      EXPECT_EQ(std::isnan(rate), n == 0.0) << bin << " " << s;
      EXPECT_EQ(std::isnan(within), n == 0.0) << bin << " " << s;
      trials += n;
      if (n > 0.0) {
        detected += rate * n;
        near += within * n;
      }
    }
    EXPECT_EQ(trials, metric(r, "trials_valid." + s)) << s;
    if (trials > 0.0) {
      EXPECT_NEAR(detected / trials, metric(r, "detection_rate." + s), 1e-12) << s;
      const double overall = metric(r, "disk_within_1." + s);  // NaN when none was located
      EXPECT_NEAR(near / trials, std::isnan(overall) ? 0.0 : overall, 1e-12) << s;
    }
  }
  ASSERT_EQ(r.plots.size(), 5u);
  EXPECT_EQ(r.plots[0].id, "free-motion-margin");
  EXPECT_EQ(r.plots[1].id, "latency");
  EXPECT_EQ(r.plots[2].id, "sigma-error");
  EXPECT_EQ(r.plots[3].id, "detection-by-force");
  EXPECT_EQ(r.plots[4].id, "location-by-force");
  for (const ReportPlot& p : r.plots) {
    EXPECT_EQ(p.series.size(), p.id == "free-motion-margin" ? 5u : 3u) << p.id;
    for (const ReportSeries& q : p.series) EXPECT_EQ(p.time.size(), q.values.size()) << p.id << " " << q.name;
  }
  // Free motion: each statistic sorted, ending at its largest value (the metric), against 1.
  const ReportPlot& margin = r.plots[0];
  const double h = experiments::detector_from_overrides(ExperimentOptions{}).smd.cusum_limit;
  EXPECT_EQ(margin.series[0].values.back(), metric(r, "free.max_mu_over_epsilon"));
  EXPECT_EQ(margin.series[1].values.back(), metric(r, "free.max_cusum") / h);
  EXPECT_EQ(margin.series[2].values.back(), metric(r, "free.max_jfd_over_xi"));
  EXPECT_TRUE(std::is_sorted(margin.series[0].values.begin(), margin.series[0].values.end()));
  EXPECT_EQ(margin.series[3].values.back(), metric(r, "free.max_displacement_over_threshold"));
  EXPECT_LT(metric(r, "free.max_displacement_over_threshold"), 1.0);
  EXPECT_EQ(margin.series[4].values, std::vector<double>(margin.time.size(), 1.0));
  // The shares of contacts found within a latency and located within an error: rising from 0 to
  // the detection rate (every latency here is under the plot's 1.5 s) and to at most the located rate.
  for (size_t k = 0; k < 3; ++k) {
    const std::string s = "seg" + std::to_string(k + 1);
    const std::vector<double>& lat = r.plots[1].series[k].values;
    const std::vector<double>& sig = r.plots[2].series[k].values;
    EXPECT_TRUE(std::is_sorted(lat.begin(), lat.end())) << s;
    EXPECT_TRUE(std::is_sorted(sig.begin(), sig.end())) << s;
    EXPECT_EQ(lat.front(), 0.0) << s;
    ASSERT_LE(metric(r, "latency_s.max"), 1.5);
    EXPECT_NEAR(lat.back(), metric(r, "detection_rate." + s), 1e-12) << s;
    EXPECT_LE(sig.back(), metric(r, "located_rate." + s) + 1e-12) << s;
  }
  EXPECT_TRUE(r.metrics.count("latency_s.p95"));
  EXPECT_TRUE(r.metrics.count("dual_discrimination_rate"));
  EXPECT_EQ(metric(r, "pre_contact_alarms"), 0.0);
  EXPECT_EQ(metric(r, "trials_invalid.plant_failure"), 0.0);
  EXPECT_GE(metric(r, "plant_failure_trials"), metric(r, "trials_invalid.plant_failure"));
  EXPECT_EQ(r.rows.size(), 2u * 5u);
  // Every valid contact trial records how hard the plant's body pressed on the rod; a contact the
  // load cells moved says where from (seed 3's two segment-3 trials: both from segment 2).
  int valid_contacts = 0, moved = 0;
  for (const ExperimentRow& row : r.rows) {
    double valid = 0.0, force = -1.0;
    std::string kind, detected_by, from;
    for (const auto& [name, value] : row.cells) {
      if (name == "valid") valid = std::get<double>(value);
      if (name == "max_contact_force_g") force = std::get<double>(value);
      if (name == "kind") kind = std::get<std::string>(value);
      if (name == "detected_by") detected_by = std::get<std::string>(value);
      if (name == "identified_from") from = std::get<std::string>(value);
    }
    if (kind.rfind("seg", 0) != 0 || valid != 1.0) continue;
    ++valid_contacts;
    EXPECT_GT(force, 0.0) << kind;
    EXPECT_LT(force, 1000.0) << kind;  // grams-force: a rod contact of a few newtons at most
    // The trial segment's own word of detected_by ("seg3:smd:load-cells").
    const size_t at = (" " + detected_by).find(" " + kind + ":");
    const std::string word = at == std::string::npos ? "" : detected_by.substr(at, detected_by.find(' ', at) - at);
    const bool by_cells = word.find(":load-cells") != std::string::npos;
    EXPECT_EQ(!from.empty(), by_cells) << kind << ": " << detected_by;
    if (!from.empty()) {
      ++moved;
      EXPECT_EQ(kind, "seg3");
      EXPECT_EQ(from, "seg2");
    }
  }
  EXPECT_GT(valid_contacts, 0);
  EXPECT_EQ(moved, 2);
}

TEST(CollisionStatsExperiment, APlantThatFailedBeforeTheContactLeavesTheTouchInstantUnknown) {
  // Seed 3's segment-1 trial 8: the plant's statics did not converge from 3.41 s to 3.75 s while
  // the body pressed on the rod, and reported the contact only at 3.75 s; the detections at
  // 3.47 s were not before the touch. Such trials are left out, the others kept.
  experiments::CollisionTrialOutcome o;
  o.segments.resize(3);
  EXPECT_FALSE(experiments::plant_failed_before_contact(o, {0}));  // no failure
  o.plant_failures = 335;
  o.first_failure_time = 3.41;
  o.segments[0].touched = true;
  o.segments[0].contact_time = 3.748;
  EXPECT_TRUE(experiments::plant_failed_before_contact(o, {0}));
  o.first_failure_time = 4.2;  // after the touch: its instant is known
  EXPECT_FALSE(experiments::plant_failed_before_contact(o, {0}));
  // A dual trial: the second segment's touch came after the failure, or never.
  EXPECT_TRUE(experiments::plant_failed_before_contact(o, {0, 2}));  // segment 3 never touched
  o.segments[2].touched = true;
  o.segments[2].contact_time = 4.5;
  EXPECT_TRUE(experiments::plant_failed_before_contact(o, {0, 2}));
  o.segments[2].contact_time = 4.1;
  EXPECT_FALSE(experiments::plant_failed_before_contact(o, {0, 2}));
}

TEST(CollisionStatsExperiment, RejectsOverridesOtherThanTheTracker) {
  ExperimentOptions o;
  o.trials = 1;
  o.quiet = true;
  o.write_files = false;
  o.overrides = {"controller.type=csc"};
  try {
    run_experiment("collision-stats", o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.type=csc"), std::string::npos) << e.what();
  }
  o.overrides = {"plant.tracker.jitter_position_rms=-1"};
  EXPECT_THROW(run_experiment("collision-stats", o), InputError);
}

TEST(CollisionStatsExperiment, DetectorOverridesAreTheScenarioKeysOfTheMonitor) {
  ExperimentOptions o;
  o.overrides = {"sensing.collision.cusum_drift=0.8", "sensing.collision.cusum_limit=3",
                 "sensing.collision.detectors=either", "plant.tracker.jitter_position_rms=0.0005"};
  const sensing::CollisionOptions d = experiments::detector_from_overrides(o);
  EXPECT_EQ(d.smd.cusum_drift, 0.8);
  EXPECT_EQ(d.smd.cusum_limit, 3.0);
  EXPECT_EQ(d.combination, sensing::DetectorCombination::kEither);
  EXPECT_EQ(d.smd.tracker.jitter_position, 0.0005);  // the error model follows the tracker
  EXPECT_EQ(d.contact.frame, sensing::ContactFrame::kAuto);
  EXPECT_EQ(d.jfd.model, sensing::JfdModel::kCapstan);  // the default JFD
  o.overrides = {"sensing.collision.jfd.model=fraction", "sensing.collision.jfd.friction_fraction=0.2"};
  EXPECT_EQ(experiments::detector_from_overrides(o).jfd.model, sensing::JfdModel::kFraction);
  EXPECT_EQ(experiments::detector_from_overrides(o).jfd.friction_fraction, 0.2);
  o.overrides = {"sensing.collision.jfd.residual_fraction=0.05", "sensing.collision.jfd.load_cell_noise=0.02"};
  EXPECT_EQ(experiments::detector_from_overrides(o).jfd.residual_fraction, 0.05);
  EXPECT_EQ(experiments::detector_from_overrides(o).jfd.load_cell_noise, 0.02);
  o.overrides = {"sensing.collision.onset_explains_s=0.2", "sensing.collision.locate_from_onset=false"};
  EXPECT_EQ(experiments::detector_from_overrides(o).onset_explains_s, 0.2);
  EXPECT_FALSE(experiments::detector_from_overrides(o).locate_from_onset);
  o.overrides = {};
  EXPECT_EQ(experiments::detector_from_overrides(o).onset_explains_s, 0.0);  // off by default
  EXPECT_TRUE(experiments::detector_from_overrides(o).locate_from_onset);  // on by default
  EXPECT_EQ(experiments::detector_from_overrides(o).contact.onset_search_s, 0.0);  // the assumed instant only
  {
    // bajo3seg's Algorithm 5 as measured on collision-stats (docs/collision-experiments.md).
    const sensing::CollisionOptions base = experiments::detector_from_overrides(o);
    EXPECT_EQ(base.jfd_onset_fraction, 0.5);
    EXPECT_TRUE(base.jfd_onset_extrapolate);
    EXPECT_TRUE(base.contact.exclude_free);
    EXPECT_EQ(base.contact_models, (std::vector<sensing::ContactFrame>{sensing::ContactFrame::kElastic,
                                                                      sensing::ContactFrame::kElastic,
                                                                      sensing::ContactFrame::kAuto}));
  }
  o.overrides = {"sensing.collision.jfd_onset_extrapolate=false", "sensing.collision.contact_exclude_free=false",
                 "sensing.collision.contact_model=[base, world, normal]"};
  {
    const sensing::CollisionOptions d2 = experiments::detector_from_overrides(o);
    EXPECT_FALSE(d2.jfd_onset_extrapolate);
    EXPECT_FALSE(d2.contact.exclude_free);
    EXPECT_EQ(d2.contact_models, (std::vector<sensing::ContactFrame>{sensing::ContactFrame::kBase,
                                                                    sensing::ContactFrame::kWorld,
                                                                    sensing::ContactFrame::kNormal}));
  }
  o.overrides = {"sensing.collision.contact_onset_search_s=0.2", "sensing.collision.contact_onset_search_after_s=0.3",
                 "sensing.collision.jfd_onset_fraction=0.5"};
  EXPECT_EQ(experiments::detector_from_overrides(o).contact.onset_search_s, 0.2);
  EXPECT_EQ(experiments::detector_from_overrides(o).contact.onset_search_after_s, 0.3);
  EXPECT_EQ(experiments::detector_from_overrides(o).jfd_onset_fraction, 0.5);
  o.overrides = {"sensing.collision.contact_model=world"};
  EXPECT_EQ(experiments::detector_from_overrides(o).contact.frame, sensing::ContactFrame::kWorld);
  o.overrides = {"sensing.collision.contact_model=base"};
  EXPECT_EQ(experiments::detector_from_overrides(o).contact.frame, sensing::ContactFrame::kBase);
  // Every model the sensing layer and `tendril analyze collision --contact-model` know.
  for (const char* m : {"auto", "base", "world", "normal", "elastic"}) {
    o.overrides = {std::string("sensing.collision.contact_model=") + m};
    sensing::ContactFrame f{};
    ASSERT_TRUE(sensing::contact_frame_from_name(m, f));
    EXPECT_EQ(experiments::detector_from_overrides(o).contact.frame, f) << m;
    EXPECT_TRUE(experiments::detector_from_overrides(o).contact_models.empty()) << m;  // one for all
  }
  for (const char* bad : {"sensing.collision.cusum_drift=1.5", "sensing.collision.cusum_limit=-1",
                          "sensing.collision.contact_model=pinned", "sensing.collision.jfd.residual_fraction=1.5",
                          "sensing.collision.jfd.model=spring",
                          "sensing.collision.onset_explains_s=-1", "sensing.collision.locate_from_onset=2",
                          "sensing.collision.contact_onset_search_s=2", "sensing.collision.jfd_onset_fraction=1",
                          "sensing.collision.contact_model=[elastic, pinned, auto]",
                          "sensing.collision.jfd_onset_extrapolate=maybe"}) {
    o.overrides = {bad};
    try {
      experiments::detector_from_overrides(o);
      ADD_FAILURE() << bad << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(bad).substr(18, 11)), std::string::npos) << e.what();
    }
  }
  o.trials = 1;
  o.quiet = true;
  o.write_files = false;
  // contact-estimation takes the same keys (its detector is collision-stats'), and no others
  for (const char* bad : {"controller.type=csc", "sensing.collision.contact_model=pinned"}) {
    o.overrides = {bad};
    EXPECT_THROW(run_experiment("contact-estimation", o), InputError) << bad;
  }
}

TEST(ContactEstimationExperiment, OneTrialPerDiskGivesTheTableOfMeanSmdPerGuessedDisk) {
  ExperimentOptions o;
  o.trials = 1;
  o.seed = 2;
  o.quiet = true;
  o.write_files = false;
  const ExperimentResult r = run_experiment("contact-estimation", o);
  ASSERT_EQ(r.rows.size(), 15u);  // 3 segments x disks d2 ... d6
  int located = 0;
  for (const ExperimentRow& row : r.rows) {
    bool has_d7 = false;
    for (const auto& [col, v] : row.cells) {
      has_d7 = has_d7 || col == "d7";
      if (col == "sigma_est_mm") ++located;
    }
    EXPECT_TRUE(has_d7);
  }
  EXPECT_GE(located, 8);
  EXPECT_GE(metric(r, "disk_within_1.seg1"), 0.8);
  // Segment 2: the rod holds the point in the tracker frame while segment 1 yields; the
  // base-frame model (A2) alone found d0 in every trial (disk_within_1 = 0), the tracker-frame
  // model 3 of 5 (d2 is not detected, d6 reads d0) and sigma within 10 % of L (median).
  EXPECT_GE(metric(r, "disk_within_1.seg2"), 0.6);
  EXPECT_LE(metric(r, "sigma_error_frac.median.seg2"), 0.1);
  // The tables as plots: per segment one curve per disk touched over the guessed disks d0 ... d7,
  // the row's own mean SMDs (one trial each, m; the rows are in mm); then sigma / L by disk.
  ASSERT_EQ(r.plots.size(), 4u);
  for (size_t k = 0; k < 3; ++k) {
    const ReportPlot& p = r.plots[k];
    const std::string seg = "seg" + std::to_string(k + 1);
    EXPECT_EQ(p.id, "smd-by-guessed-disk-" + seg);
    ASSERT_EQ(p.series.size(), 5u);
    EXPECT_EQ(p.time.size(), 8u);
    for (size_t d = 0; d < 5; ++d) {
      const ExperimentRow& row = r.rows[k * 5 + d];
      for (size_t j = 0; j < 8; ++j) {
        std::string name = "d";  // appended: GCC 12 reports a false -Wrestrict for "d" + to_string
        name += std::to_string(j);
        const ExperimentValue* v = nullptr;
        for (const auto& [col, x] : row.cells) if (col == name) v = &x;
        ASSERT_NE(v, nullptr);
        const double mm = std::get<double>(*v);
        if (std::isnan(mm)) {
          EXPECT_TRUE(std::isnan(p.series[d].values[j])) << seg << " d" << d + 2 << " guess " << j;
        } else {
          EXPECT_NEAR(p.series[d].values[j] * 1e3, mm, 1e-9) << seg << " d" << d + 2 << " guess " << j;
        }
      }
    }
  }
  const ReportPlot& sigma = r.plots[3];
  EXPECT_EQ(sigma.id, "sigma-by-disk");
  ASSERT_EQ(sigma.series.size(), 4u);
  EXPECT_EQ(sigma.series[3].name, "true disk");
  EXPECT_EQ(sigma.series[3].values.front(), 2.0 / 7.0);
}

}  // namespace
}  // namespace tendril::app
