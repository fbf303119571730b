#pragma once
// Robot description: an immutable serial chain of stages with backbones and actuators.
//
// Names of the reference (Bajo 2013): a continuum segment k has configuration
// psi_k = [theta_k, delta_k] (II.1), theta the tangent angle in the bending plane
// (theta_0 = pi/2 is straight), Theta = theta - theta_0, delta the bending-plane angle.
// Psi and q are the concatenation of the stages' coordinates in chain order.

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::model {

inline constexpr double kTheta0 = 1.5707963267948966;  // pi/2: straight segment

/// A tube or wire of a superelastic alloy. id = 0 for a solid wire.
struct Tube {
  double od = 0.0;       ///< outer diameter [m]
  double id = 0.0;       ///< inner diameter [m], 0 for a wire
  double E = 6.5e10;     ///< Young's modulus [Pa]
  double G = 2.44e10;    ///< shear modulus [Pa]

  double area() const;            ///< cross-section area [m^2]
  double second_moment() const;   ///< I [m^4]
  double polar_moment() const;    ///< J = 2 I [m^4]
};

/// The actuation line between an actuator and the robot base (statics compensation, plant).
struct ActuationLine {
  double length = 0.3;        ///< [m]
  double E = 2.0e11;          ///< [Pa]
  double area = 1.0e-6;       ///< [m^2]
  double mu = 0.1;            ///< friction coefficient (capstan)
  double wrap_angle = 0.0;    ///< accumulated bend of the line phi [rad]
  double backlash = 0.0;      ///< dead band [m]
  double preload = 0.0;       ///< preload force f_s [N]

  double stiffness() const { return E * area / length; }  ///< k = EA/L [N/m]
};

enum class StageType { kSegment, kInsertion, kPlanar, kWristRoll, kToolOffset };

/// Name of a stage type as used in description files ("segment", "insertion", ...).
const char* stage_type_name(StageType type);

struct SegmentParams {
  double length = 0.0;                  ///< L [m]
  double pitch_radius = 0.0;            ///< r [m]
  std::vector<double> backbone_angles;  ///< phi_i of the segment's own secondary backbones [rad]
  int disks = 2;                        ///< base disk and end disk included
  bool passive = false;                 ///< no backbones of its own; bends under load
  Tube primary;
  Tube secondary;
  double theta_min = 0.0;               ///< [rad]
  double theta_max = kTheta0;           ///< [rad]
  /// Actuator groups: indices into backbone_angles; the first of a group is driven with
  /// q = its length change, the others (opposing backbones) with -q.
  std::vector<std::vector<int>> actuators;
  ActuationLine line;
  double disk_thickness = 0.0;          ///< [m], for drawing and the plant
};

struct InsertionParams {
  Vec3 axis = Vec3::UnitZ();  ///< unit axis in the stage's base frame
  double min = 0.0, max = 0.1;
};

/// Planar two-axis parallel stage: translates its end frame by [b_x, 0, b_z] in its base
/// frame (VI.2, R_1^0 = I). Joints are the two coordinates (the linkage map VI.8-VI.10 is
/// taken as the identity; see docs/robots.md).
struct PlanarParams {
  double x_min = -0.02, x_max = 0.02, z_min = -0.02, z_max = 0.02;
};

/// Wrist roll gamma about the local z axis (VI.3, R_4^3 = Rot(gamma, z)); its actuator
/// q = r_w gamma (VI.15), plus the length change of its drive line where that line passes
/// through proximal segments at (line_radius, line_angle).
struct WristRollParams {
  double radius = 0.001;      ///< r_w [m]
  double gamma_min = -1.0471975511965976, gamma_max = 1.0471975511965976;
  double line_radius = 0.0;   ///< 0: the drive line does not pass through the segments
  double line_angle = 0.0;    ///< [rad]
};

struct ToolOffsetParams {
  Pose X;  ///< X_FT: tool frame T in the previous frame F
};

struct Stage {
  StageType type = StageType::kSegment;
  std::string name;
  SegmentParams segment;
  InsertionParams insertion;
  PlanarParams planar;
  WristRollParams wrist;
  ToolOffsetParams tool;

  int psi_offset = 0, psi_count = 0;  ///< slice of Psi
  int q_offset = 0, q_count = 0;      ///< slice of q
  int segment_index = -1;             ///< index among segments (0-based), -1 otherwise
};

/// A secondary backbone or drive line, with where it runs.
struct Backbone {
  int stage = 0;            ///< owning stage index (its termination)
  int local_index = 0;      ///< index within the owner's backbone_angles (-1: wrist line)
  double radius = 0.0;      ///< pitch radius [m]
  double angle = 0.0;       ///< angular position phi in the disks [rad]
  double cos_angle = 1.0;   ///< cos(phi), sin(phi): precomputed for the joint-space maps
  double sin_angle = 0.0;
  int actuator = 0;         ///< actuator (q) index
  double sign = 1.0;        ///< +1 driven as q, -1 as -q (opposing coupled backbone)
  std::vector<int> through; ///< segment stage indices whose length it crosses (owner included)
};

enum class ActuatorKind { kBackbone, kInsertion, kPlanarX, kPlanarZ, kWrist };

struct Actuator {
  std::string name;          ///< e.g. "seg1.b1", "insertion"
  ActuatorKind kind = ActuatorKind::kBackbone;
  int stage = 0;
  std::vector<int> backbones;  ///< backbone indices driven (kBackbone, kWrist line)
};

/// Everything a description file says, in SI units. Plain data; a Robot validates it.
struct RobotDescription {
  std::string name;
  std::string summary;
  std::string source;     ///< file name or "preset:<name>"
  Pose X_WB;              ///< fixed base transform: robot base B in world W
  std::vector<Stage> stages;
};

/// An immutable robot: the description plus derived index tables.
class Robot {
 public:
  /// Validates and indexes a description; throws InputError naming the field at fault.
  explicit Robot(RobotDescription description);

  const std::string& name() const { return d_.name; }
  const std::string& summary() const { return d_.summary; }
  const std::string& source() const { return d_.source; }
  const Pose& X_WB() const { return d_.X_WB; }
  const std::vector<Stage>& stages() const { return d_.stages; }
  const Stage& stage(int i) const { return d_.stages[static_cast<size_t>(i)]; }
  int num_stages() const { return static_cast<int>(d_.stages.size()); }
  int num_segments() const { return num_segments_; }
  int num_psi() const { return static_cast<int>(psi_names_.size()); }
  int num_q() const { return static_cast<int>(actuators_.size()); }
  const std::vector<std::string>& psi_names() const { return psi_names_; }
  const std::vector<std::string>& q_names() const { return q_names_; }
  const std::vector<Backbone>& backbones() const { return backbones_; }
  const std::vector<Actuator>& actuators() const { return actuators_; }
  /// Stage indices of the continuum segments, in chain order.
  const std::vector<int>& segment_stages() const { return segment_stages_; }
  /// Lower and upper limits of every Psi coordinate.
  const VecX& psi_min() const { return psi_min_; }
  const VecX& psi_max() const { return psi_max_; }
  /// A valid home configuration: every segment straight, other coordinates 0 (clamped).
  const VecX& psi_home() const { return psi_home_; }
  /// Index of the Psi coordinate with that name; throws InputError if none.
  int psi_index(const std::string& name) const;
  /// Index of the stage with that name; throws InputError if none.
  int stage_index(const std::string& name) const;
  /// Identity of this object, so workspaces can check they belong to it.
  std::uint64_t id() const { return id_; }
  const RobotDescription& description() const { return d_; }

 private:
  RobotDescription d_;
  std::vector<std::string> psi_names_, q_names_;
  std::vector<Backbone> backbones_;
  std::vector<Actuator> actuators_;
  std::vector<int> segment_stages_;
  VecX psi_min_, psi_max_, psi_home_;
  int num_segments_ = 0;
  std::uint64_t id_ = 0;
};

}  // namespace tendril::model
