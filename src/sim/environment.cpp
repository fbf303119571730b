#include "tendril/sim/environment.hpp"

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
}  // namespace

const char* obstacle_kind_name(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kSphere: return "sphere";
    case ObstacleKind::kCylinder: return "cylinder";
    case ObstacleKind::kPlane: return "plane";
    case ObstacleKind::kStraightTube: return "straight_tube";
    case ObstacleKind::kCurvedTube: return "curved_tube";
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
  if (kind != ObstacleKind::kPlane && !(radius > 0.0 && std::isfinite(radius))) {
    return fail("radius must be positive");
  }
  if ((kind == ObstacleKind::kCylinder || kind == ObstacleKind::kPlane ||
       kind == ObstacleKind::kStraightTube) && !is_unit(axis)) {
    return fail("axis must be a unit vector");
  }
  if (kind == ObstacleKind::kStraightTube && !(length > 0.0)) return fail("length must be positive");
  if (kind == ObstacleKind::kCurvedTube) {
    if (!(bend_radius > radius)) return fail("bend_radius must exceed the tube radius");
    if (!(bend_angle > 0.0 && bend_angle < 6.283185307179586)) {
      return fail("bend_angle must be in (0, 2 pi)");
    }
  }
  return true;
}

double obstacle_gap(const Obstacle& o, const Vec3& p, double rho, Vec3& normal) {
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
  }
  return kInf;
}

}  // namespace tendril::sim
