#include "tendril/sensing/collision_log.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "sensing_test_util.hpp"
#include "tendril/model/error.hpp"

namespace tendril::sensing {
namespace {

CollisionLog log_of(const SyntheticRun& run) {
  CollisionLog log;
  log.t = run.t;
  log.psi = run.psi;
  for (size_t i = 0; i < run.t.size(); ++i) {
    log.base.push_back(run.base[i][0]);
    log.end.push_back(run.end[i]);
  }
  return log;
}

std::string csv_of(const SyntheticRun& run) {
  std::ostringstream out;
  write_collision_log(test::bajo3seg(), log_of(run), out);
  return out.str();
}

// The text of a small valid log (the first rows of a free run) with cell `column` of row
// `line` (both 1-based, header = line 1) replaced; column 0 replaces the whole row.
std::string small_log_with(int line, int column, const std::string& replacement) {
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  std::istringstream in(csv_of(run));
  std::ostringstream out;
  std::string row;
  for (int i = 1; i <= 6 && std::getline(in, row); ++i) {
    if (i == line && column == 0) row = replacement;
    if (i == line && column > 0) {
      std::vector<std::string> cells;
      std::stringstream ss(row);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      cells[static_cast<size_t>(column - 1)] = replacement;
      row.clear();
      for (size_t c = 0; c < cells.size(); ++c) row += (c ? "," : "") + cells[c];
    }
    out << row << '\n';
  }
  return out.str();
}

std::string error_of(const std::string& text) {
  std::istringstream in(text);
  try {
    read_collision_log(test::bajo3seg(), in, "log.csv");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CollisionLog, AnalyzerReadsAGeneratedLogAndFindsTheContact) {
  SyntheticTracker tracker{SyntheticTrackerOptions{}};
  const SyntheticContact contact{1, 2.5, 4.0 / 7.0 * 0.049};
  const SyntheticRun run = test::chapter4_run({&contact, 1}, &tracker);
  std::istringstream in(csv_of(run));
  const CollisionLog log = read_collision_log(test::bajo3seg(), in, "generated.csv");
  ASSERT_EQ(log.t.size(), run.t.size());
  EXPECT_NEAR(log.rate_hz, 125.0, 1e-6);
  CollisionOptions o;
  o.contact.frame = ContactFrame::kBase;  // the synthetic contact follows A2 in the base frame
  const CollisionAnalysis a = analyze_collision_log(test::bajo3seg(), log, o);
  ASSERT_EQ(a.segments.size(), 3u);
  EXPECT_FALSE(a.segments[0].collision.collision);
  EXPECT_FALSE(a.segments[2].collision.collision);
  const SegmentCollision& c = a.segments[1].collision;
  ASSERT_TRUE(c.collision);
  EXPECT_GT(c.time, 2.5);
  EXPECT_LT(c.time, 2.5 + 0.6);
  EXPECT_EQ(c.role, SegmentRole::kContact);
  ASSERT_TRUE(c.located && c.estimate.valid);
  EXPECT_LE(std::abs(c.estimate.disk - 4), 1);
  EXPECT_GT(a.segments[1].smd.samples, 100);
}

TEST(CollisionLog, OnlineAndOfflinePathsAgree) {
  // The analyser is the online detector run over the file: the same detection instants.
  SyntheticTracker tracker{SyntheticTrackerOptions{}};
  const SyntheticContact contact{0, 2.2, 3.0 / 7.0 * 0.05};
  const SyntheticRun run = test::chapter4_run({&contact, 1}, &tracker);
  CollisionDetector online(test::bajo3seg(), CollisionOptions{});
  test::feed(online, run);
  std::istringstream in(csv_of(run));
  const CollisionAnalysis a = analyze_collision_log(
      test::bajo3seg(), read_collision_log(test::bajo3seg(), in, "x.csv"), CollisionOptions{});
  ASSERT_TRUE(online.segments()[0].collision);
  EXPECT_NEAR(a.segments[0].collision.time, online.segments()[0].time, 1e-9);
  EXPECT_NEAR(a.segments[0].collision.estimate.sigma, online.segments()[0].estimate.sigma, 1e-5);
}

TEST(CollisionLog, AWrittenLogReadsBackToTheSameSamples) {
  SyntheticTracker tracker{SyntheticTrackerOptions{}};
  const SyntheticRun run = test::chapter4_run({}, &tracker);
  CollisionLog log = log_of(run);
  log.has_forces = log.has_model_forces = true;
  for (size_t i = 0; i < run.t.size(); ++i) {
    log.tau_lc.push_back(VecX::Constant(9, -1.5 + 1e-3 * static_cast<double>(i)));
    log.tau_model.push_back(VecX::Constant(9, -1.4));
  }
  std::ostringstream out;
  write_collision_log(test::bajo3seg(), log, out);
  std::istringstream in(out.str());
  const CollisionLog back = read_collision_log(test::bajo3seg(), in, "round.csv");
  ASSERT_EQ(back.t.size(), log.t.size());
  ASSERT_TRUE(back.has_forces && back.has_model_forces);
  for (size_t i = 0; i < log.t.size(); ++i) {
    EXPECT_EQ(back.t[i], log.t[i]);
    EXPECT_EQ((back.psi[i] - log.psi[i]).norm(), 0.0);
    EXPECT_LT((back.base[i].p - log.base[i].p).norm(), 1e-15);
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_LT((back.end[i][k].R - log.end[i][k].R).norm(), 1e-14);
    }
    EXPECT_EQ((back.tau_lc[i] - log.tau_lc[i]).norm(), 0.0);
  }
}

TEST(CollisionLog, BadNumberNamesLineAndColumn) {
  const std::string text = small_log_with(4, 2, "abc");
  const std::string e = error_of(text);
  EXPECT_NE(e.find("log.csv:4:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("seg1.theta"), std::string::npos) << e;
  EXPECT_NE(e.find("'abc' is not a number"), std::string::npos) << e;
}

TEST(CollisionLog, ShortRowNamesLineAndColumn) {
  const std::string e = error_of(small_log_with(3, 0, "0.008,1.2,0"));
  EXPECT_NE(e.find("log.csv:3:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 35 values, got 3"), std::string::npos) << e;
}

TEST(CollisionLog, UnknownAndMissingColumnsAreRejected) {
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  std::string text = csv_of(run);
  const std::string bad = "time,seg1.thetta" + text.substr(text.find(','+ std::string("seg1.delta")));
  std::string e = error_of(bad);
  EXPECT_NE(e.find("log.csv:1:2: unknown column 'seg1.thetta'"), std::string::npos) << e;
  e = error_of("time,seg1.theta\n0,1\n");
  EXPECT_NE(e.find("missing column 'seg1.delta'"), std::string::npos) << e;
}

TEST(CollisionLog, TimeMustIncreaseAndQuaternionsBeUnit) {
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  std::istringstream in(csv_of(run));
  std::string header, r1, r2;
  std::getline(in, header);
  std::getline(in, r1);
  std::getline(in, r2);
  std::string e = error_of(header + "\n" + r1 + "\n" + r1 + "\n");
  EXPECT_NE(e.find("log.csv:3:1: time must increase"), std::string::npos) << e;
  // base.qw is column 1 + 6 + 4 = 11.
  std::vector<std::string> cells;
  std::stringstream ss(r2);
  for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  cells[10] = "3";
  std::string row;
  for (size_t i = 0; i < cells.size(); ++i) row += (i ? "," : "") + cells[i];
  e = error_of(header + "\n" + r1 + "\n" + row + "\n");
  EXPECT_NE(e.find("log.csv:3:11: quaternion base.q*"), std::string::npos) << e;
}

}  // namespace
}  // namespace tendril::sensing
