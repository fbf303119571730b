#include "tendril/kinematics/chain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "tendril/kinematics/constrained.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"

namespace tendril::kinematics {

using model::Robot;
using model::Stage;
using model::StageType;

Workspace::Workspace(const Robot& robot)
    : robot_id(robot.id()),
      psi(VecX::Zero(robot.num_psi())),
      X_local(static_cast<size_t>(robot.num_stages())),
      X_0(static_cast<size_t>(robot.num_stages())),
      J_local(static_cast<size_t>(robot.num_stages()), Mat62::Zero()),
      contact(static_cast<size_t>(robot.num_stages())),
      bend(static_cast<size_t>(robot.num_stages())),
      bend_psi(VecX::Zero(robot.num_psi())),
      J_task(Mat6X::Zero(6, robot.num_psi())),
      J_joint(MatX::Zero(robot.num_q(), robot.num_psi())),
      q(VecX::Zero(robot.num_q())) {}

void check_workspace(const Robot& robot, const Workspace& ws) {
  if (ws.robot_id != robot.id()) {
    throw std::logic_error("kinematics: workspace was built for another robot than '" +
                           robot.name() + "'");
  }
}

void check_psi(const Robot& robot, const Eigen::Ref<const VecX>& psi) {
  if (psi.size() != robot.num_psi()) {
    throw InputError("psi: robot '" + robot.name() + "' has " + std::to_string(robot.num_psi()) +
                     " configuration coordinates, got " + std::to_string(psi.size()));
  }
  for (Eigen::Index i = 0; i < psi.size(); ++i) {
    if (!std::isfinite(psi[i])) {
      throw InputError("psi: " + robot.psi_names()[static_cast<size_t>(i)] +
                       " is not a finite number");
    }
  }
}

const Pose& stage_base_frame(const Robot& robot, const Workspace& ws, int stage) {
  return stage == 0 ? robot.X_WB() : ws.X_0[static_cast<size_t>(stage - 1)];
}

const Pose& forward_kinematics(const Robot& robot, Workspace& ws,
                               const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, ws);
  assert(psi.size() == robot.num_psi());
  ws.psi = psi;
  bool fk_bends_complete = true;
  const Pose* X_prev = &robot.X_WB();
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Stage& st = robot.stage(i);
    const auto k = static_cast<size_t>(i);
    Pose& X = ws.X_local[k];
    Mat62& J = ws.J_local[k];
    const double* x = psi.data() + st.psi_offset;
    switch (st.type) {
      case StageType::kSegment: {
        const SegmentContact& c = ws.contact[k];
        if (c.active && c.sigma > 0.0) {
          constrained_pose_jacobian(st.segment.length, c.sigma, c.theta_c, c.delta_c, x[0], x[1],
                                    X, J);
          fk_bends_complete = false;
        } else {
          SegmentBend& b = ws.bend[k];
          b.cos_delta = std::cos(x[1]);
          b.sin_delta = std::sin(x[1]);
          b.Theta = x[0] - model::kTheta0;
          b.Theta_fixed = 0.0;
          segment_pose_jacobian(st.segment.length, x[0], b.cos_delta, b.sin_delta, X, J);
        }
        break;
      }
      case StageType::kInsertion:
        X.R.setIdentity();
        X.p = st.insertion.axis * x[0];
        J.setZero();
        J.block<3, 1>(0, 0) = st.insertion.axis;
        break;
      case StageType::kPlanar:
        X.R.setIdentity();
        X.p = Vec3(x[0], 0.0, x[1]);
        J.setZero();
        J(0, 0) = 1.0;
        J(2, 1) = 1.0;
        break;
      case StageType::kWristRoll:
        X.R = math::rot_z(x[0]);
        X.p.setZero();
        J.setZero();
        J(5, 0) = 1.0;
        break;
      case StageType::kToolOffset:
        X = st.tool.X;
        break;
    }
    ws.X_0[k] = (*X_prev) * X;
    X_prev = &ws.X_0[k];
  }
  ws.tip = *X_prev;
  ws.bend_valid = fk_bends_complete;
  if (fk_bends_complete) ws.bend_psi = psi;
  return ws.tip;
}

namespace {

// The twist that coordinate c of stage i gives a point p ({0}) carried by the stage's end frame
// or beyond: w = R_base w_local, v = R_base v_local + w x (p - o_i), o_i the end frame origin.
void stage_column(const Robot& robot, const Workspace& ws, int i, int c, const Vec3& p, Vec3& v, Vec3& w) {
  const auto k = static_cast<size_t>(i);
  const Mat3& R_base = stage_base_frame(robot, ws, i).R;
  w = R_base * ws.J_local[k].block<3, 1>(3, c);
  v = R_base * ws.J_local[k].block<3, 1>(0, c) + w.cross(p - ws.X_0[k].p);
}

}  // namespace

const Mat6X& task_jacobian(const Robot& robot, Workspace& ws) {
  check_workspace(robot, ws);
  Vec3 v, w;
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Stage& st = robot.stage(i);
    for (int c = 0; c < st.psi_count; ++c) {
      stage_column(robot, ws, i, c, ws.tip.p, v, w);
      ws.J_task.block<3, 1>(0, st.psi_offset + c) = v;
      ws.J_task.block<3, 1>(3, st.psi_offset + c) = w;
    }
  }
  return ws.J_task;
}

void base_point_jacobian(const Robot& robot, const Workspace& ws, int stage, const Vec3& p, Eigen::Ref<MatX> J) {
  check_workspace(robot, ws);
  if (stage < 0 || stage >= robot.num_stages() || J.rows() != 3 || J.cols() != robot.num_psi()) {
    throw InputError("base_point_jacobian: stage " + std::to_string(stage) + " and a 3 x " +
                     std::to_string(robot.num_psi()) + " result are needed");
  }
  J.setZero();
  Vec3 v, w;
  for (int i = 0; i < stage; ++i) {
    const Stage& st = robot.stage(i);
    for (int c = 0; c < st.psi_count; ++c) {
      stage_column(robot, ws, i, c, p, v, w);
      J.col(st.psi_offset + c) = v;
    }
  }
}

namespace {

// Bend of the part of each segment that moves with (theta, delta): the whole segment, or the
// remainder past a contact, and the contact-fixed part's bend (0 without contact).
void update_bends(const Robot& robot, Workspace& ws, const Eigen::Ref<const VecX>& psi) {
  if (ws.bend_valid && ws.bend_psi == psi) return;  // forward_kinematics filled them already
  ws.bend_psi = psi;
  ws.bend_valid = true;
  for (int stage : robot.segment_stages()) {
    const Stage& st = robot.stage(stage);
    const SegmentContact& c = ws.contact[static_cast<size_t>(stage)];
    SegmentBend& b = ws.bend[static_cast<size_t>(stage)];
    const double theta = psi[st.psi_offset], delta = psi[st.psi_offset + 1];
    b.cos_delta = std::cos(delta);
    b.sin_delta = std::sin(delta);
    if (c.active && c.sigma > 0.0) {
      b.Theta = -remaining_bend(st.segment.length, c.sigma, c.theta_c, theta);
      b.Theta_fixed = -(model::kTheta0 - c.theta_c) * (c.sigma / st.segment.length);
      b.cos_delta_fixed = std::cos(c.delta_c);
      b.sin_delta_fixed = std::sin(c.delta_c);
    } else {
      b.Theta = theta - model::kTheta0;
      b.Theta_fixed = 0.0;
    }
  }
}

}  // namespace

const VecX& inverse_position(const Robot& robot, Workspace& ws,
                             const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, ws);
  assert(psi.size() == robot.num_psi());
  ws.q.setZero();
  update_bends(robot, ws, psi);
  for (const model::Actuator& a : robot.actuators()) {
    const auto ai = static_cast<Eigen::Index>(&a - robot.actuators().data());
    const Stage& st = robot.stage(a.stage);
    switch (a.kind) {
      case model::ActuatorKind::kInsertion:
        ws.q[ai] = psi[st.psi_offset];
        break;
      case model::ActuatorKind::kPlanarX:
        ws.q[ai] = psi[st.psi_offset];
        break;
      case model::ActuatorKind::kPlanarZ:
        ws.q[ai] = psi[st.psi_offset + 1];
        break;
      case model::ActuatorKind::kWrist:
        ws.q[ai] = st.wrist.radius * psi[st.psi_offset];
        [[fallthrough]];
      case model::ActuatorKind::kBackbone: {
        if (a.backbones.empty()) break;
        // The actuator's q is the length change of its first (sign +1) backbone.
        const model::Backbone& bb = robot.backbones()[static_cast<size_t>(a.backbones.front())];
        double dl = 0.0;
        for (int s : bb.through) {
          const SegmentBend& b = ws.bend[static_cast<size_t>(s)];
          // cos(delta + phi) Theta for the moving and the fixed part (II.4 / V.24).
          dl += bb.radius * ((b.cos_delta * bb.cos_angle - b.sin_delta * bb.sin_angle) * b.Theta +
                             (b.cos_delta_fixed * bb.cos_angle - b.sin_delta_fixed * bb.sin_angle) *
                                 b.Theta_fixed);
        }
        ws.q[ai] += dl;
        break;
      }
    }
  }
  return ws.q;
}

const MatX& joint_jacobian(const Robot& robot, Workspace& ws, const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, ws);
  assert(psi.size() == robot.num_psi());
  ws.J_joint.setZero();
  update_bends(robot, ws, psi);
  for (const model::Actuator& a : robot.actuators()) {
    const auto ai = static_cast<Eigen::Index>(&a - robot.actuators().data());
    const Stage& st = robot.stage(a.stage);
    switch (a.kind) {
      case model::ActuatorKind::kInsertion:
      case model::ActuatorKind::kPlanarX:
        ws.J_joint(ai, st.psi_offset) = 1.0;
        break;
      case model::ActuatorKind::kPlanarZ:
        ws.J_joint(ai, st.psi_offset + 1) = 1.0;
        break;
      case model::ActuatorKind::kWrist:
        ws.J_joint(ai, st.psi_offset) = st.wrist.radius;
        [[fallthrough]];
      case model::ActuatorKind::kBackbone: {
        if (a.backbones.empty()) break;
        const model::Backbone& bb = robot.backbones()[static_cast<size_t>(a.backbones.front())];
        for (int s : bb.through) {
          const SegmentBend& b = ws.bend[static_cast<size_t>(s)];
          const int col = robot.stage(s).psi_offset;
          const double c = b.cos_delta * bb.cos_angle - b.sin_delta * bb.sin_angle;  // cos(delta + phi)
          const double sn = b.sin_delta * bb.cos_angle + b.cos_delta * bb.sin_angle; // sin(delta + phi)
          ws.J_joint(ai, col) += bb.radius * c;                  // II.18
          ws.J_joint(ai, col + 1) += -bb.radius * b.Theta * sn;  // II.18
        }
        break;
      }
    }
  }
  return ws.J_joint;
}

void set_contact(const Robot& robot, Workspace& ws, int stage, double sigma, double theta_c,
                 double delta_c) {
  check_workspace(robot, ws);
  const Stage& st = robot.stage(stage);
  if (st.type != StageType::kSegment) {
    throw InputError("contact: stage '" + st.name + "' is not a continuum segment");
  }
  if (!std::isfinite(sigma) || !std::isfinite(theta_c) || !std::isfinite(delta_c)) {
    throw InputError("contact: " + st.name + ": sigma and configuration must be finite");
  }
  SegmentContact& c = ws.contact[static_cast<size_t>(stage)];
  ws.bend_valid = false;
  c.active = true;
  c.sigma = std::clamp(sigma, 0.0, st.segment.length);
  c.theta_c = theta_c;
  c.delta_c = delta_c;
}

void clear_contacts(Workspace& ws) {
  ws.bend_valid = false;
  for (SegmentContact& c : ws.contact) c = SegmentContact{};
}

void centreline(const Robot& robot, const Workspace& ws, int samples, std::vector<Vec3>& out) {
  check_workspace(robot, ws);
  samples = std::max(samples, 2);
  out.push_back(robot.X_WB().p);
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Stage& st = robot.stage(i);
    const auto k = static_cast<size_t>(i);
    if (st.type != StageType::kSegment) {
      out.push_back(ws.X_0[k].p);
      continue;
    }
    const Pose& X_base = stage_base_frame(robot, ws, i);
    const double L = st.segment.length;
    const double theta = ws.psi[st.psi_offset], delta = ws.psi[st.psi_offset + 1];
    const SegmentContact& c = ws.contact[k];
    for (int j = 1; j < samples; ++j) {
      const double s = L * j / (samples - 1);
      Pose X_s;
      if (c.active && c.sigma > 0.0 && s > c.sigma) {
        const Pose X_C = contact_frame(L, c.sigma, c.theta_c, c.delta_c);
        const double beta_rem = remaining_bend(L, c.sigma, c.theta_c, theta);
        X_s = X_C * segment_frame_at(L - c.sigma, model::kTheta0 - beta_rem, delta, s - c.sigma);
      } else if (c.active && c.sigma > 0.0) {
        X_s = segment_frame_at(L, c.theta_c, c.delta_c, s);
      } else {
        X_s = segment_frame_at(L, theta, delta, s);
      }
      out.push_back(X_base.transform(X_s.p));
    }
  }
}

}  // namespace tendril::kinematics
