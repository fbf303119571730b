#pragma once
// Configuration of segments from measured poses (Bajo 2013, III.9-III.12, VI.51-VI.52).
//
// With R_BG = Rot(-delta, z) Rot(beta, y) Rot(delta, z) Rot(gamma, z) (II.3 followed by an
// assembly twist gamma), the third column is [cos d sin b, -sin d sin b, cos b], so
//   theta = pi/2 - atan2(sqrt(r13^2 + r23^2), r33)   (III.10, VI.51)
//   delta = -atan2(r23, r13)                          (VI.52; III.11 drops the minus sign)
// and gamma is read exactly from Rot(theta, delta)^T R_BG (III.12 is its small-bend form).

#include "tendril/math/types.hpp"

namespace tendril::kinematics {

struct SegmentConfiguration {
  double theta = 1.5707963267948966;  ///< [rad]
  double delta = 0.0;                 ///< [rad]; 0 when straight (undefined there)
  double gamma = 0.0;                 ///< twist about the end-disk axis [rad] (III.12)
  bool delta_defined = false;         ///< false when the segment is straight within tolerance
};

/// Configuration of a segment from the rotation R_BG of its end disk in its base disk.
/// Below straight_tolerance [rad] of bend, delta is reported as 0 and marked undefined.
SegmentConfiguration configuration_from_rotation(const Mat3& R_BG, double straight_tolerance = 1e-9);

/// The same from measured poses of the base disk and the end disk in one frame (III.9:
/// T_k^{k-1} = (T_{k-1}^{MT})^{-1} T_k^{MT}).
SegmentConfiguration configuration_from_poses(const Pose& X_MB, const Pose& X_MG,
                                              double straight_tolerance = 1e-9);

}  // namespace tendril::kinematics
