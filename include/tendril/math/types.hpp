#pragma once
// Fixed-size Eigen aliases and the rigid pose type used across Tendril.
//
// Conventions (DESIGN.md): SI units; twists are [v; w], wrenches [f; m].

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tendril {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat32 = Eigen::Matrix<double, 3, 2>;
using Mat62 = Eigen::Matrix<double, 6, 2>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// A rigid transform X_AB: rotation R_AB and translation p_AB (B's origin from A's, in A).
struct Pose {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();

  static Pose identity() { return {}; }

  /// Composition X_AC = X_AB * X_BC.
  Pose operator*(const Pose& other) const {
    Pose out;
    out.R.noalias() = R * other.R;
    out.p.noalias() = R * other.p;
    out.p += p;
    return out;
  }

  /// Inverse X_BA of X_AB.
  Pose inverse() const {
    Pose out;
    out.R = R.transpose();
    out.p.noalias() = -(out.R * p);
    return out;
  }

  /// Maps a point given in B to A.
  Vec3 transform(const Vec3& p_B) const { return R * p_B + p; }
};

}  // namespace tendril
