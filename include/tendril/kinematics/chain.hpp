#pragma once
// Kinematics of a whole chain of stages: frames, tip pose, task and joint Jacobians,
// inverse position q(Psi) (II.6-II.25 generalised to any stage sequence, VI.2-VI.4, VI.16).
//
// Usage (Pinocchio-style: immutable Robot, preallocated Workspace, free functions):
//   Workspace ws(robot);
//   const Pose& X_0T = forward_kinematics(robot, ws, psi);   // frames and tip
//   const Mat6X& J = task_jacobian(robot, ws);               // uses the frames above
//   const MatX& Jq = joint_jacobian(robot, ws, psi);
// All outputs live in the workspace; nothing allocates after the Workspace is built.

#include <cstdint>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::kinematics {

/// A point contact on a segment (II.26-II.28): arc length sigma and the configuration
/// (theta_c, delta_c) the segment had when the contact was made.
struct SegmentContact {
  bool active = false;
  double sigma = 0.0;    ///< [m], in [0, L]
  double theta_c = model::kTheta0;
  double delta_c = 0.0;
};

/// Per segment stage: the bend of its moving part and of its contact-fixed part, with the
/// sines and cosines of their planes (filled by the joint-space maps).
struct SegmentBend {
  double Theta = 0.0, cos_delta = 1.0, sin_delta = 0.0;              ///< moving part
  double Theta_fixed = 0.0, cos_delta_fixed = 1.0, sin_delta_fixed = 0.0;  ///< before a contact
};

/// Everything the chain algorithms write. Sized once from a Robot.
class Workspace {
 public:
  explicit Workspace(const model::Robot& robot);

  std::uint64_t robot_id = 0;
  VecX psi;                       ///< Psi of the last forward_kinematics call
  std::vector<Pose> X_local;      ///< per stage: end frame in the stage's base frame
  std::vector<Pose> X_0;          ///< per stage: end frame in the robot base frame {0}
  std::vector<Mat62> J_local;     ///< per stage: local twist columns of its Psi coordinates
  std::vector<SegmentContact> contact;  ///< per stage (segments only)
  std::vector<SegmentBend> bend;        ///< per stage (segments only)
  VecX bend_psi;                        ///< the psi `bend` was computed for
  bool bend_valid = false;
  Pose tip;                       ///< X_0T: the last frame of the chain
  Mat6X J_task;                   ///< 6 x n: Psi_dot -> tip twist [v; w] in {0}
  MatX J_joint;                   ///< m x n: Psi_dot -> q_dot
  VecX q;                         ///< q(Psi), m
};

/// Throws std::logic_error if ws was not built for robot (a broken invariant of the caller).
void check_workspace(const model::Robot& robot, const Workspace& ws);

/// Throws InputError if psi has the wrong length or a non-finite entry.
void check_psi(const model::Robot& robot, const Eigen::Ref<const VecX>& psi);

/// Frames of every stage and the tip pose (II.8-II.9, VI.2-VI.3) for psi (n).
/// Segments with an active contact use the constrained model (II.29-II.30).
/// Result in ws.X_local, ws.X_0 and ws.tip; returns ws.tip.
const Pose& forward_kinematics(const model::Robot& robot, Workspace& ws,
                               const Eigen::Ref<const VecX>& psi);

/// Task Jacobian of the tip (6 x n, II.22-II.23, VI.4) from the frames of the last
/// forward_kinematics call. Result in ws.J_task.
const Mat6X& task_jacobian(const model::Robot& robot, Workspace& ws);

/// Velocity Jacobian (3 x n) of a point p ({0}) carried rigidly by the base frame of `stage`:
/// the task_jacobian columns of the stages before it, moved from the tip to p; the columns of
/// the stage itself and of the later ones are zero. Uses the frames of the last
/// forward_kinematics call. J must be 3 x n. Throws InputError for a bad stage or size.
void base_point_jacobian(const model::Robot& robot, const Workspace& ws, int stage, const Vec3& p,
                         Eigen::Ref<MatX> J);

/// Joint Jacobian (m x n) of q(Psi) (II.24-II.25, VI.16), including backbones that pass
/// through proximal segments, coupled opposing backbones and contact-constrained segments.
/// Result in ws.J_joint.
const MatX& joint_jacobian(const model::Robot& robot, Workspace& ws,
                           const Eigen::Ref<const VecX>& psi);

/// Inverse position q(Psi) (m): backbone length changes summed over the segments each
/// backbone crosses (II.4/V.24: dl = r cos(delta + phi) Theta), insertion and planar
/// coordinates, wrist q = r_w gamma plus its drive line. Result in ws.q.
const VecX& inverse_position(const model::Robot& robot, Workspace& ws,
                             const Eigen::Ref<const VecX>& psi);

/// Sets a contact on a segment stage (II.26-II.28); sigma is clamped to [0, L].
void set_contact(const model::Robot& robot, Workspace& ws, int stage, double sigma,
                 double theta_c, double delta_c);

/// Removes every contact: the unconstrained model again.
void clear_contacts(Workspace& ws);

/// Base frame X_0B of a stage (the end frame of the stage before it, or the fixed base).
const Pose& stage_base_frame(const model::Robot& robot, const Workspace& ws, int stage);

/// Centreline points of the whole robot in {0}: samples_per_segment points per segment
/// (base disk included, end disk included) and the end frames of the other stages.
/// Appends to out (allocates; not for a control tick).
void centreline(const model::Robot& robot, const Workspace& ws, int samples_per_segment,
                std::vector<Vec3>& out);

}  // namespace tendril::kinematics
