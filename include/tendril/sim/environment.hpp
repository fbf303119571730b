#pragma once
// Obstacles of the plant's environment: rigid or soft (linear spring) surfaces the robot body
// touches at points found from the geometry (plant-model.md §4.2, contacts).

#include <string>

#include "tendril/math/types.hpp"

namespace tendril::sim {

enum class ObstacleKind {
  kSphere,        ///< solid ball; the body stays outside
  kCylinder,      ///< infinite solid cylinder; the body stays outside
  kPlane,         ///< half-space; the body stays on the side the normal points to
  kStraightTube,  ///< access tube (resectoscope); the body stays inside
  kCurvedTube     ///< curved access tube (nasopharyngeal tube); the body stays inside
};

/// One obstacle, world frame, SI units.
///  - sphere:        center, radius
///  - cylinder:      center (a point on the axis), axis (unit), radius
///  - plane:         center (a point on it), axis (unit normal toward the free side)
///  - straight tube: center (entry point on the axis), axis (unit, into the tube), radius
///                   (inner), length (the tube spans [0, length] along the axis)
///  - curved tube:   X_WT frame: the centreline starts at its origin along +z and bends toward
///                   +x with bend_radius through bend_angle; straight beyond both ends; radius
///                   is the inner radius.
struct Obstacle {
  ObstacleKind kind = ObstacleKind::kSphere;
  std::string name;
  Vec3 center = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0.01;
  double length = 0.1;
  double bend_radius = 0.1;
  double bend_angle = 0.5;
  Pose X_WT;
  /// Contact stiffness [N/m]: 0 is rigid (a unilateral constraint), > 0 a linear spring
  /// f = stiffness * penetration.
  double stiffness = 0.0;

  /// False with a reason when a field is out of range.
  bool is_valid(std::string* why) const;
};

/// Signed gap between a body cross-section (centre p_W, radius body_radius) and an obstacle:
/// > 0 free, < 0 penetrating [m]. normal_W receives the unit direction in which the obstacle
/// pushes the body (the gap grows fastest along it). An obstacle that does not apply here
/// (outside a tube's span) returns +infinity.
double obstacle_gap(const Obstacle& obstacle, const Vec3& p_W, double body_radius, Vec3& normal_W);

/// Short text for a kind ("sphere", "cylinder", "plane", "straight_tube", "curved_tube").
const char* obstacle_kind_name(ObstacleKind kind);

}  // namespace tendril::sim
