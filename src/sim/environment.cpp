#include "tendril/sim/environment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace tendril::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

bool is_unit(const Vec3& a) { return std::abs(a.norm() - 1.0) < 1e-9; }

// Distance from p to a point q and the unit direction from q to p; an arbitrary normal
// orthogonal to `fallback_axis` when they coincide.
double away_from(const Vec3& p, const Vec3& q, const Vec3& fallback_axis, Vec3& dir) {
  const Vec3 d = p - q;
  const double n = d.norm();
  if (n > 0.0) {
    dir = d / n;
  } else {
    dir = fallback_axis.unitOrthogonal();
  }
  return n;
}

// Signed distance of p_T (block frame) from the box of a block; normal_T the direction of
// fastest increase.
double box_distance(const Obstacle& o, const Vec3& p_T, Vec3& normal_T) {
  const Vec3 h = 0.5 * o.size;
  const Vec3 c(0.0, 0.0, -h.z());
  const Vec3 pc = p_T - c;
  const Vec3 q = pc.cwiseAbs() - h;
  Vec3 sgn;
  for (int i = 0; i < 3; ++i) sgn[i] = pc[i] < 0.0 ? -1.0 : 1.0;
  if (q.maxCoeff() > 0.0) {
    const Vec3 out = q.cwiseMax(0.0);
    const double d = out.norm();
    normal_T = sgn.cwiseProduct(out) / d;
    return d;
  }
  int axis = 0;
  const double d = q.maxCoeff(&axis);
  normal_T = Vec3::Zero();
  normal_T[axis] = sgn[axis];
  return d;
}

// Closest point to p on the segment [a, b].
Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// Closest point to p on a planar convex polygon (vertices counter-clockwise about n).
template <size_t N>
Vec3 closest_on_polygon(const Vec3& p, const std::array<Vec3, N>& v, int count, const Vec3& n) {
  const Vec3 q = p - n * n.dot(p - v[0]);
  bool inside = true;
  for (int i = 0; i < count; ++i) {
    const Vec3& a = v[static_cast<size_t>(i)];
    const Vec3& b = v[static_cast<size_t>((i + 1) % count)];
    if ((b - a).cross(q - a).dot(n) < 0.0) {
      inside = false;
      break;
    }
  }
  if (inside) return q;
  Vec3 best = v[0];
  double best_d2 = kInf;
  for (int i = 0; i < count; ++i) {
    const Vec3 c = closest_on_segment(p, v[static_cast<size_t>(i)], v[static_cast<size_t>((i + 1) % count)]);
    const double d2 = (p - c).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = c;
    }
  }
  return best;
}

// Signed distance of p_T (block frame) from the diamond frustum on the top face: exact outside
// (closest point on the slanted and top faces), the largest face-plane distance inside.
double diamond_distance(const Obstacle& o, const Vec3& p_T, Vec3& normal_T) {
  const double a = 0.5 * o.diamond_diagonals.x(), b = 0.5 * o.diamond_diagonals.y();
  const double s = o.diamond_top, h = o.diamond_height;
  const std::array<Vec3, 4> base = {Vec3(a, 0.0, 0.0), Vec3(0.0, b, 0.0), Vec3(-a, 0.0, 0.0),
                                    Vec3(0.0, -b, 0.0)};
  std::array<Vec3, 4> top;
  for (size_t i = 0; i < 4; ++i) top[i] = Vec3(s * base[i].x(), s * base[i].y(), h);
  // Faces: four slanted quadrilaterals (triangles when s = 0) and the top rhombus.
  std::array<std::array<Vec3, 4>, 5> face;
  std::array<int, 5> count{};
  std::array<Vec3, 5> normal;
  for (size_t i = 0; i < 4; ++i) {
    const size_t j = (i + 1) % 4;
    face[i] = {base[i], base[j], top[j], top[i]};
    count[i] = s > 0.0 ? 4 : 3;
    normal[i] = (base[j] - base[i]).cross(top[i] - base[i]).normalized();
  }
  face[4] = top;
  count[4] = s > 0.0 ? 4 : 0;
  normal[4] = Vec3::UnitZ();
  double inside = -p_T.z();  // bottom plane (z >= 0 inside)
  double best_plane = -kInf;
  int best_face = 4;
  for (size_t f = 0; f < 5; ++f) {
    if (count[f] == 0) continue;
    const double d = normal[f].dot(p_T - face[f][0]);
    inside = std::max(inside, d);
    if (d > best_plane) {
      best_plane = d;
      best_face = static_cast<int>(f);
    }
  }
  if (inside <= 0.0) {
    normal_T = normal[static_cast<size_t>(best_face)];
    return best_plane;
  }
  double best_d2 = kInf;
  Vec3 best = Vec3::Zero();
  for (size_t f = 0; f < 5; ++f) {
    if (count[f] == 0) continue;
    const Vec3 c = closest_on_polygon(p_T, face[f], count[f], normal[f]);
    const double d2 = (p_T - c).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = c;
    }
  }
  const double d = std::sqrt(best_d2);
  normal_T = d > 0.0 ? Vec3((p_T - best) / d) : Vec3::UnitZ();
  return d;
}
}  // namespace

const char* obstacle_kind_name(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kSphere: return "sphere";
    case ObstacleKind::kCylinder: return "cylinder";
    case ObstacleKind::kPlane: return "plane";
    case ObstacleKind::kStraightTube: return "straight_tube";
    case ObstacleKind::kCurvedTube: return "curved_tube";
    case ObstacleKind::kBlock: return "block";
    case ObstacleKind::kDiamondBlock: return "diamond_block";
  }
  return "?";
}

bool Obstacle::is_valid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = std::string(obstacle_kind_name(kind)) + ": " + w;
    return false;
  };
  if (!center.allFinite() || !axis.allFinite()) return fail("center and axis must be finite");
  if (!(stiffness >= 0.0) || !std::isfinite(stiffness)) return fail("stiffness must be >= 0");
  if (law == ContactLaw::kHuntCrossley && !(exponent > 1.0 && exponent <= 3.0)) {
    return fail("Hunt-Crossley exponent must be in (1, 3]");
  }
  const bool block = kind == ObstacleKind::kBlock || kind == ObstacleKind::kDiamondBlock;
  if (block) {
    if (!X_WT.p.allFinite() || !X_WT.R.allFinite() ||
        !(X_WT.R.transpose() * X_WT.R).isApprox(Mat3::Identity(), 1e-9)) {
      return fail("frame must be finite with a rotation matrix");
    }
    if (!(size.minCoeff() > 0.0) || !size.allFinite()) return fail("size must be positive");
    if (kind == ObstacleKind::kDiamondBlock) {
      if (!(diamond_diagonals.minCoeff() > 0.0) || !diamond_diagonals.allFinite()) {
        return fail("diamond diagonals must be positive");
      }
      if (diamond_diagonals.x() > size.x() + 1e-12 || diamond_diagonals.y() > size.y() + 1e-12) {
        return fail("the diamond must fit on the top face of the block");
      }
      if (!(diamond_height > 0.0) || !std::isfinite(diamond_height)) {
        return fail("diamond height must be positive");
      }
      if (!(diamond_top >= 0.0 && diamond_top < 1.0)) return fail("diamond top scale must be in [0, 1)");
    }
    if (inclusion_stiffness != 0.0) {
      if (!(inclusion_stiffness > 0.0) || !std::isfinite(inclusion_stiffness)) {
        return fail("inclusion stiffness must be >= 0");
      }
      if (!(stiffness > 0.0)) return fail("an embedded tube needs a soft block (stiffness > 0)");
      if (!inclusion_point_T.allFinite()) return fail("inclusion point must be finite");
      if (!is_unit(inclusion_axis_T) || std::abs(inclusion_axis_T.z()) > 1e-9) {
        return fail("inclusion axis must be a unit vector parallel to the top face");
      }
      if (!(inclusion_width > 0.0) || !std::isfinite(inclusion_width)) {
        return fail("inclusion width must be positive");
      }
    }
    return true;
  }
  if (inclusion_stiffness != 0.0) return fail("only blocks carry an embedded tube");
  if (kind != ObstacleKind::kPlane && !(radius > 0.0 && std::isfinite(radius))) {
    return fail("radius must be positive");
  }
  if ((kind == ObstacleKind::kCylinder || kind == ObstacleKind::kPlane ||
       kind == ObstacleKind::kStraightTube) && !is_unit(axis)) {
    return fail("axis must be a unit vector");
  }
  if (kind == ObstacleKind::kStraightTube && !(length > 0.0)) return fail("length must be positive");
  if (!(mu >= 0.0) || !std::isfinite(mu)) return fail("mu (contact friction) must be >= 0");
  if (!(retract >= 0.0) || !std::isfinite(retract)) return fail("retract must be >= 0");
  if (kind == ObstacleKind::kCurvedTube) {
    if (!(bend_radius > radius)) return fail("bend_radius must exceed the tube radius");
    if (!(bend_angle > 0.0 && bend_angle < 6.283185307179586)) {
      return fail("bend_angle must be in (0, 2 pi)");
    }
  }
  return true;
}

namespace {
double geometric_gap(const Obstacle& o, const Vec3& p, double rho, Vec3& normal) {
  switch (o.kind) {
    case ObstacleKind::kSphere: {
      const double d = away_from(p, o.center, Vec3::UnitZ(), normal);
      return d - o.radius - rho;
    }
    case ObstacleKind::kCylinder: {
      const Vec3 q = o.center + o.axis * o.axis.dot(p - o.center);
      const double d = away_from(p, q, o.axis, normal);
      return d - o.radius - rho;
    }
    case ObstacleKind::kPlane: {
      normal = o.axis;
      return o.axis.dot(p - o.center) - rho;
    }
    case ObstacleKind::kStraightTube: {
      const double a = o.axis.dot(p - o.center);
      if (a < 0.0 || a > o.length) return kInf;
      const Vec3 q = o.center + o.axis * a;
      Vec3 out;
      const double d = away_from(p, q, o.axis, out);
      normal = -out;
      return o.radius - rho - d;
    }
    case ObstacleKind::kCurvedTube: {
      const Vec3 p_T = o.X_WT.R.transpose() * (p - o.X_WT.p);
      // Centreline: c(phi) = [Rb (1 - cos phi), 0, Rb sin phi], phi in [0, bend_angle].
      const double Rb = o.bend_radius;
      const Vec3 c0(Rb, 0.0, 0.0);  // centre of curvature
      const Vec3 w = p_T - c0;
      const double phi = std::atan2(w.z(), -w.x());
      Vec3 q_T;
      if (phi < 0.0 && p_T.z() < 0.0) {
        q_T = Vec3(0.0, 0.0, p_T.z());  // straight part before the bend
      } else if (phi > o.bend_angle) {
        const double a = o.bend_angle;
        const Vec3 end(Rb * (1.0 - std::cos(a)), 0.0, Rb * std::sin(a));
        const Vec3 tangent(std::sin(a), 0.0, std::cos(a));
        q_T = end + tangent * std::max(0.0, tangent.dot(p_T - end));
      } else {
        const double ph = std::max(0.0, phi);
        q_T = Vec3(Rb * (1.0 - std::cos(ph)), 0.0, Rb * std::sin(ph));
      }
      Vec3 out_T;
      const double d = away_from(p_T, q_T, Vec3::UnitZ(), out_T);
      normal = -(o.X_WT.R * out_T);
      return o.radius - rho - d;
    }
    case ObstacleKind::kBlock:
    case ObstacleKind::kDiamondBlock: {
      const Vec3 p_T = o.X_WT.R.transpose() * (p - o.X_WT.p);
      Vec3 n_T;
      double d = box_distance(o, p_T, n_T);
      if (o.kind == ObstacleKind::kDiamondBlock) {
        Vec3 n2_T;
        const double d2 = diamond_distance(o, p_T, n2_T);
        if (d2 < d) {
          d = d2;
          n_T = n2_T;
        }
      }
      normal = o.X_WT.R * n_T;
      return d - rho;
    }
  }
  return kInf;
}

}  // namespace

double obstacle_gap(const Obstacle& o, const Vec3& p, double rho, Vec3& normal) {
  if (!o.present) {  // scheduled and absent now
    normal = Vec3::UnitZ();
    return kInf;
  }
  return geometric_gap(o, p, rho, normal) + o.retract;
}

double obstacle_stiffness(const Obstacle& o, const Vec3& p_W) {
  if (!o.soft()) return 0.0;
  if (o.inclusion_stiffness <= 0.0) return o.stiffness;
  const Vec3 p_T = o.X_WT.R.transpose() * (p_W - o.X_WT.p);
  const Vec2 d = (p_T - o.inclusion_point_T).head<2>();
  const Vec2 a = o.inclusion_axis_T.head<2>();
  const double across = (d - a * a.dot(d)).norm();
  const double w = o.inclusion_width;
  return o.stiffness + (o.inclusion_stiffness - o.stiffness) * std::exp(-0.5 * across * across / (w * w));
}

double contact_force_law(const Obstacle& o, double k, double gap) {
  if (o.law == ContactLaw::kLinear) return -k * gap;
  constexpr double d_ref = 1e-3;
  const double f = k * d_ref * std::pow(std::abs(gap) / d_ref, o.exponent);
  return gap < 0.0 ? f : -f;
}

Vec3 sphere_contact_force(const std::vector<Obstacle>& obstacles, const Vec3& p_W, double radius,
                          double rigid_stiffness, double* min_gap) {
  Vec3 F = Vec3::Zero();
  double g_min = kInf;
  auto add = [&](const Obstacle& o, double g, const Vec3& n) {
    if (!(g < 0.0)) return;
    const double f = o.soft() ? contact_force_law(o, obstacle_stiffness(o, p_W), g) : -rigid_stiffness * g;
    F += f * n;
  };
  for (const Obstacle& o : obstacles) {
    if (o.present && o.kind == ObstacleKind::kDiamondBlock) {
      // The sphere presses on the block and on the extrusion each by its own overlap, so the
      // force stays continuous across the concave seam where the nearest feature flips. The
      // gap is the smaller of the two, as obstacle_gap gives it.
      const Vec3 p_T = o.X_WT.R.transpose() * (p_W - o.X_WT.p);
      Vec3 n_T;
      const double gb = box_distance(o, p_T, n_T) - radius + o.retract;
      add(o, gb, o.X_WT.R * n_T);
      const double gd = diamond_distance(o, p_T, n_T) - radius + o.retract;
      add(o, gd, o.X_WT.R * n_T);
      g_min = std::min(g_min, std::min(gb, gd));
      continue;
    }
    Vec3 n;
    const double g = obstacle_gap(o, p_W, radius, n);
    g_min = std::min(g_min, g);
    if (o.present) add(o, g, n);
  }
  if (min_gap) *min_gap = g_min;
  return F;
}

}  // namespace tendril::sim
