#pragma once
// Rotation helpers: skew matrices, elementary rotations, exponential and logarithm of SO(3).

#include "tendril/math/types.hpp"

namespace tendril::math {

/// Skew-symmetric matrix [u]x with [u]x v = u x v.
Mat3 skew(const Vec3& u);

/// Elementary rotations Rot(angle, axis) of the reference (angle in rad).
Mat3 rot_x(double angle);
Mat3 rot_y(double angle);
Mat3 rot_z(double angle);

/// Rotation about a unit axis by an angle (Rodrigues).
Mat3 rot_axis(const Vec3& unit_axis, double angle);

/// Exponential map of a rotation vector (rad), finite and accurate near zero.
Mat3 exp_so3(const Vec3& rotation_vector);

/// Logarithm: the rotation vector of R (rad), angle in [0, pi]; accurate near 0 and pi.
Vec3 log_so3(const Mat3& R);

/// Angle of a rotation matrix in [0, pi].
double rotation_angle(const Mat3& R);

/// Rotation error vector e with R_desired = exp(e) R_current, both in the same frame (III.16 form).
Vec3 orientation_error(const Mat3& R_desired, const Mat3& R_current);

/// Projects a nearly orthonormal matrix onto SO(3) (polar decomposition via SVD).
Mat3 orthonormalize(const Mat3& R);

}  // namespace tendril::math
