#include "tendril/sensing/mapping.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "tendril/model/error.hpp"

namespace tendril::sensing {

namespace {
constexpr double kMm = 1e-3;  // the spline works in mm (conditioning of r^2 log r)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double tps_kernel(double r2) { return r2 > 0.0 ? 0.5 * r2 * std::log(r2) : 0.0; }  // r^2 log r

bool positive(double x) { return x > 0.0 && std::isfinite(x); }
}  // namespace

bool ShapeOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = std::string("shape: ") + w;
    return false;
  };
  if (!(force_threshold >= 0.0) || !std::isfinite(force_threshold)) return fail("force_threshold must be >= 0");
  if (!(cell_size >= 0.0) || !std::isfinite(cell_size)) return fail("cell_size must be >= 0");
  if (max_points < 3) return fail("max_points must be at least 3");
  return true;
}

bool MapGrid::is_valid(std::string* why) const {
  if (nu < 2 || nv < 2 || !positive(du) || !positive(dv) || !std::isfinite(u0) || !std::isfinite(v0)) {
    if (why) *why = "map grid: needs at least 2 x 2 nodes and positive finite spacings";
    return false;
  }
  return true;
}

bool StiffnessOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = std::string("stiffness map: ") + w;
    return false;
  };
  if (!(smoothing >= 0.0) || !std::isfinite(smoothing)) return fail("smoothing must be >= 0");
  if (!positive(max_stiffness)) return fail("max_stiffness must be positive");
  if (!positive(min_force_span)) return fail("min_force_span must be positive");
  return true;
}

std::vector<Vec4> surface_points(const std::vector<ScanPoint>& scan, const Pose& X_WM,
                                 const ShapeOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError(why);
  const Pose X_MW = X_WM.inverse();
  std::vector<Vec4> out;
  std::map<std::pair<long, long>, std::pair<Vec4, int>> cells;
  for (size_t i = 0; i < scan.size(); ++i) {
    const ScanPoint& s = scan[i];
    if (!s.p_W.allFinite() || !std::isfinite(s.normal_force)) {
      throw InputError("shape: scan sample " + std::to_string(i) + " is not finite");
    }
    if (s.normal_force < options.force_threshold) continue;
    const Vec3 p = X_MW.transform(s.p_W);
    const Vec4 q(p.x(), p.y(), p.z(), s.normal_force);
    if (options.cell_size == 0.0) {
      out.push_back(q);
      continue;
    }
    const auto key = std::make_pair(std::lround(std::floor(p.x() / options.cell_size)),
                                    std::lround(std::floor(p.y() / options.cell_size)));
    auto it = cells.find(key);
    if (it == cells.end()) {
      cells.emplace(key, std::make_pair(q, 1));
    } else {
      it->second.first += q;
      ++it->second.second;
    }
  }
  for (const auto& [key, acc] : cells) out.push_back(acc.first / acc.second);
  if (static_cast<int>(out.size()) > options.max_points) {
    throw InputError("shape: " + std::to_string(out.size()) + " surface points exceed max_points " +
                     std::to_string(options.max_points) + " (raise cell_size)");
  }
  return out;
}

ThinPlateSpline::ThinPlateSpline(const std::vector<Vec4>& pts, double smoothing, int value_index) {
  if (!(smoothing >= 0.0) || !std::isfinite(smoothing)) throw InputError("thin-plate spline: smoothing must be >= 0");
  if (value_index < 2 || value_index > 3) throw InputError("thin-plate spline: value_index must be 2 or 3");
  const int n = static_cast<int>(pts.size());
  if (n < 3) throw InputError("thin-plate spline: needs at least 3 points (got " + std::to_string(n) + ")");
  centres_.resize(2, n);
  VecX rhs = VecX::Zero(n + 3);
  for (int i = 0; i < n; ++i) {
    if (!pts[static_cast<size_t>(i)].allFinite()) {
      throw InputError("thin-plate spline: point " + std::to_string(i) + " is not finite");
    }
    centres_.col(i) = pts[static_cast<size_t>(i)].head<2>() / kMm;
    rhs[i] = pts[static_cast<size_t>(i)][value_index];
  }
  // Not all on one line: the affine part must be determined.
  const Vec2 c0 = centres_.col(0);
  Vec2 dir = Vec2::Zero();
  double spread = 0.0;
  for (int i = 1; i < n && dir.isZero(); ++i) {
    const Vec2 d = centres_.col(i) - c0;
    if (d.norm() > 1e-9) dir = d.normalized();
  }
  for (int i = 1; i < n; ++i) {
    const Vec2 d = centres_.col(i) - c0;
    spread = std::max(spread, std::abs(dir.x() * d.y() - dir.y() * d.x()));
  }
  if (!(spread > 1e-6)) throw InputError("thin-plate spline: the points lie on one line");
  MatX A = MatX::Zero(n + 3, n + 3);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      const double r2 = (centres_.col(i) - centres_.col(j)).squaredNorm();
      if (r2 < 1e-18) throw InputError("thin-plate spline: points " + std::to_string(j) + " and " +
                                       std::to_string(i) + " share (u, v)");
      A(i, j) = A(j, i) = tps_kernel(r2);
    }
    A(i, i) = smoothing;
    A(i, n) = A(n, i) = 1.0;
    A(i, n + 1) = A(n + 1, i) = centres_(0, i);
    A(i, n + 2) = A(n + 2, i) = centres_(1, i);
  }
  const VecX sol = A.partialPivLu().solve(rhs);
  if (!sol.allFinite()) throw InputError("thin-plate spline: singular system");
  w_ = sol.head(n);
  a_ = sol.tail<3>();
}

double ThinPlateSpline::operator()(double u, double v) const {
  const Vec2 x(u / kMm, v / kMm);
  double s = a_[0] + a_[1] * x.x() + a_[2] * x.y();
  for (Eigen::Index i = 0; i < centres_.cols(); ++i) {
    s += w_[i] * tps_kernel((x - centres_.col(i)).squaredNorm());
  }
  return s;
}

double distance_to_points(const std::vector<Vec4>& points, double u, double v) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec4& p : points) best = std::min(best, std::hypot(p.x() - u, p.y() - v));
  return best;
}

StiffnessMap stiffness_map(const std::vector<ForceScan>& scans, const MapGrid& grid,
                           const StiffnessOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError(why);
  if (!grid.is_valid(&why)) throw InputError(why);
  if (scans.size() < 2) throw InputError("stiffness map: needs at least two scans at different forces");
  std::vector<ThinPlateSpline> h, f;
  for (const ForceScan& s : scans) {
    h.emplace_back(s.points, options.smoothing, 2);
    f.emplace_back(s.points, options.smoothing, 3);
  }
  StiffnessMap map;
  map.grid = grid;
  const int nn = grid.nu * grid.nv;
  map.k = VecX::Constant(nn, kNaN);
  map.h0 = VecX::Constant(nn, kNaN);
  map.fit_rms = VecX::Constant(nn, kNaN);
  const int m = static_cast<int>(scans.size());
  VecX hs(m), fs(m);
  for (int j = 0; j < grid.nv; ++j) {
    for (int i = 0; i < grid.nu; ++i) {
      for (int s = 0; s < m; ++s) {
        hs[s] = h[static_cast<size_t>(s)](grid.u(i), grid.v(j));
        fs[s] = f[static_cast<size_t>(s)](grid.u(i), grid.v(j));
      }
      if (fs.maxCoeff() - fs.minCoeff() < options.min_force_span) continue;
      // h = h0 + slope f, slope = -1/k (least squares).
      const double fm = fs.mean(), hm = hs.mean();
      const double sff = (fs.array() - fm).square().sum();
      const double sfh = ((fs.array() - fm) * (hs.array() - hm)).sum();
      const double slope = sfh / sff;
      const int idx = i + grid.nu * j;
      map.k[idx] = slope < -1.0 / options.max_stiffness ? -1.0 / slope : options.max_stiffness;
      map.h0[idx] = hm - slope * fm;
      map.fit_rms[idx] = std::sqrt((hs.array() - map.h0[idx] - slope * fs.array()).square().mean());
    }
  }
  return map;
}

namespace {
// Bilinear interpolation of the map at x; NaN outside the grid or next to an invalid node.
double bilinear(const StiffnessMap& map, const Vec2& x) {
  const MapGrid& g = map.grid;
  const double fu = (x.x() - g.u0) / g.du, fv = (x.y() - g.v0) / g.dv;
  if (!(fu >= 0.0 && fv >= 0.0 && fu <= g.nu - 1 && fv <= g.nv - 1)) return kNaN;
  const int i = std::min(static_cast<int>(fu), g.nu - 2), j = std::min(static_cast<int>(fv), g.nv - 2);
  const double a = fu - i, b = fv - j;
  return (1 - a) * (1 - b) * map.at(i, j) + a * (1 - b) * map.at(i + 1, j) + (1 - a) * b * map.at(i, j + 1) +
         a * b * map.at(i + 1, j + 1);
}
}  // namespace

Ridge find_ridge(const StiffnessMap& map) {
  const MapGrid& g = map.grid;
  std::vector<double> valid;
  for (Eigen::Index i = 0; i < map.k.size(); ++i) {
    if (std::isfinite(map.k[i])) valid.push_back(map.k[i]);
  }
  if (valid.size() < 3) throw InputError("ridge: fewer than 3 valid nodes in the stiffness map");
  std::sort(valid.begin(), valid.end());
  const double lo = valid.front(), hi = valid.back();
  if (!(hi > lo)) throw InputError("ridge: the stiffness map has no contrast");
  const double half = 0.5 * (lo + hi);
  // Weighted total least squares line through the nodes above half range.
  double wsum = 0.0;
  Vec2 c = Vec2::Zero();
  Ridge r;
  for (int j = 0; j < g.nv; ++j) {
    for (int i = 0; i < g.nu; ++i) {
      const double k = map.at(i, j);
      if (!(k > half)) continue;
      const double w = k - half;
      c += w * Vec2(g.u(i), g.v(j));
      wsum += w;
      ++r.nodes;
    }
  }
  c /= wsum;
  Mat2 S = Mat2::Zero();
  for (int j = 0; j < g.nv; ++j) {
    for (int i = 0; i < g.nu; ++i) {
      const double k = map.at(i, j);
      if (!(k > half)) continue;
      const Vec2 d = Vec2(g.u(i), g.v(j)) - c;
      S += (k - half) * d * d.transpose();
    }
  }
  Eigen::SelfAdjointEigenSolver<Mat2> es(S);
  r.point = c;
  r.direction = es.eigenvectors().col(1).normalized();  // largest spread
  // Refinement: the peak of the profile across the line at stations along it (bilinear map,
  // parabola through the best sample and its neighbours), then a line through the peaks.
  {
    const Vec2 nrm(-r.direction.y(), r.direction.x());
    const double h = 0.25 * std::min(g.du, g.dv);
    const double span = std::hypot(g.du * (g.nu - 1), g.dv * (g.nv - 1));
    std::vector<Vec2> peaks;
    for (double t = -0.5 * span; t <= 0.5 * span; t += std::min(g.du, g.dv)) {
      const Vec2 base = c + t * r.direction;
      int best = 0;
      double kb = -1.0;
      const int ns = static_cast<int>(0.5 * span / h);
      std::vector<double> prof(static_cast<size_t>(2 * ns + 1), kNaN);
      for (int q = -ns; q <= ns; ++q) {
        const double kq = bilinear(map, base + q * h * nrm);
        prof[static_cast<size_t>(q + ns)] = kq;
        if (std::isfinite(kq) && kq > kb) {
          kb = kq;
          best = q;
        }
      }
      if (kb <= half || best == -ns || best == ns) continue;
      const double km = prof[static_cast<size_t>(best + ns - 1)], kp = prof[static_cast<size_t>(best + ns + 1)];
      if (!std::isfinite(km) || !std::isfinite(kp)) continue;
      const double den = km - 2.0 * kb + kp;
      const double off = den < 0.0 ? 0.5 * (km - kp) / den : 0.0;
      peaks.push_back(base + (best + off) * h * nrm);
    }
    // Line through the peaks, trimmed twice: peaks farther from the line than three times the
    // median distance (at least one grid step) are noise blobs, not the ridge.
    for (int pass = 0; pass < 3 && peaks.size() >= 3; ++pass) {
      Vec2 pc = Vec2::Zero();
      for (const Vec2& q : peaks) pc += q;
      pc /= static_cast<double>(peaks.size());
      Mat2 C = Mat2::Zero();
      for (const Vec2& q : peaks) C += (q - pc) * (q - pc).transpose();
      Eigen::SelfAdjointEigenSolver<Mat2> ec(C);
      r.point = pc;
      r.direction = ec.eigenvectors().col(1).normalized();
      std::vector<double> dist;
      for (const Vec2& q : peaks) {
        const Vec2 e = q - pc;
        dist.push_back(std::abs(r.direction.x() * e.y() - r.direction.y() * e.x()));
      }
      std::vector<double> sorted = dist;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
      const double keep = std::max(3.0 * sorted[sorted.size() / 2], std::min(g.du, g.dv));
      std::vector<Vec2> kept;
      for (size_t i = 0; i < peaks.size(); ++i) {
        if (dist[i] <= keep) kept.push_back(peaks[i]);
      }
      if (kept.size() == peaks.size() || kept.size() < 3) break;
      peaks.swap(kept);
    }
  }
  if (r.direction.x() + r.direction.y() < 0.0) r.direction = -r.direction;
  c = r.point;
  // Peak: nodes within one grid step of the line; background: the softest quarter.
  const double step = std::max(g.du, g.dv);
  double peak = 0.0;
  int np = 0;
  for (int j = 0; j < g.nv; ++j) {
    for (int i = 0; i < g.nu; ++i) {
      const double k = map.at(i, j);
      if (!std::isfinite(k)) continue;
      const Vec2 d = Vec2(g.u(i), g.v(j)) - c;
      if (std::abs(r.direction.x() * d.y() - r.direction.y() * d.x()) <= step) {
        peak += k;
        ++np;
      }
    }
  }
  r.peak = np > 0 ? peak / np : hi;
  const size_t quarter = std::max<size_t>(1, valid.size() / 4);
  double bg = 0.0;
  for (size_t i = 0; i < quarter; ++i) bg += valid[i];
  r.background = bg / static_cast<double>(quarter);
  r.contrast = r.peak / r.background;
  return r;
}

double ridge_line_distance(const Ridge& ridge, const MapGrid& g, const Vec2& p, const Vec2& d_in) {
  const Vec2 d = d_in.normalized();
  // The ridge's span over the grid: project the grid corners on its direction.
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (int cu = 0; cu < 2; ++cu) {
    for (int cv = 0; cv < 2; ++cv) {
      const Vec2 corner(g.u(cu * (g.nu - 1)), g.v(cv * (g.nv - 1)));
      const double t = ridge.direction.dot(corner - ridge.point);
      t0 = std::min(t0, t);
      t1 = std::max(t1, t);
    }
  }
  double worst = 0.0;
  for (int s = 0; s <= 20; ++s) {
    const double t = t0 + (t1 - t0) * s / 20.0;
    const Vec2 q = ridge.point + t * ridge.direction;
    // Only where the ridge is over the grid.
    if (q.x() < g.u0 - 1e-12 || q.x() > g.u(g.nu - 1) + 1e-12 || q.y() < g.v0 - 1e-12 ||
        q.y() > g.v(g.nv - 1) + 1e-12) {
      continue;
    }
    const Vec2 e = q - p;
    worst = std::max(worst, std::abs(d.x() * e.y() - d.y() * e.x()));
  }
  return worst;
}

}  // namespace tendril::sensing
