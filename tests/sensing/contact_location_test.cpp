#include "tendril/sensing/contact_location.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sensing_test_util.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/sensing/screw.hpp"

namespace tendril::sensing {
namespace {

double length(int k) {
  const model::Robot& r = test::bajo3seg();
  return r.stage(r.segment_stages()[static_cast<size_t>(k)]).segment.length;
}

TEST(ContactLocation, ExactIsaDataGiveTheExactDiskAndSigma) {
  // r_bar from the constrained model itself at a sigma between disks: Algorithm 5 must pick
  // the nearest disk and the refinement must land on sigma.
  const double L = 0.049, theta_c = 1.1, delta_c = 0.4;
  for (double frac : {0.2, 0.37, 0.55, 0.66, 0.9}) {
    const double sigma_true = frac * L;
    std::vector<ContactSample> window;
    for (int i = 0; i < 63; ++i) {
      ContactSample s;
      s.theta = theta_c - 0.0015 * i;
      s.delta = delta_c + 0.002 * i;
      s.theta_dot = -0.19;
      s.delta_dot = 0.25;
      Vec3 p, v, w;
      segment_model_twist(L, sigma_true, theta_c, delta_c, s.theta, s.delta, s.theta_dot,
                          s.delta_dot, p, v, w);
      s.r_sensed = screw_axis(p, v, w).r;
      window.push_back(s);
    }
    ContactEstimate e;
    ContactLocationOptions a2;
    a2.frame = ContactFrame::kBase;  // the data follow A2
    estimate_contact_location(L, 7, theta_c, delta_c, window, a2, e);
    ASSERT_TRUE(e.valid);
    EXPECT_EQ(e.disk, static_cast<int>(std::lround(frac * 7))) << frac;
    EXPECT_NEAR(e.sigma, sigma_true, 1e-4 * L) << frac;
    EXPECT_LT(e.mean_smd_min, 1e-6);
    EXPECT_EQ(e.num_disks, 8);
  }
}

TEST(ContactLocation, FindsTheDiskOnNoiseFreeSyntheticDataOfEverySegment) {
  // Whole pipeline (poses -> filter -> SMD -> detection -> Algorithm 5) on exact poses of
  // the model with a contact at disk j: disk within +-1 and sigma within 5 % of L.
  for (int k = 0; k < 3; ++k) {
    for (int disk = 1; disk <= 7; ++disk) {
      const double L = length(k);
      const SyntheticContact c{k, 2.0 + 0.1 * disk, disk * L / 7.0};
      const SyntheticRun run = test::chapter4_run({&c, 1}, nullptr);
      CollisionOptions o;
      o.smd.tracker = TrackerErrorModel{0.0, 0.0, 0.0, 0.0};  // a perfect tracker: epsilon = floor
      o.contact.frame = ContactFrame::kBase;  // the synthetic contact follows A2 in the base frame
      CollisionDetector det(test::bajo3seg(), o);
      test::feed(det, run);
      const SegmentCollision& s = det.segments()[static_cast<size_t>(k)];
      ASSERT_TRUE(s.collision) << "segment " << k << " disk " << disk;
      ASSERT_TRUE(s.located && s.estimate.valid) << "segment " << k << " disk " << disk;
      EXPECT_LE(std::abs(s.estimate.disk - disk), 1) << "segment " << k << " disk " << disk;
      EXPECT_NEAR(s.estimate.sigma, c.sigma, 0.05 * L) << "segment " << k << " disk " << disk;
      EXPECT_GT(s.estimate.sigma_std, 0.0);
    }
  }
}

TEST(ContactLocation, TheDetectorUsesEachSegmentsOwnContactModel) {
  // CollisionOptions::contact_models: segment 2's contact is located with segment 2's entry,
  // whatever contact.frame says.
  const double L = length(1);
  const SyntheticContact c{1, 2.4, 3 * L / 7.0};
  const SyntheticRun run = test::chapter4_run({&c, 1}, nullptr);
  for (ContactFrame mine : {ContactFrame::kBase, ContactFrame::kElastic}) {
    CollisionOptions o;
    o.smd.tracker = TrackerErrorModel{0.0, 0.0, 0.0, 0.0};
    o.contact.frame = ContactFrame::kWorld;  // overridden per segment
    const ContactFrame other = mine == ContactFrame::kBase ? ContactFrame::kElastic : ContactFrame::kBase;
    o.contact_models = {other, mine, other};
    CollisionDetector det(test::bajo3seg(), o);
    test::feed(det, run);
    const SegmentCollision& s = det.segments()[1];
    ASSERT_TRUE(s.located && s.estimate.valid) << contact_frame_name(mine);
    EXPECT_EQ(s.estimate.frame, mine);
  }
}

// A sample whose base moves in M (rotation and translation) and whose command moves.
ContactSample moving_sample(double tau) {
  ContactSample s;
  s.theta_dot = -0.21;
  s.delta_dot = 0.33;
  s.theta = 1.05 + s.theta_dot * tau;
  s.delta = 0.45 + s.delta_dot * tau;
  s.w_MB = Vec3(0.12, -0.2, 0.07);
  s.v_MB = Vec3(0.004, 0.011, -0.003);
  const Mat3 R0 = math::exp_so3(Vec3(0.3, -0.5, 0.2));
  s.R_MB = math::exp_so3(s.w_MB * tau) * R0;  // R' = [w]x R with w in M
  s.p_MB = Vec3(0.01, -0.02, 0.05) + s.v_MB * tau;
  return s;
}

ContactSample contact_instant() {
  ContactSample c = moving_sample(-0.3);
  c.theta = 1.12;
  c.delta = 0.38;
  return c;
}

TEST(ContactLocation, WorldModelTwistMatchesFiniteDifferencesOfItsPose) {
  // The kWorld model's v and w (closed form: proximal arc rates from q', bend-vector remainder,
  // composed twists) against central differences of its own pose X_BG(t) along the sample's
  // base motion and command; also kBase and the free segment, and sigma = L.
  const double L = 0.049, h = 1e-6;
  const ContactSample at = contact_instant();
  for (ContactFrame frame :
       {ContactFrame::kWorld, ContactFrame::kNormal, ContactFrame::kElastic, ContactFrame::kBase}) {
    for (double frac : {0.0, 0.15, 0.43, 0.71, 1.0}) {
      Pose X, Xm, Xp;
      Vec3 v, w;
      contact_model_isa(L, frac * L, at, moving_sample(0.0), frame, &X, &v, &w);
      contact_model_isa(L, frac * L, at, moving_sample(-h), frame, &Xm);
      contact_model_isa(L, frac * L, at, moving_sample(h), frame, &Xp);
      const Vec3 v_fd = (Xp.p - Xm.p) / (2.0 * h);
      const Vec3 w_fd = math::log_so3(Xp.R * Xm.R.transpose()) / (2.0 * h);
      const std::string what = std::string(contact_frame_name(frame)) + " sigma/L " + std::to_string(frac);
      EXPECT_LT((v - v_fd).norm(), 1e-7 + 1e-6 * v.norm()) << what;
      EXPECT_LT((w - w_fd).norm(), 1e-7 + 1e-6 * w.norm()) << what;
      EXPECT_GT(w.norm(), 0.05) << what;  // the test moves something
    }
  }
}

TEST(ContactLocation, WorldModelKeepsTheContactPointOnTheObstacleAndReducesToA2) {
  const double L = 0.049;
  const ContactSample at = contact_instant();
  for (double frac : {0.2, 0.5, 0.8, 1.0}) {
    const double sigma = frac * L;
    const Vec3 P = at.R_MB * kinematics::segment_frame_at(L, at.theta, at.delta, sigma).p + at.p_MB;
    // At the contact instant the model is the commanded arc (continuity at t_c).
    Pose X_at, X_free;
    contact_model_isa(L, sigma, at, at, ContactFrame::kWorld, &X_at);
    X_free = kinematics::segment_pose(L, at.theta, at.delta);
    EXPECT_LT((X_at.p - X_free.p).norm(), 1e-12) << frac;
    EXPECT_LT((X_at.R - X_free.R).norm(), 1e-12) << frac;
    // Later, with the base moved: the proximal arc's point at sigma lies on the line from the
    // base to the world-fixed contact point (the chord points at it).
    const ContactSample s = moving_sample(0.2);
    const Vec3 q = s.R_MB.transpose() * (P - s.p_MB);
    Pose X;
    Vec3 v, w;
    contact_model_isa(L, sigma, at, s, ContactFrame::kWorld, &X, &v, &w);
    const Vec3 chord_q = q.normalized();
    const double beta_p = 2.0 * std::atan2(std::hypot(q.x(), q.y()), q.z());
    const double delta_p = std::atan2(-q.y(), q.x());
    const Vec3 c = kinematics::segment_pose(sigma, model::kTheta0 - beta_p, delta_p).p;
    EXPECT_LT((c.normalized() - chord_q).norm(), 1e-9) << frac;
  }
  // A base at rest at the identity and delta = delta_c: kWorld is A2 (kBase).
  ContactSample rest;
  rest.theta = 1.1;
  rest.delta = 0.4;
  for (double frac : {0.0, 0.3, 0.6, 0.9}) {
    ContactSample s = rest;
    s.theta = 0.98;
    s.theta_dot = -0.2;
    const Vec3 r_w = contact_model_isa(L, frac * L, rest, s, ContactFrame::kWorld);
    const Vec3 r_b = contact_model_isa(L, frac * L, rest, s, ContactFrame::kBase);
    EXPECT_LT((r_w - r_b).norm(), 1e-12) << frac;
  }
}

TEST(ContactLocation, WorldFixedModelDataWithAMovingBaseGiveTheExactDiskAndSigma) {
  // r_bar from the kWorld / kElastic model with the base moving: that model finds sigma (kAuto
  // picks kElastic for its data), A2 does not fit.
  const double L = 0.049;
  const ContactSample at = contact_instant();
  // (Not near sigma = L: where the remainder straightens, |u_r| = 0, J has a kink and the
  // parabolic steps slow down.)
  for (ContactFrame data : {ContactFrame::kWorld, ContactFrame::kElastic}) {
    for (double frac : {0.2, 0.55, 0.75}) {
      const double sigma_true = frac * L;
      const std::string what = std::string(contact_frame_name(data)) + " " + std::to_string(frac);
      std::vector<ContactSample> window;
      for (int i = 0; i < 63; ++i) {
        ContactSample s = moving_sample(0.008 * i);
        s.r_sensed = contact_model_isa(L, sigma_true, at, s, data);
        window.push_back(s);
      }
      ContactEstimate e;
      ContactLocationOptions o;  // kAuto for the elastic data
      if (data == ContactFrame::kWorld) o.frame = ContactFrame::kWorld;
      o.refine_steps = 12;  // J is less parabolic than under A2: more steps to reach 1e-4 L
      estimate_contact_location(L, 7, at, window, o, e);
      ASSERT_TRUE(e.valid);
      EXPECT_EQ(e.frame, data) << what;
      EXPECT_EQ(e.disk, static_cast<int>(std::lround(frac * 7))) << what;
      EXPECT_NEAR(e.sigma, sigma_true, 1e-4 * L) << what;
      EXPECT_LT(e.mean_smd_min, 1e-6) << what;
      ContactLocationOptions a2;
      a2.frame = ContactFrame::kBase;
      ContactEstimate e2;
      estimate_contact_location(L, 7, at, window, a2, e2);
      EXPECT_GT(e2.mean_smd_min, 1e-4) << what;  // the base-frame model cannot explain it
    }
  }
}

TEST(ContactLocation, ExcludeFreeKeepsD0InTheTableButNotInTheEstimate) {
  // Data of the free segment (sigma = 0): the reference's Algorithm 5 picks d0; with
  // exclude_free (the detector already classified the segment in contact) the estimate is the
  // best of d1 ... dN, with the same table, for each model and for the instant's search.
  const double L = 0.049;
  const ContactSample at = contact_instant();
  std::vector<ContactSample> window;
  for (int i = 0; i < 63; ++i) {
    ContactSample s = moving_sample(0.008 * i);
    s.r_sensed = contact_model_isa(L, 0.0, at, s, ContactFrame::kBase);
    window.push_back(s);
  }
  for (ContactFrame frame : {ContactFrame::kAuto, ContactFrame::kBase, ContactFrame::kElastic}) {
    const std::string what = contact_frame_name(frame);
    ContactLocationOptions o;
    o.frame = frame;
    ContactEstimate with_d0, without_d0;
    estimate_contact_location(L, 7, at, window, o, with_d0);
    o.exclude_free = true;
    estimate_contact_location(L, 7, at, window, o, without_d0);
    ASSERT_TRUE(with_d0.valid && without_d0.valid) << what;
    EXPECT_EQ(with_d0.disk, 0) << what;
    EXPECT_LT(with_d0.mean_smd_min, 1e-9) << what;
    EXPECT_GE(without_d0.disk, 1) << what;
    EXPECT_EQ(without_d0.mean_smd[0], with_d0.mean_smd[0]) << what;  // d0 stays in the table
    double best = std::numeric_limits<double>::infinity();
    for (int j = 1; j <= 7; ++j) best = std::min(best, without_d0.mean_smd[static_cast<size_t>(j)]);
    EXPECT_EQ(without_d0.mean_smd[static_cast<size_t>(without_d0.disk)], best) << what;
    EXPECT_GT(best, 1e-5) << what;  // no contact disk explains free motion
    // The refinement keeps to the bracket of the discrete minimum, which for d1 reaches down to
    // sigma = 0: a contact at the base disk is still a contact.
    EXPECT_GE(without_d0.sigma, L * (without_d0.disk - 1) / 7.0 - 1e-12) << what;
    EXPECT_LE(without_d0.sigma, L * (without_d0.disk + 1) / 7.0 + 1e-12) << what;
    EXPECT_LE(without_d0.mean_smd_min, best) << what;
    // The instant's search: two candidates, d0 no candidate in either.
    const ContactSample onsets[2] = {at, window[4]};
    ContactEstimate searched;
    estimate_contact_location_and_instant(L, 7, onsets, window, o, searched);
    ASSERT_TRUE(searched.valid) << what;
    EXPECT_GE(searched.disk, 1) << what;
  }
}

TEST(ContactLocation, ElasticModelStartsAtTheContactShapeAndPivotsLikeABeam) {
  // Base at rest, bending on in the contact plane by a small increment dbeta: the elastic
  // model (the point at sigma held, proximal curvature increment linear in sigma - s, total bend
  // fixed) moves the end disk as A2 with its pivot at
  // sigma' = L - (L - sigma/2)(L - sigma)/(L - 3 sigma/4): same orientation, same position to
  // O(dbeta^2); A2 at sigma itself is a different motion (the bias one disk proximal).
  const double L = 0.049, theta_c = 1.2, delta_c = 0.3, dbeta = 1e-4;
  ContactSample at;
  at.theta = theta_c;
  at.delta = delta_c;
  for (double frac : {0.3, 0.5, 0.7}) {
    const double sigma = frac * L;
    const std::string what = std::to_string(frac);
    // At the contact instant the model is the contact shape (the free segment at theta_c).
    Pose X_c, X_free;
    contact_model_isa(L, sigma, at, at, ContactFrame::kElastic, &X_c);
    contact_model_isa(L, 0.0, at, at, ContactFrame::kBase, &X_free);
    EXPECT_LT((X_c.p - X_free.p).norm(), 1e-12) << what;
    EXPECT_LT((X_c.R - X_free.R).norm(), 1e-12) << what;
    ContactSample s = at;
    s.theta = theta_c - dbeta;
    Pose X_e, X_p, X_a2;
    contact_model_isa(L, sigma, at, s, ContactFrame::kElastic, &X_e);
    const double sigma_pivot = L - (L - 0.5 * sigma) * (L - sigma) / (L - 0.75 * sigma);
    contact_model_isa(L, sigma_pivot, at, s, ContactFrame::kBase, &X_p);
    contact_model_isa(L, sigma, at, s, ContactFrame::kBase, &X_a2);
    const double step = (X_e.p - X_c.p).norm();
    EXPECT_GT(step, 0.1 * dbeta * L) << what;
    EXPECT_LT((X_e.p - X_p.p).norm(), 0.02 * step) << what;
    EXPECT_LT(math::log_so3(X_e.R * X_p.R.transpose()).norm(), 1e-3 * dbeta) << what;
    EXPECT_GT((X_e.p - X_a2.p).norm(), 0.05 * step) << what;
  }
}

TEST(ContactLocation, TheContactInstantSearchedWithTheDiskRecoversALateAssumedInstant) {
  // Elastic world-fixed data of a contact made at tau = 0 on a segment whose base and command
  // move; the detector assumes the contact 0.4 s late (the held point is then taken off the rod).
  // Algorithm 5 at the assumed instant misses the disk; the joint search over the disk and
  // instants every 0.1 s up to 0.8 s before the assumed one picks the true instant, the disk
  // and sigma.
  const double L = 0.049, late = 0.4;
  // The base turns and moves three times as fast as in moving_sample (a proximal segment
  // yielding under the contact).
  auto sample = [](double tau) {
    ContactSample s = moving_sample(0.0);
    s.w_MB *= 3.0;
    s.v_MB *= 3.0;
    s.theta += s.theta_dot * tau;
    s.delta += s.delta_dot * tau;
    s.R_MB = math::exp_so3(s.w_MB * tau) * s.R_MB;
    s.p_MB += s.v_MB * tau;
    return s;
  };
  for (double frac : {2.0 / 7.0, 3.0 / 7.0}) {  // (distal disks are found from the wrong instant too)
    const std::string what = std::to_string(frac);
    const double sigma_true = frac * L;
    const ContactSample truth = sample(0.0);
    std::vector<ContactSample> window;
    for (int i = 0; i < 63; ++i) {
      ContactSample s = sample(late + 0.26 + 0.008 * i);  // after the assumed instant's transient
      s.r_sensed = contact_model_isa(L, sigma_true, truth, s, ContactFrame::kElastic);
      window.push_back(s);
    }
    std::vector<ContactSample> onsets;
    for (int j = 0; j <= 8; ++j) onsets.push_back(sample(late - 0.1 * j));
    ContactLocationOptions o;  // kAuto
    ContactEstimate at_assumed;
    estimate_contact_location(L, 7, onsets[0], window, o, at_assumed);
    ASSERT_TRUE(at_assumed.valid);
    EXPECT_GT(std::abs(at_assumed.disk - std::lround(frac * 7)), 1) << what << ": " << at_assumed.disk;  // the old rule fails
    ContactEstimate joint;
    estimate_contact_location_and_instant(L, 7, onsets, window, o, joint);
    ASSERT_TRUE(joint.valid);
    EXPECT_EQ(joint.onset, 4) << what;  // 0.4 s before the assumed instant
    EXPECT_EQ(joint.frame, ContactFrame::kElastic) << what;
    EXPECT_EQ(joint.disk, std::lround(frac * 7)) << what;
    EXPECT_NEAR(joint.sigma, sigma_true, 0.01 * L) << what;
    EXPECT_LT(joint.mean_smd_min, 1e-6) << what;
    // One candidate, or the right instant first: the same as Algorithm 5 at that instant.
    ContactEstimate one, direct;
    estimate_contact_location_and_instant(L, 7, std::span<const ContactSample>(onsets.data() + 4, 1), window, o, one);
    estimate_contact_location(L, 7, onsets[4], window, o, direct);
    EXPECT_EQ(one.disk, direct.disk) << what;
    EXPECT_EQ(one.sigma, direct.sigma) << what;
    EXPECT_EQ(one.onset, 0) << what;
  }
}

TEST(ContactLocation, TableMatchesThePerSampleModelWithTheBaseAtRestOrMoving) {
  // The estimator computes the proximal arc once per guess when every sample carries the same
  // base pose and twist; its table must be the mean |r_j(t) - r_bar(t)| of the model evaluated
  // sample by sample (contact_model_isa), for a base at rest away from the identity, at the
  // identity, and (the per-sample path) moving; each model alone and kAuto.
  const double L = 0.049;
  for (int base = 0; base < 3; ++base) {
    ContactSample at = contact_instant();
    if (base == 1) {
      at.v_MB = at.w_MB = Vec3::Zero();
    } else if (base == 2) {
      at = ContactSample{};
      at.theta = 1.12;
      at.delta = 0.38;
    }
    std::vector<ContactSample> window;
    for (int i = 0; i < 40; ++i) {
      ContactSample s = moving_sample(0.008 * i);
      if (base > 0) {  // the base of the contact instant, at rest
        s.R_MB = at.R_MB;
        s.p_MB = at.p_MB;
        s.v_MB = s.w_MB = Vec3::Zero();
      }
      s.r_sensed = contact_model_isa(L, 0.4 * L, at, s, ContactFrame::kElastic) +
                   Vec3(1e-5 * std::sin(1.3 * i), 1e-5 * std::cos(0.7 * i), 2e-5 * std::sin(0.3 * i));
      window.push_back(s);
    }
    for (ContactFrame frame :
         {ContactFrame::kWorld, ContactFrame::kNormal, ContactFrame::kElastic, ContactFrame::kBase, ContactFrame::kAuto}) {
      const std::string what = std::to_string(base) + " " + contact_frame_name(frame);
      ContactLocationOptions o;
      o.frame = frame;
      ContactEstimate e;
      estimate_contact_location(L, 7, at, window, o, e);
      ASSERT_TRUE(e.valid) << what;
      if (frame != ContactFrame::kAuto) {
        EXPECT_EQ(e.frame, frame) << what;
      }
      for (int j = 0; j <= 7; ++j) {
        double mu = 0.0;
        for (const ContactSample& s : window) {
          mu += (contact_model_isa(L, L * j / 7, at, s, e.frame) - s.r_sensed).norm();
        }
        mu /= static_cast<double>(window.size());
        EXPECT_NEAR(e.mean_smd[static_cast<size_t>(j)], mu, 1e-12 * mu) << what << " disk " << j;
      }
      double mu_at = 0.0;  // the mean SMD reported at the refined sigma
      for (const ContactSample& s : window) {
        mu_at += (contact_model_isa(L, e.sigma, at, s, e.frame) - s.r_sensed).norm();
      }
      EXPECT_NEAR(e.mean_smd_min, mu_at / static_cast<double>(window.size()), 1e-12 * e.mean_smd_min) << what;
    }
  }
}

TEST(ContactLocation, AutoGivesTheKeptModelsEstimateExactly) {
  // kAuto searches A2, then the elastic model, whose guesses stop early once they can neither be
  // its minimum nor make it win (and are completed when it wins): the estimate must be, bit for
  // bit, the one of the kept model searched alone, whichever model wins, with the base at rest
  // and moving.
  const double L = 0.049;
  for (ContactFrame data : {ContactFrame::kBase, ContactFrame::kElastic}) {
    for (bool moving : {false, true}) {
      for (double frac : {0.3, 0.6}) {
        for (bool exclude_free : {false, true}) {  // also with d0 left out of the estimate
          const std::string what = std::string(contact_frame_name(data)) +
                                   (moving ? " moving " : " at rest ") + std::to_string(frac) +
                                   (exclude_free ? " without d0" : "");
          ContactSample at = contact_instant();
          if (!moving) { at.v_MB = at.w_MB = Vec3::Zero(); }
          std::vector<ContactSample> window;
          for (int i = 0; i < 50; ++i) {
            ContactSample s = moving_sample(0.008 * i);
            if (!moving) {
              s.R_MB = at.R_MB;
              s.p_MB = at.p_MB;
              s.v_MB = s.w_MB = Vec3::Zero();
            }
            s.r_sensed =
                contact_model_isa(L, frac * L, at, s, data) +
                Vec3(2e-5 * std::sin(1.3 * i), 2e-5 * std::cos(0.7 * i), 3e-5 * std::sin(0.3 * i));
            window.push_back(s);
          }
          ContactLocationOptions o;
          o.exclude_free = exclude_free;
          ContactEstimate automatic, alone;
          estimate_contact_location(L, 7, at, window, o, automatic);
          ASSERT_TRUE(automatic.valid) << what;
          EXPECT_EQ(automatic.frame, data) << what;  // both branches of kAuto are exercised
          o.frame = automatic.frame;
          estimate_contact_location(L, 7, at, window, o, alone);
          EXPECT_EQ(automatic.disk, alone.disk) << what;
          EXPECT_EQ(automatic.sigma, alone.sigma) << what;
          EXPECT_EQ(automatic.sigma_std, alone.sigma_std) << what;
          EXPECT_EQ(automatic.mean_smd_min, alone.mean_smd_min) << what;
          for (int j = 0; j <= 7; ++j) {
            EXPECT_EQ(automatic.mean_smd[static_cast<size_t>(j)],
                      alone.mean_smd[static_cast<size_t>(j)])
                << what << " " << j;
          }
        }
      }
    }
  }
}

TEST(ContactLocation, TheFreeSegmentIsTheKinematicsArc) {
  // d0 (sigma = 0) is the free segment: the pose, twist and ISA point of
  // kinematics::segment_pose_jacobian, which the models call (inline, from its header)
  // (straight, small-bend series and large bends).
  const double L = 0.049;
  for (double theta : {model::kTheta0, model::kTheta0 - 0.03, 1.2, 0.6}) {
    ContactSample s;
    s.theta = theta;
    s.delta = 0.7;
    s.theta_dot = -0.25;
    s.delta_dot = 0.4;
    Pose X, X_k;
    Vec3 v, w;
    const Vec3 r = contact_model_isa(L, 0.0, s, s, ContactFrame::kBase, &X, &v, &w);
    Mat62 J;
    kinematics::segment_pose_jacobian(L, theta, s.delta, X_k, J);
    const Vec6 V = J * Vec2(s.theta_dot, s.delta_dot);
    EXPECT_LT((X.p - X_k.p).norm(), 1e-15) << theta;
    EXPECT_LT((X.R - X_k.R).norm(), 1e-15) << theta;
    EXPECT_LT((v - V.head<3>()).norm(), 1e-15) << theta;
    EXPECT_LT((w - V.tail<3>()).norm(), 1e-15) << theta;
    if (theta != model::kTheta0) {
      EXPECT_LT((r - screw_axis(X_k.p, V.head<3>(), V.tail<3>()).r).norm(), 1e-14) << theta;
    }
  }
}

TEST(ContactLocation, TooFewSamplesGiveNoEstimate) {
  std::vector<ContactSample> window(3);
  ContactEstimate e;
  estimate_contact_location(0.05, 7, 1.0, 0.0, window, ContactLocationOptions{}, e);
  EXPECT_FALSE(e.valid);
}

}  // namespace
}  // namespace tendril::sensing
