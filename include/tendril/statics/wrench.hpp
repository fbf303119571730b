#pragma once
// Intrinsic wrench estimation from sensed actuation forces and its observability
// (Bajo 2013, V.15-V.20; Xu and Simaan). Derivation and corrections: docs/statics.md.
//
// The generalised force balance J_task^T w = grad U - J_joint^T (tau_sensed - lambda) (V.30) is
// used on the segment coordinates only (theta_k, delta_k of every segment): they are the rows
// in which the backbone load cells see the tip wrench. Insertion, planar and wrist forces are
// not assumed sensed. The wrench directions those rows see are the range of J~_task (6 x s);
// the others are filled from an a priori contact model (V.16-V.20) where it constrains them,
// and reported as unresolved where it does not, never invented.
//
// Observability is judged in scaled coordinates w~ = [f; m / l_c] with a length l_c (by default
// the total length of the segments), so that forces and moments compare in newtons; the prior's
// weight S = diag(m m^T, I) of V.19 acts in the same coordinates.

#include <array>
#include <string>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/energy.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::statics {

/// A priori knowledge of a point contact at the tip (V.19-V.20): the contact force lies in the
/// plane spanned by the unit tangent n_t and unit normal n_n (both in {0}) and the contact
/// transmits no moment. c_t and c_n are the expected tangential and normal force components
/// (w_se of V.20); they only matter when the prior conflicts with the sensed directions.
struct ContactPrior {
  bool active = false;
  Vec3 n_t = Vec3::UnitX();
  Vec3 n_n = Vec3::UnitY();
  double c_t = 0.0;  ///< [N]
  double c_n = 0.0;  ///< [N]
};

struct WrenchEstimateOptions {
  double length_scale = 0.0;     ///< l_c [m]; 0: the sum of the segment lengths
  double rank_tolerance = 1e-6;  ///< singular values below this times the largest are not sensed
  /// Lever of the tip wrench beyond constant curvature (docs/statics.md, "Tip load beyond
  /// constant curvature"): 0 keeps the constant-curvature J_task of V.30; n > 0 re-estimates n
  /// times with the lever of the segments' shape under the last estimate (loaded_task_columns).
  int shape_iterations = 0;
  int shape_cells = 8;           ///< cells per segment of that shape, in [2, kMaxShapeCells]

  bool is_valid(std::string* why) const;
};

/// The segment coordinates' columns of the task Jacobian (6 x s, [v; w] of the tip in {0}, the
/// columns J~ of V.30-V.32) evaluated on the shape the segments take under the tip wrench w
/// (environment on robot, {0}, at the tip) instead of the constant-curvature arc. The lines fix
/// each segment's integral of the bending curvature (their lengths depend on nothing else), so
/// the section moment balance K u(s) = m_tip(s) + m_lines gives the body-frame curvature
///   u(s) = u_cc + K^-1 (m_w(s) - mean m_w) (bending),  u_z(s) = m_w,z(s) / GJ (torsion),
/// m_w(s) = R(s)^T ((p_tip - p(s)) x f + m); the shape is iterated `iterations` times from the
/// arc (fixed point; each pass integrates `cells` constant-curvature cells). Column j is the tip
/// twist of the uniform body-frame curvature change du_cc/dpsi_j on that shape (Simpson's rule),
/// which is J_task's column for w = 0. Passive segments keep their arc and get no column.
/// Result in sws.A_loaded (and the shape in sws.shape, sws.shape_tip); returns it. Allocation-free.
/// Throws InputError for wrong sizes, cells outside [2, kMaxShapeCells] or iterations < 0.
const SensedMap& loaded_task_columns(const model::Robot& robot, StaticsWorkspace& sws,
                                     const Eigen::Ref<const VecX>& psi, const Vec6& w, int iterations = 3,
                                     int cells = 8);

/// Result: WrenchEstimate (workspace.hpp).

/// Estimates the tip wrench at psi from the sensed actuation forces tau_sensed (m) [N] and the
/// force deviation lambda of the uncertainty table (m, may be empty: zero) (V.14-V.20).
/// Also computes grad U and the kinematics in sws. Result in sws.wrench; returns it.
/// Throws InputError for wrong sizes or bad options, or for more than six segments.
const WrenchEstimate& estimate_wrench(const model::Robot& robot, StaticsWorkspace& sws,
                                      const Eigen::Ref<const VecX>& psi,
                                      const Eigen::Ref<const VecX>& tau_sensed,
                                      const Eigen::Ref<const VecX>& lambda,
                                      const ContactPrior& prior,
                                      const WrenchEstimateOptions& options = {});

}  // namespace tendril::statics
