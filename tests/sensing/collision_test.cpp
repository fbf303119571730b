#include "tendril/sensing/collision.hpp"

#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sensing_test_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

double length(int k) {
  const model::Robot& r = test::bajo3seg();
  return r.stage(r.segment_stages()[static_cast<size_t>(k)]).segment.length;
}

SyntheticTrackerOptions tracker_options(int seed) {
  SyntheticTrackerOptions o;
  o.seed = static_cast<std::uint64_t>(seed);
  o.field_seed = static_cast<std::uint64_t>(1000 + seed);
  return o;
}

TEST(CollisionDetector, NoFalseAlarmInFreeMotionWithTheBiasedNoisyTracker) {
  for (int seed = 1; seed <= 12; ++seed) {
    SyntheticTracker tracker(tracker_options(seed));
    const SyntheticRun run = test::chapter4_run({}, &tracker);
    CollisionDetector det(test::bajo3seg(), CollisionOptions{});
    test::feed(det, run);
    for (int k = 0; k < 3; ++k) {
      EXPECT_FALSE(det.segments()[static_cast<size_t>(k)].smd_detected)
          << "seed " << seed << " segment " << k << " at " << det.segments()[static_cast<size_t>(k)].smd_time;
    }
  }
}

TEST(CollisionDetector, DetectsTheTouchedSegmentQuicklyWithTheBiasedNoisyTracker) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    for (int trial = 0; trial < 6; ++trial) {
      SyntheticTracker tracker(tracker_options(100 + 10 * k + trial));
      const int disk = 3 + trial % 4;  // disks 3-6: steps of the SMD above ~6 mm
      const SyntheticContact c{k, 2.0 + 1.5 * u(rng), disk * length(k) / 7.0};
      const SyntheticRun run = test::chapter4_run({&c, 1}, &tracker);
      // IV.17 alone: the synthetic tracker's bias field (4 plane waves of 0.1-0.3 m, shorter
      // than the plant's 0.25 m) changes along the deflected path of the distal sensors, and
      // the CUSUM (which sums the ratios above 0.7) reads that on untouched segments (largest
      // S 5.8 against the limit 6 over these trials: no margin); see docs/sensing.md.
      CollisionOptions o;
      o.smd.cusum_limit = 0.0;
      CollisionDetector det(test::bajo3seg(), o);
      test::feed(det, run);
      for (int j = 0; j < 3; ++j) {
        const SegmentCollision& s = det.segments()[static_cast<size_t>(j)];
        if (j != k) {
          EXPECT_FALSE(s.collision) << "contact on " << k << ", detected on " << j;
          continue;
        }
        ASSERT_TRUE(s.collision) << "segment " << k << " trial " << trial << " contact at "
                                 << c.time << " s on disk " << disk;
        EXPECT_GT(s.time, c.time);
        EXPECT_LT(s.time - c.time, 0.6) << "latency, segment " << k;
        EXPECT_EQ(s.role, SegmentRole::kContact);
      }
    }
  }
}

TEST(CollisionDetector, TheCusumFindsContactsNearTheBaseThatIV17FindsLateOrNot) {
  // Disk-2 contacts give SMD steps close to epsilon (docs/sensing.md): the CUSUM adds the
  // samples between 0.7 epsilon and epsilon that reset IV.17's count.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int found_cusum = 0, found_iv17 = 0, n = 0;
  for (int k = 0; k < 3; ++k) {
    for (int trial = 0; trial < 4; ++trial) {
      const SyntheticContact c{k, 2.2 + 1.0 * u(rng), 2.0 * length(k) / 7.0};
      double at[2] = {0.0, 0.0};
      bool found[2] = {false, false};
      for (int m = 0; m < 2; ++m) {
        SyntheticTracker tracker(tracker_options(300 + 10 * k + trial));
        const SyntheticRun run = test::chapter4_run({&c, 1}, &tracker);
        CollisionOptions o;
        if (m == 1) o.smd.cusum_limit = 0.0;
        CollisionDetector det(test::bajo3seg(), o);
        test::feed(det, run);
        const SegmentCollision& s = det.segments()[static_cast<size_t>(k)];
        found[m] = s.smd_detected && s.smd_time > c.time && s.smd_time < c.time + 1.0;
        at[m] = s.smd_time;
      }
      ++n;
      found_cusum += found[0];
      found_iv17 += found[1];
      if (found[1]) {  // never worse: found too, and not later
        EXPECT_TRUE(found[0]) << "segment " << k << " trial " << trial;
        EXPECT_LE(at[0], at[1]) << "segment " << k << " trial " << trial;
      }
    }
  }
  EXPECT_GE(found_cusum, found_iv17 + 2) << found_cusum << " of " << n << " against " << found_iv17;
}

TEST(CollisionDetector, ProximalFirstDetectionsAreSeparateContacts) {
  // Dual contact of Fig. IV.10: segment 1 is touched first, segment 2 later.
  SyntheticTracker tracker(tracker_options(5));
  const SyntheticContact cs[] = {{0, 2.0, 3 * length(0) / 7}, {1, 3.0, 4 * length(1) / 7}};
  const SyntheticRun run = test::chapter4_run(cs, &tracker);
  CollisionDetector det(test::bajo3seg(), CollisionOptions{});
  test::feed(det, run);
  ASSERT_TRUE(det.segments()[0].collision && det.segments()[1].collision);
  EXPECT_LT(det.segments()[0].time, det.segments()[1].time);
  EXPECT_EQ(det.segments()[0].role, SegmentRole::kContact);
  EXPECT_EQ(det.segments()[1].role, SegmentRole::kContact);
  EXPECT_FALSE(det.segments()[2].collision);
  EXPECT_FALSE(det.whole_arm());
  EXPECT_TRUE(det.reaction().stop[0] && det.reaction().stop[1] && !det.reaction().stop[2]);
}

TEST(CollisionDetector, AProximalDetectionAfterADistalOneIsAttributedToTheDistalContact) {
  // A single contact on segment 2 deflects segment 1 later (compliance of the chain); on the
  // model this is imitated by a later constraint of segment 1.
  SyntheticTracker tracker(tracker_options(6));
  const SyntheticContact cs[] = {{1, 2.3, 4 * length(1) / 7}, {0, 2.9, 5 * length(0) / 7}};
  const SyntheticRun run = test::chapter4_run(cs, &tracker);
  CollisionDetector det(test::bajo3seg(), CollisionOptions{});
  test::feed(det, run);
  ASSERT_TRUE(det.segments()[1].collision);
  ASSERT_TRUE(det.segments()[0].collision);
  EXPECT_EQ(det.segments()[1].role, SegmentRole::kContact);
  EXPECT_EQ(det.segments()[0].role, SegmentRole::kAffected);
  EXPECT_FALSE(det.reaction().stop[0]);  // the affected segment keeps its planned motion
  EXPECT_TRUE(det.reaction().stop[1]);
}

TEST(CollisionDetector, ADistalDetectionSoonAfterAProximalOneExplainsTheProximalOne) {
  // On a compliant chain a contact on segment 2 can cross segment 1's threshold first; imitated
  // here by constraining segment 1 shortly before segment 2. Within distal_explains_s of
  // segment 1's detection, segment 2's detection turns segment 1 into "affected"; with the rule
  // off (detection order only) both are contacts.
  const SyntheticContact cs[] = {{0, 2.3, 5 * length(0) / 7}, {1, 2.35, 5 * length(1) / 7}};
  for (const double window : {0.6, 0.0}) {
    SyntheticTracker tracker(tracker_options(9));
    const SyntheticRun run = test::chapter4_run(cs, &tracker);
    CollisionOptions o;
    o.distal_explains_s = window;
    o.onset_explains_s = 0.0;  // detection times only
    CollisionDetector det(test::bajo3seg(), o);
    test::feed(det, run);
    const SegmentCollision& s1 = det.segments()[0];
    const SegmentCollision& s2 = det.segments()[1];
    ASSERT_TRUE(s1.collision && s2.collision);
    ASSERT_LT(s1.time, s2.time - o.order_tie_s);
    ASSERT_LT(s2.time - s1.time, 0.6);
    EXPECT_EQ(s2.role, SegmentRole::kContact);
    EXPECT_EQ(s1.role, window > 0.0 ? SegmentRole::kAffected : SegmentRole::kContact) << window;
    EXPECT_EQ(det.reaction().stop[0], window == 0.0);  // an affected segment keeps moving
    EXPECT_TRUE(det.reaction().stop[1]);
  }
  CollisionOptions bad;
  bad.distal_explains_s = -0.1;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("distal_explains_s"), std::string::npos);
}

TEST(CollisionDetector, TheDeviationsOnsetsDecideWhetherADistalContactExplainsAProximalOne) {
  // Segment 1 constrained 0.3 s before segment 2: within distal_explains_s of each other, so
  // the detection-time rule reads one distal contact; the onsets of the two deviations (the
  // CUSUM's last zero crossings) are 0.3 s apart, more than onset_explains_s, so the onset rule
  // reads two contacts. Constrained 0.05 s apart, both rules read segment 1 as affected.
  struct Case {
    double gap, onset_explains;
    SegmentRole expected;
  };
  const Case cases[] = {{0.3, 0.2, SegmentRole::kContact},
                        {0.3, 0.0, SegmentRole::kAffected},
                        {0.05, 0.2, SegmentRole::kAffected}};
  for (const Case& c : cases) {
    const SyntheticContact cs[] = {{0, 2.3, 5 * length(0) / 7}, {1, 2.3 + c.gap, 5 * length(1) / 7}};
    SyntheticTracker tracker(tracker_options(9));
    const SyntheticRun run = test::chapter4_run(cs, &tracker);
    CollisionOptions o;
    o.onset_explains_s = c.onset_explains;
    o.proximal_onset_keeps_s = 0.0;  // this rule alone (the next test has the other)
    CollisionDetector det(test::bajo3seg(), o);
    test::feed(det, run);
    const SegmentCollision& s1 = det.segments()[0];
    const SegmentCollision& s2 = det.segments()[1];
    ASSERT_TRUE(s1.collision && s2.collision) << c.gap;
    ASSERT_TRUE(s1.smd_detected && s2.smd_detected) << c.gap;
    ASSERT_LT(s2.time - s1.time, o.distal_explains_s) << c.gap;
    // The onsets precede the detections and are about the constraints' gap apart.
    EXPECT_LE(s1.onset_time, s1.time);
    EXPECT_LE(s2.onset_time, s2.time);
    EXPECT_NEAR(s2.onset_time - s1.onset_time, c.gap, 0.12) << c.gap;
    EXPECT_EQ(s2.role, SegmentRole::kContact) << c.gap;
    EXPECT_EQ(s1.role, c.expected) << c.gap << " " << c.onset_explains;
  }
  CollisionOptions bad;
  bad.onset_explains_s = -1.0;
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("onset_explains_s"), std::string::npos);
}

TEST(CollisionDetector, AProximalContactWhoseDeviationBeganWellBeforeTheDistalOneKeepsItsContact) {
  // Segment 1 constrained 0.45 s before segment 2: the detections are within
  // distal_explains_s, so detection times alone read one distal contact. The deviation that
  // fired segment 1 began more than proximal_onset_keeps_s before segment 2's, so segment 1
  // keeps its own contact; with the rule off (0) it is affected.
  const SyntheticContact cs[] = {{0, 2.3, 5 * length(0) / 7}, {1, 2.75, 5 * length(1) / 7}};
  for (const double keeps : {0.3, 0.0}) {
    SyntheticTracker tracker(tracker_options(9));
    const SyntheticRun run = test::chapter4_run(cs, &tracker);
    CollisionOptions o;
    o.onset_explains_s = 0.0;
    o.proximal_onset_keeps_s = keeps;
    CollisionDetector det(test::bajo3seg(), o);
    test::feed(det, run);
    const SegmentCollision& s1 = det.segments()[0];
    const SegmentCollision& s2 = det.segments()[1];
    ASSERT_TRUE(s1.collision && s2.collision);
    ASSERT_TRUE(s1.smd_detected && s2.smd_detected);
    ASSERT_LT(s1.time, s2.time);
    ASSERT_LT(s2.time - s1.time, o.distal_explains_s);  // the time rule would explain segment 1
    ASSERT_GT(s2.onset_time - s1.onset_time, 0.3);
    EXPECT_EQ(s2.role, SegmentRole::kContact);
    EXPECT_EQ(s1.role, keeps > 0.0 ? SegmentRole::kContact : SegmentRole::kAffected) << keeps;
  }
  CollisionOptions bad;
  bad.proximal_onset_keeps_s = std::numeric_limits<double>::quiet_NaN();
  std::string why;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("proximal_onset_keeps_s"), std::string::npos);
}

TEST(CollisionDetector, EverySegmentInContactIsTheWholeArmConstraint) {
  SyntheticTracker tracker(tracker_options(7));
  const SyntheticContact cs[] = {{0, 1.8, 4 * length(0) / 7}, {1, 2.3, 4 * length(1) / 7},
                                 {2, 2.8, 4 * length(2) / 7}};
  const SyntheticRun run = test::chapter4_run(cs, &tracker);
  CollisionOptions o;
  o.reaction.mode = ReactionMode::kHoldAll;
  // Contacts 0.5 s apart: within the default distal_explains_s a distal detection would explain
  // the proximal one, so this test reads detection order only.
  o.distal_explains_s = 0.0;
  CollisionDetector det(test::bajo3seg(), o);
  test::feed(det, run);
  EXPECT_TRUE(det.whole_arm());
  EXPECT_TRUE(det.reaction().hold_all);
  bool saw_whole = false, saw_hold = false;
  for (const CollisionEvent& e : det.events()) {
    saw_whole = saw_whole || e.kind == CollisionEventKind::kWholeArm;
    saw_hold = saw_hold || e.kind == CollisionEventKind::kHoldAll;
  }
  EXPECT_TRUE(saw_whole && saw_hold);
}

TEST(CollisionDetector, UpdatesDoNotAllocateThroughDetectionAndLocation) {
  SyntheticTracker tracker(tracker_options(8));
  const SyntheticContact c{1, 2.0, 3 * length(1) / 7};
  const SyntheticRun run = test::chapter4_run({&c, 1}, &tracker);
  CollisionDetector det(test::bajo3seg(), CollisionOptions{});
  testing::AllocationScope scope;
  for (size_t i = 0; i < run.t.size(); ++i) {
    det.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_TRUE(det.segments()[1].located);
}

// Everything the detector knows, compared field by field (bit for bit).
void expect_same(const CollisionDetector& a, const CollisionDetector& b) {
  ASSERT_EQ(a.events().size(), b.events().size());
  for (size_t i = 0; i < a.events().size(); ++i) {
    EXPECT_EQ(a.events()[i].t, b.events()[i].t) << i;
    EXPECT_EQ(a.events()[i].segment, b.events()[i].segment) << i;
    EXPECT_EQ(a.events()[i].kind, b.events()[i].kind) << i;
    EXPECT_EQ(a.events()[i].value, b.events()[i].value) << i;
  }
  for (size_t k = 0; k < a.segments().size(); ++k) {
    const SegmentCollision &x = a.segments()[k], &y = b.segments()[k];
    EXPECT_EQ(x.smd_detected, y.smd_detected) << k;
    EXPECT_EQ(x.time, y.time) << k;
    EXPECT_EQ(x.role, y.role) << k;
    EXPECT_EQ(x.located, y.located) << k;
    EXPECT_EQ(x.estimate.disk, y.estimate.disk) << k;
    EXPECT_EQ(x.estimate.sigma, y.estimate.sigma) << k;
    EXPECT_EQ(x.estimate.sigma_std, y.estimate.sigma_std) << k;
    EXPECT_EQ(a.smd(static_cast<int>(k)).state().cusum, b.smd(static_cast<int>(k)).state().cusum) << k;
    EXPECT_EQ(a.smd(static_cast<int>(k)).last().mu_b, b.smd(static_cast<int>(k)).last().mu_b) << k;
  }
}

TEST(CollisionDetector, ACopyIsACheckpointThatContinuesBitForBitWithoutAllocating) {
  SyntheticTracker tracker(tracker_options(8));
  const SyntheticContact c{1, 2.0, 3 * length(1) / 7};
  const SyntheticRun run = test::chapter4_run({&c, 1}, &tracker);
  CollisionDetector det(test::bajo3seg(), CollisionOptions{});
  auto feed = [&](CollisionDetector& d, size_t from, size_t to) {
    for (size_t i = from; i < to; ++i) d.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
  };
  // The checkpoint just before the contact, while every filter and baseline is warm.
  size_t half = 0;
  while (half < run.t.size() && run.t[half] < c.time - 0.1) ++half;
  ASSERT_LT(half + 200, run.t.size());
  feed(det, 0, half);
  EXPECT_FALSE(det.segments()[1].collision);
  CollisionDetector copy(det);
  CollisionDetector restored(test::bajo3seg(), CollisionOptions{});
  feed(restored, 0, 50);  // some other state, overwritten by the assignment
  restored = det;
  feed(det, half, run.t.size());
  {
    testing::AllocationScope scope;  // the copy detects and locates without allocating
    feed(copy, half, run.t.size());
    feed(restored, half, run.t.size());
    EXPECT_EQ(scope.count(), 0u);
  }
  ASSERT_TRUE(det.segments()[1].collision);
  ASSERT_TRUE(det.segments()[1].located);
  expect_same(det, copy);
  expect_same(det, restored);
}

// Joint force deviation on synthetic load cells: the model forces plus a contact's
// generalised force on one segment, mapped to the actuators by (J_joint^T)^+.
// A held pose of bajo3seg with its joint Jacobian, (J_joint^T)^+ and a constant model pull of
// 2 N per actuator: the load cells read tau_model - (J_joint^T)^+ g under a generalised force g.
struct LoadCellPose {
  explicit LoadCellPose(const model::Robot& robot) : ws(robot), psi(6), tau_model(VecX::Constant(9, -2.0)) {
    psi << 1.2, 0.1, 1.1, -0.3, 1.0, 0.7;
    kinematics::forward_kinematics(robot, ws, psi);
    J = kinematics::joint_jacobian(robot, ws, psi);
    JT_pinv = J.transpose().completeOrthogonalDecomposition().pseudoInverse();
  }
  kinematics::Workspace ws;
  VecX psi;
  MatX J, JT_pinv;
  VecX tau_model;
};

TEST(JointForceDeviation, DetectsAGeneralisedForceOnTheRightSegmentAndBothModeNeedsTheSmd) {
  const model::Robot& robot = test::bajo3seg();
  const LoadCellPose pose(robot);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (int k = 0; k < 3; ++k) {
    CollisionOptions o;
    o.combination = DetectorCombination::kJfd;
    CollisionDetector jfd_only(robot, o);
    o.combination = DetectorCombination::kBoth;
    CollisionDetector both(robot, o);
    VecX g = VecX::Zero(6);
    g[2 * k] = 0.03;  // [N m] on theta_k
    for (int i = 0; i < 200; ++i) {
      const double t = i * 0.005;
      VecX tau_lc = pose.tau_model;
      for (int a = 0; a < 9; ++a) tau_lc[a] += noise(rng);
      if (t >= 0.5) tau_lc -= pose.JT_pinv * g;
      jfd_only.update_forces(t, pose.J, tau_lc, pose.tau_model);
      both.update_forces(t, pose.J, tau_lc, pose.tau_model);
    }
    for (int j = 0; j < 3; ++j) {
      const SegmentCollision& s = jfd_only.segments()[static_cast<size_t>(j)];
      EXPECT_EQ(s.collision, j == k) << k << " " << j;
      if (j == k) {
        EXPECT_GT(s.time, 0.5);
        EXPECT_LT(s.time, 0.5 + 0.1);
      }
      EXPECT_TRUE(both.segments()[static_cast<size_t>(j)].jfd_detected == (j == k));
      EXPECT_FALSE(both.segments()[static_cast<size_t>(j)].collision);  // no SMD evidence
    }
  }
}

TEST(JointForceDeviation, TheOnsetOfASlowlyRisingForceIsWhereChiLeftTheQuietBand) {
  // A generalised force on theta_2 rising linearly from 0.5 s to 12 mN m at 1.5 s: chi crosses
  // xi late, so the JFD's Q-window starts well after the force began; with jfd_onset_fraction
  // the onset is the last sample with chi <= 0.5 xi, closer to 0.5 s.
  const model::Robot& robot = test::bajo3seg();
  const LoadCellPose pose(robot);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.002);
  CollisionOptions o;
  o.combination = DetectorCombination::kJfd;
  CollisionDetector window_start(robot, o);
  o.jfd_onset_fraction = 0.5;
  CollisionDetector onset(robot, o);
  o.jfd_onset_extrapolate = true;  // the ramp through (t_f, 0.5 xi) and (t_1, xi) back to 0
  CollisionDetector foot(robot, o);
  for (int i = 0; i < 400; ++i) {
    const double t = i * 0.005;
    VecX tau_lc = pose.tau_model;
    for (int a = 0; a < 9; ++a) tau_lc[a] += noise(rng);
    VecX g = VecX::Zero(6);
    g[2] = 0.012 * std::clamp((t - 0.5) / 1.0, 0.0, 1.0);
    tau_lc -= pose.JT_pinv * g;
    window_start.update_forces(t, pose.J, tau_lc, pose.tau_model);
    onset.update_forces(t, pose.J, tau_lc, pose.tau_model);
    foot.update_forces(t, pose.J, tau_lc, pose.tau_model);
  }
  const SegmentCollision& a = window_start.segments()[1];
  const SegmentCollision& b = onset.segments()[1];
  ASSERT_TRUE(a.jfd_detected && b.jfd_detected);
  EXPECT_EQ(a.jfd_time, b.jfd_time);  // the detection itself is unchanged
  EXPECT_GT(a.jfd_onset_time, 0.58);  // the Q-window opened late (0.605 s)
  EXPECT_GE(b.jfd_onset_time, 0.45);  // 0.545 s
  EXPECT_LT(b.jfd_onset_time, 0.57);
  EXPECT_LT(b.jfd_onset_time, a.jfd_onset_time - 0.04);
  // Extrapolated: t_0 = t_f - f / (1 - f) (t_1 - t_f) = 2 t_f - t_1 at f = 0.5, near the
  // force's true start (0.5 s) on this linear ramp.
  const SegmentCollision& c = foot.segments()[1];
  ASSERT_TRUE(c.jfd_detected);
  EXPECT_EQ(c.jfd_time, a.jfd_time);
  EXPECT_DOUBLE_EQ(c.jfd_onset_time, 2.0 * b.jfd_onset_time - a.jfd_onset_time);
  EXPECT_NEAR(c.jfd_onset_time, 0.5, 0.05);
  EXPECT_LT(std::abs(c.jfd_onset_time - 0.5), std::abs(b.jfd_onset_time - 0.5));
  CollisionOptions bad;
  bad.jfd_onset_extrapolate = true;  // needs the ramp's second point
  EXPECT_THROW(CollisionDetector(robot, bad), InputError);
  bad = CollisionOptions{};
  bad.contact_models = {ContactFrame::kElastic, ContactFrame::kAuto};  // bajo3seg has 3 segments
  try {
    CollisionDetector d(robot, bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("contact_models has 2 entries"), std::string::npos) << e.what();
  }
  bad = CollisionOptions{};
  bad.jfd_onset_fraction = 1.0;
  EXPECT_THROW(CollisionDetector(robot, bad), InputError);
  bad = CollisionOptions{};
  bad.contact.onset_search_s = 1.0;
  bad.contact.onset_search_after_s = 1.0;  // 20 candidates 0.1 s apart: more than kMaxContactOnsets
  EXPECT_THROW(CollisionDetector(robot, bad), InputError);
}

TEST(CollisionDetector, AProximalDetectionTiedWithADistalOneIsAffectedWhenDistalExplains) {
  // Segment 2's generalised force from 0.5 s, segment 1's one load-cell sample (5 ms) later:
  // the detections are within order_tie_s (16 ms), distal first.
  const model::Robot& robot = test::bajo3seg();
  const LoadCellPose pose(robot);
  for (const double explains : {0.6, 0.0}) {
    CollisionOptions o;
    o.combination = DetectorCombination::kJfd;
    o.distal_explains_s = explains;
    CollisionDetector det(robot, o);
    for (int i = 0; i < 200; ++i) {
      const double t = i * 0.005;
      VecX g = VecX::Zero(6);
      if (t >= 0.5) g[2] = 0.03;
      if (t >= 0.505) g[0] = 0.03;
      const VecX tau_lc = pose.tau_model - pose.JT_pinv * g;
      det.update_forces(t, pose.J, tau_lc, pose.tau_model);
    }
    const SegmentCollision& s1 = det.segments()[0];
    const SegmentCollision& s2 = det.segments()[1];
    ASSERT_TRUE(s1.collision && s2.collision);
    ASSERT_GT(s1.time, s2.time);
    ASSERT_LT(s1.time - s2.time, o.order_tie_s);
    EXPECT_EQ(s2.role, SegmentRole::kContact);
    EXPECT_EQ(s1.role, explains > 0.0 ? SegmentRole::kAffected : SegmentRole::kContact) << explains;
  }
}

TEST(Reaction, StopsTheConstrainedSegmentsOrHoldsEverything) {
  const SegmentRole roles[] = {SegmentRole::kAffected, SegmentRole::kContact, SegmentRole::kFree};
  ReactionOptions o;
  Reaction r = plan_reaction(o, roles);
  EXPECT_FALSE(r.hold_all);
  EXPECT_FALSE(r.stop[0]);
  EXPECT_TRUE(r.stop[1]);
  EXPECT_FALSE(r.stop[2]);
  o.stop_affected = true;
  EXPECT_TRUE(plan_reaction(o, roles).stop[0]);
  o.mode = ReactionMode::kHoldAll;
  r = plan_reaction(o, roles);
  EXPECT_TRUE(r.hold_all && r.stop[0] && r.stop[1] && r.stop[2]);
  o.mode = ReactionMode::kNone;
  EXPECT_FALSE(plan_reaction(o, roles).any());
  const SegmentRole free_roles[] = {SegmentRole::kFree, SegmentRole::kFree, SegmentRole::kFree};
  o.mode = ReactionMode::kHoldAll;
  EXPECT_FALSE(plan_reaction(o, free_roles).any());

  // Applying it: the stopped segment keeps its held configuration and gets zero rate.
  const model::Robot& robot = test::bajo3seg();
  o = ReactionOptions{};
  r = plan_reaction(o, roles);
  VecX hold = VecX::Constant(6, 1.0), psi = VecX::Constant(6, 2.0), psi_dot = VecX::Constant(6, 0.5);
  apply_reaction(robot, r, hold, psi, psi_dot);
  for (int i = 0; i < 6; ++i) {
    const bool seg2 = i == 2 || i == 3;
    EXPECT_EQ(psi[i], seg2 ? 1.0 : 2.0);
    EXPECT_EQ(psi_dot[i], seg2 ? 0.0 : 0.5);
  }
}

// A synthetic contact on segment 2 seen by the tracker and by load cells that carry the
// locked-stiffness response (1) of force_location.hpp to a force at the true sigma: the load
// cells' sigma replaces Algorithm 5's, within the fit's resolution, without allocating.
TEST(CollisionDetector, LocatesFromTheLoadCellsWhereTheyObserveTheContact) {
  const model::Robot& robot = test::bajo3seg();
  const double sigma = 3 * length(1) / 7;
  const SyntheticContact c{1, 2.0, sigma};
  const SyntheticRun run = test::chapter4_run({&c, 1}, nullptr);
  for (const bool enabled : {true, false}) {
    CollisionOptions o;
    o.combination = DetectorCombination::kEither;
    o.jfd.model = JfdModel::kFraction;  // tau_r = tau_lc: rho is J^T (tau_model - tau_lc)
    o.force_location.enabled = enabled;
    o.force_location.rate_hz = run.rate_hz;
    // Segment 1's JFD sees segment 2's force first; without the keep rule segment 2's detection
    // explains it (affected), and segment 2 is the only contact, as the load cells' model needs.
    o.proximal_onset_keeps_s = 0.0;
    CollisionDetector det(robot, o);
    ForceLocator model(robot, {});
    kinematics::Workspace ws(robot);
    const VecX tau_model = VecX::Constant(9, -2.0);
    std::vector<VecX> tau_lc(run.t.size());
    std::vector<MatX> J(run.t.size());
    for (size_t i = 0; i < run.t.size(); ++i) {  // prepared outside the allocation scope
      kinematics::forward_kinematics(robot, ws, run.psi[i]);
      J[i] = kinematics::joint_jacobian(robot, ws, run.psi[i]);
      tau_lc[i] = tau_model;
      if (run.t[i] >= c.time) {
        const VecX d = model.predicted_change(1, sigma, Vec3(0.0, 0.4, 0.3), run.psi[i]);
        tau_lc[i] -= J[i].transpose().completeOrthogonalDecomposition().pseudoInverse() * d;
      }
    }
    testing::AllocationScope scope;
    for (size_t i = 0; i < run.t.size(); ++i) {
      det.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
      det.update_forces(run.t[i], run.psi[i], run.psi_dot[i], J[i], tau_lc[i], tau_model);
    }
    EXPECT_EQ(scope.count(), 0u);
    EXPECT_NE(det.segments()[0].role, SegmentRole::kContact);
    const SegmentCollision& s = det.segments()[1];
    ASSERT_TRUE(s.located && s.estimate.valid) << "enabled " << enabled;
    EXPECT_EQ(s.estimate.from_forces, enabled);
    EXPECT_EQ(s.force_estimate.valid, enabled);
    if (enabled) {
      EXPECT_NEAR(s.estimate.sigma, sigma, 1e-3);
      EXPECT_EQ(s.estimate.disk, 3);
      EXPECT_NEAR(s.estimate.sigma_disk, 3 * length(1) / 7, 1e-12);
      EXPECT_GT(s.force_estimate.explained, 0.99);
    } else {  // Algorithm 5's own estimate
      EXPECT_EQ(s.estimate.sigma, s.smd_sigma);
      EXPECT_EQ(s.estimate.disk, s.smd_disk);
    }
  }
}

// The tracker sees segment `seen` deflected (a contact there for its detector), the load cells
// the locked-stiffness response to a force on segment `loaded`.
struct IdentifyCase {
  int seen, loaded;
  int expected;  // the segment in contact afterwards
};

// The load cells' pattern places the contact on segment 3 (identified from the segment the
// tracker saw, which becomes affected) and locates it, without allocating; with identify off
// the tracker's segment keeps the contact. Segment 1 is not observable: a force on segment 2
// stays on segment 1 (nothing compares segment 2's fit with), one on segment 3 moves there
// past segment 2's fit.
TEST(CollisionDetector, TheLoadCellsPlaceAContactOnTheDistalSegmentWhoseForceTheyCarry) {
  const model::Robot& robot = test::bajo3seg();
  for (const IdentifyCase& ic : {IdentifyCase{1, 2, 2}, IdentifyCase{0, 2, 2}, IdentifyCase{0, 1, 0}}) {
    const SyntheticContact c{ic.seen, 2.0, 3 * length(ic.seen) / 7};
    const SyntheticRun run = test::chapter4_run({&c, 1}, nullptr);
    const double sigma = 4 * length(ic.loaded) / 7;
    ForceLocator model(robot, {});
    kinematics::Workspace ws(robot);
    const VecX tau_model = VecX::Constant(9, -2.0);
    std::vector<VecX> tau_lc(run.t.size());
    std::vector<MatX> J(run.t.size());
    for (size_t i = 0; i < run.t.size(); ++i) {
      kinematics::forward_kinematics(robot, ws, run.psi[i]);
      J[i] = kinematics::joint_jacobian(robot, ws, run.psi[i]);
      tau_lc[i] = tau_model;
      if (run.t[i] >= c.time) {
        const VecX d = model.predicted_change(ic.loaded, sigma, Vec3(0.0, 0.2, 0.15), run.psi[i]);
        tau_lc[i] -= J[i].transpose().completeOrthogonalDecomposition().pseudoInverse() * d;
      }
    }
    for (const bool identify : {true, false}) {
      SCOPED_TRACE("seen " + std::to_string(ic.seen) + " loaded " + std::to_string(ic.loaded) +
                   (identify ? " identify" : ""));
      CollisionOptions o;
      o.combination = DetectorCombination::kSmd;  // the detectors fire on the tracker's segment
      o.jfd.model = JfdModel::kFraction;
      o.force_location.rate_hz = run.rate_hz;
      o.force_location.identify = identify;
      CollisionDetector det(robot, o);
      testing::AllocationScope scope;
      for (size_t i = 0; i < run.t.size(); ++i) {
        det.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
        det.update_forces(run.t[i], run.psi[i], run.psi_dot[i], J[i], tau_lc[i], tau_model);
      }
      EXPECT_EQ(scope.count(), 0u);
      const SegmentCollision& seen = det.segments()[static_cast<size_t>(ic.seen)];
      ASSERT_TRUE(seen.smd_detected);
      const int expected = identify ? ic.expected : ic.seen;
      for (int k = 0; k < 3; ++k) {
        const SegmentCollision& s = det.segments()[static_cast<size_t>(k)];
        EXPECT_EQ(s.role == SegmentRole::kContact, k == expected) << k;
        EXPECT_EQ(s.identified, k == expected && expected != ic.seen) << k;
        if (k != ic.seen) {
          EXPECT_FALSE(s.smd_detected) << k;
        }
      }
      if (expected == ic.seen) continue;
      EXPECT_EQ(seen.role, SegmentRole::kAffected);
      EXPECT_FALSE(seen.estimate.valid);
      const SegmentCollision& s = det.segments()[static_cast<size_t>(expected)];
      ASSERT_TRUE(s.collision);
      EXPECT_EQ(s.identified_from, ic.seen);
      EXPECT_GE(s.time, seen.time);
      ASSERT_TRUE(s.located && s.estimate.valid);
      EXPECT_TRUE(s.estimate.from_forces);
      EXPECT_NEAR(s.estimate.sigma, sigma, 1e-3);
      EXPECT_EQ(s.estimate.disk, 4);
      const auto identified = std::find_if(det.events().begin(), det.events().end(), [](const CollisionEvent& e) {
        return e.kind == CollisionEventKind::kIdentified;
      });
      ASSERT_NE(identified, det.events().end());
      EXPECT_EQ(identified->segment, expected);
      EXPECT_LT(identified->value, o.force_location.identify_ratio);
      EXPECT_EQ(std::string(event_kind_name(identified->kind)), "identified");
    }
  }
}

// The load cells' model is one point force: with segment 1 in contact first, segment 2's
// contact is located by Algorithm 5 (segment 1's force would change with it).
TEST(CollisionDetector, WithAnotherSegmentInContactTheLoadCellsDoNotLocate) {
  const model::Robot& robot = test::bajo3seg();
  // The dual contact of ProximalFirstDetectionsAreSeparateContacts (Fig. IV.10).
  SyntheticTracker tracker(tracker_options(5));
  const SyntheticContact cs[] = {{0, 2.0, 3 * length(0) / 7}, {1, 3.0, 4 * length(1) / 7}};
  const SyntheticRun run = test::chapter4_run(cs, &tracker);
  CollisionOptions o;
  o.combination = DetectorCombination::kEither;
  o.jfd.model = JfdModel::kFraction;
  o.force_location.rate_hz = run.rate_hz;
  CollisionDetector det(robot, o);
  ForceLocator model(robot, {});
  kinematics::Workspace ws(robot);
  const VecX tau_model = VecX::Constant(9, -2.0);
  for (size_t i = 0; i < run.t.size(); ++i) {
    kinematics::forward_kinematics(robot, ws, run.psi[i]);
    const MatX J = kinematics::joint_jacobian(robot, ws, run.psi[i]);
    VecX tau_lc = tau_model;
    if (run.t[i] >= cs[1].time) {
      const VecX d = model.predicted_change(1, cs[1].sigma, Vec3(0.0, 0.4, 0.3), run.psi[i]);
      tau_lc -= J.transpose().completeOrthogonalDecomposition().pseudoInverse() * d;
    }
    det.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
    det.update_forces(run.t[i], run.psi[i], run.psi_dot[i], J, tau_lc, tau_model);
  }
  det.finish(run.t.back());
  ASSERT_EQ(det.segments()[0].role, SegmentRole::kContact);
  ASSERT_EQ(det.segments()[1].role, SegmentRole::kContact);
  const SegmentCollision& s = det.segments()[1];
  ASSERT_TRUE(s.located);
  EXPECT_FALSE(s.estimate.from_forces);
  EXPECT_EQ(s.estimate.sigma, s.smd_sigma);
  EXPECT_FALSE(det.segments()[0].estimate.from_forces) << "segment 1: not observable";
}

}  // namespace
}  // namespace tendril::sensing
