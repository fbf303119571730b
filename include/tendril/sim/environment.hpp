#pragma once
// Obstacles of the plant's environment: rigid or soft surfaces the robot body (and the probe at
// the tip, StaticsOptions::probe_radius) touches at points found from the geometry
// (plant-model.md §4.2, contacts). Soft surfaces push along the surface normal with a linear
// spring or a Hunt-Crossley law whose stiffness may vary over the surface (a stiffness map:
// the stiff tube embedded in a silicone block of the Ch. V stiffness-imaging phantom).

#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::sim {

enum class ObstacleKind {
  kSphere,        ///< solid ball; the body stays outside
  kCylinder,      ///< infinite solid cylinder; the body stays outside
  kPlane,         ///< half-space; the body stays on the side the normal points to
  kStraightTube,  ///< access tube (resectoscope); the body stays inside
  kCurvedTube,    ///< curved access tube (nasopharyngeal tube); the body stays inside
  kBlock,         ///< solid box (silicone block); the body stays outside
  kDiamondBlock   ///< box with a diamond-shaped extrusion on its top face (Ch. V shape phantom)
};

/// Force law of a soft contact at penetration d = -gap > 0 with local stiffness k [N/m]:
/// linear f = k d; Hunt-Crossley (elastic part; the plant is quasi-static, so the damping
/// term k c d^n d' vanishes) f = k d_ref (d / d_ref)^n, d_ref = 1 mm, so k is the secant
/// stiffness at 1 mm indentation in both laws.
enum class ContactLaw { kLinear, kHuntCrossley };

/// One obstacle, world frame, SI units.
///  - sphere:        center, radius
///  - cylinder:      center (a point on the axis), axis (unit), radius
///  - plane:         center (a point on it), axis (unit normal toward the free side)
///  - straight tube: center (entry point on the axis), axis (unit, into the tube), radius
///                   (inner), length (the tube spans [0, length] along the axis)
///  - curved tube:   X_WT frame: the centreline starts at its origin along +z and bends toward
///                   +x with bend_radius through bend_angle; straight beyond both ends; radius
///                   is the inner radius.
///  - block:         X_WT frame: origin at the centre of the top face, +z its outward normal;
///                   size = full extents [x, y, depth] (the box spans z in [-depth, 0]).
///  - diamond block: a block with, on its top face, a frustum whose base is a rhombus with
///                   diagonals diamond_diagonals (x, y) and whose top face, at height
///                   diamond_height, is the base scaled by diamond_top (0: a pyramid).
/// Block kinds may carry an embedded stiff tube (inclusion_stiffness > 0): the surface
/// stiffness is k(p) = k + (k_incl - k) exp(-d^2 / (2 w^2)), d the distance of p from the tube
/// axis measured in the top face (across the axis), w = inclusion_width.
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
  ContactLaw law = ContactLaw::kLinear;
  double exponent = 1.5;            ///< Hunt-Crossley n (> 1)
  Vec3 size = Vec3(0.04, 0.04, 0.02);          ///< block kinds [m]
  Vec2 diamond_diagonals = Vec2(0.03, 0.02);   ///< diamond block [m]
  double diamond_height = 0.005;               ///< diamond block [m]
  double diamond_top = 0.4;                    ///< diamond block: top face scale in [0, 1)
  double inclusion_stiffness = 0.0;            ///< [N/m] over the tube axis; 0: none
  Vec3 inclusion_point_T = Vec3::Zero();       ///< a point on the tube axis, block frame [m]
  Vec3 inclusion_axis_T = Vec3::UnitY();       ///< tube axis direction, block frame (unit)
  double inclusion_width = 0.004;              ///< [m]
  /// Coulomb friction coefficient of body contacts (stick below mu times the normal force,
  /// slip at it); 0: frictionless.
  double mu = 0.0;
  /// Scheduling state (set by the plant for obstacles that appear and disappear): an absent
  /// obstacle has no gap (+infinity); `retract` [m] >= 0 is added to every gap (an appearing
  /// obstacle is moved in from outside the body by ramping it to 0).
  bool present = true;
  double retract = 0.0;

  /// True for a soft obstacle (stiffness > 0).
  bool soft() const { return stiffness > 0.0; }

  /// False with a reason when a field is out of range.
  bool is_valid(std::string* why) const;
};

/// Signed gap between a body cross-section (centre p_W, radius body_radius) and an obstacle:
/// > 0 free, < 0 penetrating [m]. normal_W receives the unit direction in which the obstacle
/// pushes the body (the gap grows fastest along it). An obstacle that does not apply here
/// (outside a tube's span) returns +infinity, and so does an absent one (`present` false); the
/// gap includes `retract`.
double obstacle_gap(const Obstacle& obstacle, const Vec3& p_W, double body_radius, Vec3& normal_W);

/// Surface stiffness [N/m] of a soft obstacle at a point p_W near its surface (the stiffness
/// map; constant `stiffness` except over an embedded tube). 0 for a rigid obstacle.
double obstacle_stiffness(const Obstacle& obstacle, const Vec3& p_W);

/// Normal force [N] of a soft obstacle at signed gap `gap` [m] with local stiffness k [N/m]
/// (ContactLaw). For gap > 0 the law continues as -f(-gap) (negative: the contact pulls),
/// so an active set can drop it.
double contact_force_law(const Obstacle& obstacle, double k, double gap);

/// Force on a sphere of radius `radius` centred at p_W from every obstacle it penetrates
/// (soft ones by their law and stiffness map; rigid ones by a penalty spring of
/// `rigid_stiffness` [N/m]), along each surface normal, world frame [N]. *min_gap (optional)
/// receives the smallest signed gap [m] over the obstacles.
Vec3 sphere_contact_force(const std::vector<Obstacle>& obstacles, const Vec3& p_W, double radius,
                          double rigid_stiffness, double* min_gap = nullptr);

/// Short text for a kind ("sphere", "cylinder", "plane", "straight_tube", "curved_tube",
/// "block", "diamond_block").
const char* obstacle_kind_name(ObstacleKind kind);

}  // namespace tendril::sim
