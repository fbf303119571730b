#pragma once
// Instantaneous screw of the motion of an end disk relative to its base disk (Bajo 2013,
// IV.6-IV.11), and the model twist of a segment (free, II.10-II.16, or constrained,
// II.29-II.37) that the screw motion deviation compares against.
//
// Frames: B is the segment's base disk, G its end disk. p_BG is G's origin in B, v_BG the
// velocity of G's origin relative to B and w_BG the angular velocity of G relative to B,
// all expressed in B.

#include "tendril/math/types.hpp"

namespace tendril::sensing {

/// The instantaneous screw axis (ISA) of a rigid-body motion.
struct ScrewAxis {
  Vec3 r = Vec3::Zero();      ///< point of the ISA closest to B's origin [m], in B (IV.9)
  Vec3 axis = Vec3::UnitZ();  ///< unit direction w / |w| (IV.7)
  double pitch = 0.0;         ///< lambda [m/rad] (IV.8)
  double speed = 0.0;         ///< |w| [rad/s]
  bool defined = false;       ///< false when |w| <= min_speed: r, axis and pitch are then 0, z, 0
};

/// Screw axis of the motion (p_BG, v_BG, w_BG) by the least-squares form IV.9-IV.11:
/// r = A^+ b with A = [Omega; w^T] (4 x 3), b = [Omega p - Lambda v; 0], Omega = [w]x,
/// Lambda = I - w w^T / |w|^2. Since A^T A = |w|^2 I exactly, A^+ b = A^T b / |w|^2, which is
/// how it is evaluated (no allocation, no factorisation). Pitch by IV.8.
ScrewAxis screw_axis(const Vec3& p_BG, const Vec3& v_BG, const Vec3& w_BG,
                     double min_speed = 1e-9);

/// The closed form IV.6, r = w x (v + p x w) / |w|^2, for comparison with IV.9.
Vec3 isa_point_closed_form(const Vec3& p_BG, const Vec3& v_BG, const Vec3& w_BG);

/// Model pose and twist of a segment's end disk relative to its base disk for the commanded
/// (theta, delta) [rad] and rates (theta_dot, delta_dot) [rad/s]. sigma = 0 is the free
/// segment (II.2, II.11, II.14); sigma in (0, L] the constrained one (II.29-II.37) with the
/// contact made at (theta_c, delta_c). Outputs p_BG [m], v_BG [m/s], w_BG [rad/s] in B.
void segment_model_twist(double L, double sigma, double theta_c, double delta_c, double theta,
                         double delta, double theta_dot, double delta_dot, Vec3& p_BG,
                         Vec3& v_BG, Vec3& w_BG);

}  // namespace tendril::sensing
