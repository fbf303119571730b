// Shape estimation and stiffness imaging on synthetic scans with known answers.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "tendril/sensing/mapping.hpp"

namespace tendril::sensing {
namespace {

double bump(double u, double v) { return 2e-3 * std::sin(u / 5e-3) * std::cos(v / 7e-3); }

std::vector<Vec4> scattered(int n, std::uint64_t seed, double (*h)(double, double)) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-0.01, 0.01);
  std::vector<Vec4> pts;
  for (int i = 0; i < n; ++i) {
    const double u = uni(rng), v = uni(rng);
    pts.emplace_back(u, v, h(u, v), 0.1);
  }
  return pts;
}

TEST(ThinPlateSpline, ReproducesAPlaneExactlyAndInterpolatesItsPoints) {
  const auto plane = [](double u, double v) { return 0.004 + 0.3 * u - 0.7 * v; };
  std::vector<Vec4> pts = scattered(40, 3, +[](double u, double v) { return 0.004 + 0.3 * u - 0.7 * v; });
  const ThinPlateSpline s(pts, 0.0);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> uni(-0.012, 0.012);
  for (int i = 0; i < 50; ++i) {
    const double u = uni(rng), v = uni(rng);
    EXPECT_NEAR(s(u, v), plane(u, v), 1e-10);
  }
  std::vector<Vec4> curved = scattered(60, 5, bump);
  const ThinPlateSpline c(curved, 0.0);
  for (const Vec4& p : curved) EXPECT_NEAR(c(p.x(), p.y()), p.z(), 1e-10);
}

TEST(ThinPlateSpline, ApproximatesASmoothSurfaceBetweenDensePoints) {
  const std::vector<Vec4> pts = scattered(300, 7, bump);
  const ThinPlateSpline s(pts, 0.0);
  double worst = 0.0;
  for (int i = 0; i <= 20; ++i) {
    for (int j = 0; j <= 20; ++j) {
      const double u = -0.008 + 0.0008 * i, v = -0.008 + 0.0008 * j;
      worst = std::max(worst, std::abs(s(u, v) - bump(u, v)));
    }
  }
  EXPECT_LT(worst, 20e-6);  // 1 % of the 2 mm amplitude
}

TEST(ThinPlateSpline, RejectsTooFewCollinearOrRepeatedPoints) {
  std::vector<Vec4> two = {Vec4(0, 0, 0, 0), Vec4(1e-3, 0, 0, 0)};
  EXPECT_THROW(ThinPlateSpline(two, 0.0), InputError);
  std::vector<Vec4> line = {Vec4(0, 0, 0, 0), Vec4(1e-3, 1e-3, 0, 0), Vec4(2e-3, 2e-3, 1e-3, 0)};
  try {
    ThinPlateSpline s(line, 0.0);
    FAIL() << "collinear points accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one line"), std::string::npos);
  }
  std::vector<Vec4> dup = {Vec4(0, 0, 0, 0), Vec4(1e-3, 0, 0, 0), Vec4(0, 1e-3, 0, 0), Vec4(0, 0, 1e-3, 0)};
  EXPECT_THROW(ThinPlateSpline(dup, 0.0), InputError);
  EXPECT_THROW(ThinPlateSpline(scattered(10, 1, bump), -1.0), InputError);
}

TEST(SurfacePoints, KeepsPressingSamplesAndAveragesEachCellInTheMapFrame) {
  // Map frame: surface normal (h) along world -x, u along world y, v along world z.
  Pose X_WM;
  X_WM.R.col(0) = Vec3::UnitY();
  X_WM.R.col(1) = Vec3::UnitZ();
  X_WM.R.col(2) = -Vec3::UnitX();
  X_WM.p = Vec3(0.018, 0.0, 0.02);
  std::vector<ScanPoint> scan = {
      {Vec3(0.010, 0.0011, 0.0201), 0.10},  // kept
      {Vec3(0.012, 0.0012, 0.0202), 0.08},  // same cell: averaged with the first
      {Vec3(0.011, 0.0040, 0.0250), 0.04},  // below the threshold
      {Vec3(0.009, 0.0040, 0.0250), 0.06},  // kept, its own cell
  };
  ShapeOptions opt;
  opt.cell_size = 1e-3;
  const std::vector<Vec4> pts = surface_points(scan, X_WM, opt);
  ASSERT_EQ(pts.size(), 2u);
  const Vec4& a = pts[0].x() < pts[1].x() ? pts[0] : pts[1];
  const Vec4& b = pts[0].x() < pts[1].x() ? pts[1] : pts[0];
  EXPECT_NEAR(a.x(), 0.00115, 1e-12);
  EXPECT_NEAR(a.y(), 0.00015, 1e-12);
  EXPECT_NEAR(a.z(), 0.018 - 0.011, 1e-12);
  EXPECT_NEAR(a.w(), 0.09, 1e-12);
  EXPECT_NEAR(b.z(), 0.018 - 0.009, 1e-12);
  scan[1].normal_force = std::nan("");
  EXPECT_THROW(surface_points(scan, X_WM, opt), InputError);
  opt.force_threshold = -1.0;
  EXPECT_THROW(surface_points(scan, X_WM, opt), InputError);
}

// Synthetic palpation: a soft surface (150 N/m) with a stiff ridge (300 N/m) along an
// oblique line, heights h = h0(u, v) - f / k(u, v), five scans at 5 ... 25 g with a sensed force
// that wanders around the set point.
struct Phantom {
  Vec2 p = Vec2(0.002, -0.001);
  Vec2 d = Vec2(0.3, 1.0).normalized();
  double k(double u, double v) const {
    const Vec2 e = Vec2(u, v) - p;
    const double across = d.x() * e.y() - d.y() * e.x();
    return 150.0 + 150.0 * std::exp(-0.5 * across * across / (0.003 * 0.003));
  }
  double h0(double u, double v) const { return 0.001 * std::sin(u / 0.01) + 0.0005 * v / 0.01; }
};

std::vector<ForceScan> palpate(const Phantom& ph, std::uint64_t seed, double noise) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-0.01, 0.01);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ForceScan> scans;
  for (double grams : {5.0, 10.0, 15.0, 20.0, 25.0}) {
    ForceScan s;
    const double f_set = grams * 9.81e-3;
    for (int i = 0; i < 250; ++i) {
      const double u = uni(rng), v = uni(rng);
      const double f = f_set * (1.0 + 0.1 * std::sin(200.0 * u + 50.0 * v));
      s.points.emplace_back(u, v, ph.h0(u, v) - f / ph.k(u, v) + noise * gauss(rng), f);
    }
    scans.push_back(std::move(s));
  }
  return scans;
}

MapGrid grid() {
  MapGrid g;
  g.u0 = g.v0 = -0.009;
  g.du = g.dv = 0.0005;
  g.nu = g.nv = 37;
  return g;
}

TEST(StiffnessImaging, RecoversTheStiffnessOfALinearSpringSurface) {
  const Phantom ph;
  const StiffnessMap map = stiffness_map(palpate(ph, 11, 0.0), grid(), StiffnessOptions{});
  double worst = 0.0;
  for (int j = 0; j < map.grid.nv; ++j) {
    for (int i = 0; i < map.grid.nu; ++i) {
      ASSERT_TRUE(std::isfinite(map.at(i, j)));
      worst = std::max(worst, std::abs(map.at(i, j) / ph.k(map.grid.u(i), map.grid.v(j)) - 1.0));
    }
  }
  EXPECT_LT(worst, 0.03);
}

TEST(StiffnessImaging, RidgeLiesOnTheStiffLineWithItsContrast) {
  const Phantom ph;
  const MapGrid g = grid();
  const StiffnessMap map = stiffness_map(palpate(ph, 12, 0.0), g, StiffnessOptions{});
  const Ridge r = find_ridge(map);
  EXPECT_LT(ridge_line_distance(r, g, ph.p, ph.d), 0.2e-3);
  EXPECT_GT(std::abs(r.direction.dot(ph.d)), std::cos(0.03));
  EXPECT_NEAR(r.peak, 300.0, 15.0);
  EXPECT_GT(r.contrast, 1.7);
  // A line 2 mm away is 2 mm away.
  const Vec2 off = ph.p + 0.002 * Vec2(-ph.d.y(), ph.d.x());
  EXPECT_NEAR(ridge_line_distance(r, g, off, ph.d), 0.002, 0.25e-3);
}

TEST(StiffnessImaging, NoisyHeightsStillPlaceTheRidgeWithSmoothing) {
  const Phantom ph;
  const MapGrid g = grid();
  StiffnessOptions opt;
  opt.smoothing = 0.05;
  const StiffnessMap map = stiffness_map(palpate(ph, 13, 20e-6), g, opt);
  const Ridge r = find_ridge(map);
  EXPECT_LT(ridge_line_distance(r, g, ph.p, ph.d), 1.0e-3);
}

TEST(StiffnessImaging, RejectsASingleScanAndAFlatMap) {
  const Phantom ph;
  std::vector<ForceScan> scans = palpate(ph, 14, 0.0);
  scans.resize(1);
  EXPECT_THROW(stiffness_map(scans, grid(), StiffnessOptions{}), InputError);
  StiffnessMap flat;
  flat.grid = grid();
  flat.k = VecX::Constant(flat.grid.nu * flat.grid.nv, 200.0);
  EXPECT_THROW(find_ridge(flat), InputError);
}

}  // namespace
}  // namespace tendril::sensing
