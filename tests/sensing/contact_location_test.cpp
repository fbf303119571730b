#include "tendril/sensing/contact_location.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "sensing_test_util.hpp"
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
    estimate_contact_location(L, 7, theta_c, delta_c, window, ContactLocationOptions{}, e);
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

TEST(ContactLocation, TooFewSamplesGiveNoEstimate) {
  std::vector<ContactSample> window(3);
  ContactEstimate e;
  estimate_contact_location(0.05, 7, 1.0, 0.0, window, ContactLocationOptions{}, e);
  EXPECT_FALSE(e.valid);
}

}  // namespace
}  // namespace tendril::sensing
